// libFuzzer harness for the single P3P solve: one problem decoded by fuzz_input.hpp (raw
// doubles, special values, or a generated sample made hostile), solved through p3p(); the
// invariants of check_result hold, and nothing is written past the four poses.
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    fuzz::Reader reader{data, size};
    const fuzz::Problem p = fuzz::decode_problem(reader);
    lambdatwist::CameraPose poses[6];
    // Sentinels past poses[3]: a write there is an out-of-range write.
    poses[4].t = Eigen::Vector3d(12345, 0, 0);
    poses[5].t = Eigen::Vector3d(12345, 0, 0);
    lambdatwist::P3PStatus status;
    const int n = lambdatwist::p3p(p.y, p.x, poses, &status);
    fuzz::check_result(p, poses, n, status);
    fuzz::check(
        status == lambdatwist::P3PStatus::no_solution || n > 0 || lambdatwist::check_p3p_input(p.y, p.x) == status,
        "a rejected input has the status check_p3p_input gives");
    fuzz::check(poses[4].t(0) == 12345 && poses[5].t(0) == 12345, "no write past poses[3]");
    return 0;
}
