// Inputs the P3P fuzz harness (tests/fuzz/fuzz_p3p.cpp) found, as regression tests of the
// harness's invariants (tests/fuzz/fuzz_input.hpp); each input is also in the seed corpus
// tests/fuzz/corpus/p3p/.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fuzz_input.hpp"

namespace {

fuzz::Problem decode(const std::vector<std::uint8_t>& bytes) {
    fuzz::Reader reader{bytes.data(), bytes.size()};
    return fuzz::decode_problem(reader);
}

// A generic sample (encoding 1, seed bytes 3b 02 b5 3b 02 b5 f7 44) near a double root: the
// Jacobian of Eq. (4) at the truth has singular values 14.2, 7.2 and 2.3e-7. The rounded data
// then have two solutions near the truth, 6.5e-7 apart in depth (found by Newton in 60-digit
// arithmetic from each: 4.9e-8 and 6.0e-7 from the truth's depths), whose rotations differ by
// less than the uniqueness radius (sum |R_a - R_b| <= 1e-6): the solver reports them once, as
// the pose of the farther one, 1.7e-6 from the truth. The harness's bound: the data's own
// solution nearest the truth is within 1e-6 of it (1.3e-7) and within the uniqueness radius of
// a returned pose (2.7e-7).
const std::vector<std::uint8_t> kNearDoubleRoot = {0x21, 0x3b, 0x02, 0xb5, 0x3b, 0x02, 0xb5,
                                                   0xf7, 0x44, 0x01, 0xf7, 0x00, 0x00, 0x40};

TEST(P3PFuzzRegressions, NearDoubleRootTruthIsWithinTheUniquenessRadius) {
    const fuzz::Problem p = decode(kNearDoubleRoot);
    ASSERT_TRUE(p.exact);
    lambdatwist::CameraPose poses[4];
    lambdatwist::P3PStatus status;
    const int n = lambdatwist::p3p(p.y, p.x, poses, &status);
    ASSERT_EQ(status, lambdatwist::P3PStatus::ok);
    const fuzz::TruthCheck c = fuzz::truth_among(p, poses, n);
    EXPECT_GT(c.best, 1e-6);  // the plain 1e-6 invariant does not hold here
    EXPECT_LE(c.root_error, 1e-6);
    EXPECT_LE(c.root_distance, 1e-6);
    EXPECT_TRUE(c.held);
}

// The bound is not vacuous: without the poses, or with the nearest one turned by 1e-5 rad, it fails.
TEST(P3PFuzzRegressions, TheTruthBoundFailsWhenTheSolutionIsMissing) {
    const fuzz::Problem p = decode(kNearDoubleRoot);
    lambdatwist::CameraPose poses[4];
    const int n = lambdatwist::p3p(p.y, p.x, poses);
    EXPECT_FALSE(fuzz::truth_among(p, poses, 0).held);
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(1e-5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int k = 0; k < n; ++k) poses[k].R = turn * poses[k].R;
    EXPECT_FALSE(fuzz::truth_among(p, poses, n).held);
}

// On a well-conditioned generic sample the truth is among the poses to 1e-6 directly.
TEST(P3PFuzzRegressions, GenericSampleNeedsNoBound) {
    const fuzz::Problem p = decode({0x01, 1, 2, 3, 4, 5, 6, 7, 8});
    ASSERT_TRUE(p.exact);
    lambdatwist::CameraPose poses[4];
    const int n = lambdatwist::p3p(p.y, p.x, poses);
    const fuzz::TruthCheck c = fuzz::truth_among(p, poses, n);
    EXPECT_LE(c.best, 1e-6);
    EXPECT_TRUE(c.held);
}

}  // namespace
