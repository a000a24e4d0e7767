// The PnP bench scenario (pnp_scenario.hpp) and its scorer (pnp_scoring.hpp): the stated
// properties of the generated trials, and the metrics against hand-computed cases.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "lambdatwist/eval/pnp_scenario.hpp"
#include "lambdatwist/eval/pnp_scoring.hpp"

using namespace lambdatwist;

namespace {

constexpr int kPnpTrialsChecked = 200;

Eigen::Vector3d centre_of(const PnPTrial& t) { return -t.R.transpose() * t.t; }

PnPEstimate truth_estimate(const PnPTrial& t) {
    PnPEstimate e;
    e.has_pose = true;
    e.R = t.R;
    e.t = t.t;
    e.inliers = t.inliers;
    return e;
}

}  // namespace

TEST(PnPScenario, FiveCasesOfTheIssue) {
    const auto& c = pnp_cases();
    ASSERT_EQ(c.size(), 5u);
    const int points[5] = {50, 100, 100, 200, 50};
    const int outliers[5] = {0, 25, 50, 150, 13};  // round(0.25 * 50) = 13 (12.5 rounds away from 0)
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(c[i].points, points[i]);
        EXPECT_EQ(pnp_outlier_count(c[i]), outliers[i]);
        EXPECT_EQ(c[i].planar, i == 4);
    }
}

TEST(PnPScenario, DeterministicPerTrialAndSeed) {
    for (std::size_t c = 0; c < pnp_cases().size(); ++c) {
        const PnPTrial a = generate_pnp_trial(c, 7, 3), b = generate_pnp_trial(c, 7, 3);
        EXPECT_EQ(a.R, b.R);
        EXPECT_EQ(a.t, b.t);
        EXPECT_EQ(a.pixels, b.pixels);
        EXPECT_EQ(a.points, b.points);
        EXPECT_EQ(a.inliers, b.inliers);
        EXPECT_NE(a.pixels, generate_pnp_trial(c, 8, 3).pixels);  // another seed
        EXPECT_NE(a.pixels, generate_pnp_trial(c, 7, 4).pixels);  // another trial
    }
    EXPECT_NE(generate_pnp_trial(1, 7, 3).t, generate_pnp_trial(2, 7, 3).t);  // cases are independent streams
}

TEST(PnPScenario, StatedProperties) {
    const ScenarioCamera& k = kPnPCamera;
    for (std::size_t c = 0; c < pnp_cases().size(); ++c) {
        const PnPCase& pc = pnp_cases()[c];
        double noise2 = 0;
        int noise_n = 0;
        for (int trial = 0; trial < kPnpTrialsChecked; ++trial) {
            const PnPTrial t = generate_pnp_trial(c, 1, trial);
            ASSERT_EQ(static_cast<int>(t.inliers.size()), pc.points);
            EXPECT_NEAR(t.R.determinant(), 1.0, 1e-12);
            EXPECT_LT((t.R * t.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
            const Eigen::Vector3d cc = centre_of(t);
            const double d = cc.norm();
            EXPECT_GE(d, kPnPMinDistance);
            EXPECT_LT(d, kPnPMaxDistance);
            // The optical axis goes through the origin: the origin is at (0, 0, d) in the camera.
            EXPECT_NEAR(t.t(0), 0, 1e-12);
            EXPECT_NEAR(t.t(1), 0, 1e-12);
            EXPECT_NEAR(t.t(2), d, 1e-12);
            if (pc.planar) EXPECT_GE(cc(2) / d, kPnPMinElevationSin - 1e-15) << "elevation below 30 deg";
            int outliers = 0;
            for (int i = 0; i < pc.points; ++i) {
                const Eigen::Vector3d X(t.points[3 * i], t.points[3 * i + 1], t.points[3 * i + 2]);
                for (int a = 0; a < 3; ++a) EXPECT_LE(std::fabs(X(a)), 1.0);
                if (pc.planar) EXPECT_EQ(X(2), 0.0);
                const Eigen::Vector3d Xc = t.R * X + t.t;
                ASSERT_GT(Xc(2), 0) << "behind the camera";
                const double u = k.fx * Xc(0) / Xc(2) + k.cx, v = k.fy * Xc(1) / Xc(2) + k.cy;
                EXPECT_TRUE(u >= 0 && u < k.width && v >= 0 && v < k.height) << "projects outside the image";
                const double pu = t.pixels[2 * i], pv = t.pixels[2 * i + 1];
                if (t.inliers[i]) {
                    noise2 += (pu - u) * (pu - u) + (pv - v) * (pv - v);
                    noise_n += 2;
                    EXPECT_LT(std::hypot(pu - u, pv - v), 8 * kPnPNoisePixels);
                } else {
                    ++outliers;
                    EXPECT_TRUE(pu >= 0 && pu < k.width && pv >= 0 && pv < k.height);
                }
            }
            EXPECT_EQ(outliers, pnp_outlier_count(pc)) << "outlier count must be exact";
        }
        if (noise_n) EXPECT_NEAR(std::sqrt(noise2 / noise_n), kPnPNoisePixels, 0.03) << pc.name;
    }
}

TEST(PnPScenario, EncodeDecodeRoundTrip) {
    const PnPTrial t = generate_pnp_trial(4, 2, 9);
    std::vector<double> buf(pnp_trial_doubles(50));
    encode_pnp_trial(t, buf.data());
    const PnPTrial u = decode_pnp_trial(buf.data(), 50);
    EXPECT_EQ(u.R, t.R);
    EXPECT_EQ(u.t, t.t);
    EXPECT_EQ(u.pixels, t.pixels);
    EXPECT_EQ(u.points, t.points);
    EXPECT_EQ(u.inliers, t.inliers);

    PnPEstimate e = truth_estimate(t);
    e.ms = 1.25;
    std::vector<double> eb(pnp_estimate_doubles(50));
    encode_pnp_estimate(e, 50, eb.data());
    const PnPEstimate f = decode_pnp_estimate(eb.data(), 50);
    EXPECT_TRUE(f.has_pose);
    EXPECT_EQ(f.R, e.R);
    EXPECT_EQ(f.t, e.t);
    EXPECT_EQ(f.ms, 1.25);
    EXPECT_EQ(f.inliers, e.inliers);
}

TEST(PnPScoring, RotationErrorAgainstKnownAngles) {
    const Eigen::Matrix3d R = generate_pnp_trial(0, 1, 0).R;
    const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
    for (double deg : {1e-7, 0.01, 3.0, 90.0, 179.0}) {
        const Eigen::Matrix3d D = Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix();
        EXPECT_NEAR(rotation_error_deg(D * R, R), deg, 1e-9 * std::max(1.0, deg)) << deg;
    }
    EXPECT_EQ(rotation_error_deg(R, R), 0.0);
}

TEST(PnPScoring, HandComputedTrials) {
    const PnPTrial t = generate_pnp_trial(1, 3, 0);  // 100 points, 25 outliers
    const Eigen::Vector3d c = centre_of(t);
    const double d = c.norm();

    const PnPTrialScore exact = score_pnp_trial(t, truth_estimate(t));
    EXPECT_EQ(exact.rotation_deg, 0.0);
    EXPECT_EQ(exact.centre_relative, 0.0);
    EXPECT_TRUE(exact.success);
    EXPECT_EQ(exact.recall, 1.0);
    EXPECT_EQ(exact.precision, 1.0);

    // Rotation about the camera centre by 3 deg (success) and 6 deg (failure); the centre stays.
    for (double deg : {3.0, 6.0}) {
        PnPEstimate e = truth_estimate(t);
        e.R = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() * t.R;
        e.t = -e.R * c;
        const PnPTrialScore s = score_pnp_trial(t, e);
        EXPECT_NEAR(s.rotation_deg, deg, 1e-9);
        EXPECT_NEAR(s.centre_relative, 0, 1e-12);
        EXPECT_EQ(s.success, deg < 5);
    }
    // The centre moved by 4% (success) and 6% (failure) of the distance.
    for (double rel : {0.04, 0.06}) {
        PnPEstimate e = truth_estimate(t);
        e.t = -t.R * (c + rel * d * Eigen::Vector3d(0, 0.6, 0.8));
        const PnPTrialScore s = score_pnp_trial(t, e);
        EXPECT_NEAR(s.centre_relative, rel, 1e-12);
        EXPECT_NEAR(s.rotation_deg, 0, 1e-12);
        EXPECT_EQ(s.success, rel < 0.05);
    }
    // A mask with 60 of the 75 true inliers and 10 outliers: recall 60/75, precision 60/70.
    PnPEstimate e = truth_estimate(t);
    int kept = 0, wrong = 0;
    for (std::size_t i = 0; i < e.inliers.size(); ++i) {
        if (t.inliers[i])
            e.inliers[i] = kept++ < 60;
        else
            e.inliers[i] = wrong++ < 10;
    }
    const PnPTrialScore m = score_pnp_trial(t, e);
    EXPECT_DOUBLE_EQ(m.recall, 60.0 / 75.0);
    EXPECT_DOUBLE_EQ(m.precision, 60.0 / 70.0);

    // No pose, and a NaN pose: infinite errors, no success, recall and precision 0.
    PnPEstimate none;
    none.ms = 2;
    PnPEstimate nan_pose = truth_estimate(t);
    nan_pose.R(1, 1) = std::numeric_limits<double>::quiet_NaN();
    for (const PnPEstimate& bad : {none, nan_pose}) {
        const PnPTrialScore s = score_pnp_trial(t, bad);
        EXPECT_TRUE(std::isinf(s.rotation_deg));
        EXPECT_TRUE(std::isinf(s.centre_relative));
        EXPECT_FALSE(s.success);
        EXPECT_EQ(s.recall, 0.0);
        EXPECT_EQ(s.precision, 0.0);
    }
}

TEST(PnPScoring, ReportAggregates) {
    PnPAccumulator acc;
    const double inf = std::numeric_limits<double>::infinity();
    // rotation, centre, success, recall, precision, ms
    acc.add({1.0, 0.01, true, 1.0, 0.5, 4.0});
    acc.add({2.0, 0.02, true, 0.5, 1.0, 1.0});
    acc.add({inf, inf, false, 0.0, 0.0, 3.0});
    acc.add({0.5, 0.10, false, 1.0, 1.0, 2.0});
    const PnPReport r = acc.report();
    EXPECT_EQ(r.trials, 4u);
    EXPECT_EQ(r.successes, 2u);
    EXPECT_EQ(r.no_pose, 1u);
    EXPECT_DOUBLE_EQ(r.success, 0.5);
    EXPECT_EQ(r.median_rot_deg, 1.0);  // nearest rank: 2nd of 0.5, 1, 2, inf
    EXPECT_EQ(r.p90_rot_deg, inf);     // 4th
    EXPECT_EQ(r.median_pos_rel, 0.02);
    EXPECT_DOUBLE_EQ(r.recall, 2.5 / 4);
    EXPECT_DOUBLE_EQ(r.precision, 2.5 / 4);
    EXPECT_EQ(r.median_ms, 2.0);
    EXPECT_DOUBLE_EQ(r.mean_ms, 2.5);
    const std::string json = to_json(r, "\"name\":\"x\",");
    EXPECT_EQ(json.rfind("{\"name\":\"x\",\"trials\":4,\"successes\":2,\"no_pose\":1,\"success\":0.5,", 0), 0u) << json;
    EXPECT_NE(json.find("\"p90_rot_deg\":null"), std::string::npos) << json;
    EXPECT_NE(json.find("\"mean_ms\":2.5}"), std::string::npos) << json;
}
