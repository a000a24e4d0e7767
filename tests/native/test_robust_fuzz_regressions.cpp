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

// refine_pose on a raw input whose focal lengths are subnormal (fx 5.9e-312, fy 4.2e-309) and
// whose third point sits at depth 2e-300 with Y = -7.9e8: the estimator flags it an inlier
// (error 1.6 px, threshold 1.3e66), rightly. The harness's check recomputed the error as
// fy (Y/Z - y) in double, where Y/Z = -3.9e308 overflows to -inf, and so read the flag as
// wrong. The check now works in long double; here the flagged point's error, so computed, is
// within the threshold, and the double form overflows where the long double one does not.
TEST(RobustFuzzRegressions, FlaggedInlierWithAnOverflowingRatioIsWithinTheThreshold) {
    Camera camera{0x0.00117000000a8p-1022, 0x0.300ff68p-1022, 0, 0, 0, 0, 0x0.1p-1022, 0, 0x0.0000008p-1022};
    const double uv[8] = {0x0.0000001p-1022, 0, 0x0.00000000006p-1022,   -0x0.2p-1022, 0x0.6000000b1p-1022,
                          0x0.00025p-1022,   0, -0x1.000002aaaaaa9p+1009};
    const double X[12] = {0x1.c000000000001p+2,
                          -0x1.2c05bca99d4eep-994,
                          0,
                          0x0.c7fa8a8p-1022,
                          0x1.56e1fc2f8f359p-996,
                          -0x1.4cp-658,
                          -0x1p+3,
                          -0x1.78p+29,
                          0x1.56e1fc2f8f359p-996,
                          0x1.56e1fc2f8f359p-996,
                          0x1.56e1fc2f8f359p-996,
                          0x1.56e1fc2f8f359p-996};
    RansacOptions options;
    options.threshold = 0x1.8a8a8a8a8a8a8p+219;
    options.confidence = 0x1.bp-847;
    options.max_iterations = 11;
    options.min_iterations = 3;
    options.seed = 3108435521112843ull;
    options.loss = RobustLoss::huber;
    options.refine = false;
    RansacResult result;
    ASSERT_EQ(refine_pose(uv, X, 4, camera, CameraPose(), options, &result), PnPStatus::ok);
    ASSERT_EQ(result.num_inliers, 1);
    ASSERT_EQ(result.inliers[2], 1);
    double xu = 0, yu = 0;
    ASSERT_TRUE(undistort(camera, (uv[4] - camera.cx) / camera.fx, (uv[5] - camera.cy) / camera.fy, &xu, &yu));
    const Eigen::Vector3d Xc = result.pose.R * Eigen::Vector3d(X[6], X[7], X[8]) + result.pose.t;
    EXPECT_FALSE(std::isfinite(camera.fy * (Xc(1) / Xc(2) - yu)));  // the old check's overflow
    using LD = long double;
    const Eigen::Matrix<LD, 3, 1> Xl =
        result.pose.R.cast<LD>() * Eigen::Matrix<LD, 3, 1>(X[6], X[7], X[8]) + result.pose.t.cast<LD>();
    const LD ex = LD(camera.fx) * (Xl(0) / Xl(2) - xu), ey = LD(camera.fy) * (Xl(1) / Xl(2) - yu);
    const double e = static_cast<double>(std::sqrt(ex * ex + ey * ey));
    EXPECT_TRUE(std::isfinite(e));
    EXPECT_LE(e, options.threshold);
}
