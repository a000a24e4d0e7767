// libFuzzer harness for the batch solver: the wasm module's C ABI (lt_p3p_batch, compiled
// natively from wasm/lambdatwist_wasm.cpp) on 1..32 problems decoded by fuzz_input.hpp. The
// buffers are heap arrays of exactly the documented sizes, so ASan catches any write past them.
// Each problem's count, status and poses must equal a single solve of that problem (batch
// indexing), meet check_result's invariants, and the total must be the sum of the counts.
#include <cstdint>
#include <memory>

#include "fuzz_input.hpp"

extern "C" std::int32_t lt_p3p_batch(const double* bearings, const double* points, std::int32_t n, double* poses_out,
                                     std::uint8_t* counts, std::uint8_t* statuses);

// R (row-major) and t of a flat pose; its quaternion and centre must be finite too.
static lambdatwist::CameraPose read_pose(const double* v) {
    lambdatwist::CameraPose p;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) p.R(r, c) = v[3 * r + c];
    p.t = Eigen::Vector3d(v[9], v[10], v[11]);
    p.q = Eigen::Vector4d(v[12], v[13], v[14], v[15]);
    for (int k = 16; k < 19; ++k) fuzz::check(std::isfinite(v[k]), "finite camera centre");
    return p;
}

static void put(const Eigen::Vector3d v[3], double* out) {
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) out[3 * i + k] = v[i](k);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    fuzz::Reader reader{data, size};
    const int n = 1 + reader.byte() % 32;
    std::unique_ptr<fuzz::Problem[]> problems(new fuzz::Problem[n]);
    for (int i = 0; i < n; ++i) problems[i] = fuzz::decode_problem(reader);

    constexpr int kPose = lambdatwist::kPoseDoubles;
    std::unique_ptr<double[]> bearings(new double[9 * n]), points(new double[9 * n]), poses(new double[4 * kPose * n]);
    std::unique_ptr<std::uint8_t[]> counts(new std::uint8_t[n]), statuses(new std::uint8_t[n]);
    for (int i = 0; i < n; ++i) {
        put(problems[i].y, bearings.get() + 9 * i);
        put(problems[i].x, points.get() + 9 * i);
    }
    const std::int32_t total = lt_p3p_batch(bearings.get(), points.get(), n, poses.get(), counts.get(), statuses.get());

    std::int32_t sum = 0;
    for (int i = 0; i < n; ++i) {
        const fuzz::Problem& p = problems[i];
        lambdatwist::CameraPose single[4];
        lambdatwist::P3PStatus status;
        const int c = lambdatwist::p3p(p.y, p.x, single, &status);
        fuzz::check(counts[i] == c && statuses[i] == static_cast<int>(status), "batch count and status = single solve");
        lambdatwist::CameraPose decoded[4];
        for (int k = 0; k < c; ++k) {
            const double* v = poses.get() + (4 * i + k) * kPose;
            decoded[k] = read_pose(v);
            double expect[kPose];
            lambdatwist::encode_pose(single[k], expect);
            fuzz::check(std::memcmp(v, expect, sizeof expect) == 0, "batch pose bit-identical to the single solve");
        }
        fuzz::check_result(p, decoded, c, status);
        sum += c;
    }
    fuzz::check(total == sum, "total = sum of counts");
    return 0;
}
