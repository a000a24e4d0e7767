// Inputs the robust-estimator fuzz harness (tests/fuzz/fuzz_robust.cpp) found, as regression
// tests; each input is also in the seed corpus tests/fuzz/corpus/robust/.
#include <gtest/gtest.h>

#include <cstdint>

#include "lambdatwist/robust_pose.hpp"

using namespace lambdatwist;

// Four correspondences, three exact and one whose pixel (1e139) cannot be undistorted: no pose
// has 4 inliers, so the documented result is no_model. RANSAC used to draw the unusable point
// into minimal samples and return ok with 3 inliers for some seeds.
TEST(RobustFuzzRegressions, NoModelWhenOnlyThreePointsAreUsable) {
    const Camera camera{200, 181.25, 320, 240, 0.0546875, 0, 0.00109375, 0, 0};
    const double uv[8] = {184.94839104656984, -1.1655535480901393e-88, 474.81269931490044,      487.84580394875195,
                          457.05502979674941, 125.57981989049773,      1.0606030664921496e+139, 213.84810333732992};
    const double X[12] = {5.1768882606622419,  21.603552283555445, -13.715189354593445,
                          -7.6288426362744453, 2.0125392477264672, -0.0,
                          -1.886278845539918,  4.3715258295320902, -24.281958679030105,
                          0.02974986040706229, 7.9990436358923169, -1.9225723234863161};
    int ok = 0;
    for (std::uint64_t seed = 0; seed < 64; ++seed) {
        RansacOptions options;
        options.threshold = 5.90625;
        options.min_iterations = 5;
        options.max_iterations = 173;
        options.seed = seed;
        RansacResult result;
        const PnPStatus status = estimate_absolute_pose(uv, X, 4, camera, options, &result);
        EXPECT_EQ(status, PnPStatus::no_model) << "seed " << seed;
        EXPECT_EQ(result.num_inliers, 0) << "seed " << seed;
        ok += status == PnPStatus::ok;
    }
    EXPECT_EQ(ok, 0);
}

// refine_pose from the identity with the Huber loss, where one point sits at depth 1e-148: the
// LM step overflowed to NaN and was accepted (non-finite errors count as a bounded cost, below
// the Huber cost of the finite but huge errors), so ok came with a NaN pose.
TEST(RobustFuzzRegressions, RefineNeverReturnsANonFinitePose) {
    const Camera camera{200, 181.25, 320, 240, 0.0546875, 0, 0.00109375, 0, 0};
    const double uv[8] = {184.94839104656984, 84.200670003974068, 474.81269931490044,      487.84580394875195,
                          457.05502979674941, 125.57981989049773, 1.0606030664921496e+139, 213.84810333732992};
    const double X[12] = {5.1768882606622419,  4.9406564584124654e-324, -13.715189354593445, -7.6288426362744453,
                          2.0125392477264672,  1.2328579229098606e-148, -1.886278845539918,  4.3715258295320902,
                          -24.281958679030105, 0.02974986040706229,     7.9990436358923169,  -1.9225723234863161};
    for (RobustLoss loss : {RobustLoss::truncated, RobustLoss::huber, RobustLoss::cauchy}) {
        RansacOptions options;
        options.threshold = 0.5;
        options.loss = loss;
        RansacResult result;
        const PnPStatus status = refine_pose(uv, X, 4, camera, CameraPose(), options, &result);
        if (status == PnPStatus::ok) {
            EXPECT_TRUE(result.pose.R.allFinite() && result.pose.t.allFinite()) << "loss " << static_cast<int>(loss);
        } else {
            EXPECT_EQ(result.num_inliers, 0);
        }
    }
}
