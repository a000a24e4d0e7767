// The square-marker bench scenario and scorer (marker_scenario.hpp): the stated properties of
// the generated trials, and the metrics on hand-made results.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "lambdatwist/eval/marker_scenario.hpp"
#include "lambdatwist/eval/pnp_scoring.hpp"

using namespace lambdatwist;

namespace {

constexpr int kMarkerTrialsChecked = 2000;
constexpr double kPi = 3.14159265358979323846;

MarkerResult result_of(const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0, int count = 1,
                       const Eigen::Matrix3d& R1 = Eigen::Matrix3d::Identity(),
                       const Eigen::Vector3d& t1 = Eigen::Vector3d::Zero()) {
    MarkerResult m;
    m.count = count;
    m.R[0] = R0;
    m.t[0] = t0;
    m.R[1] = R1;
    m.t[1] = t1;
    m.us = 3;
    return m;
}

// The true pose turned by `deg` about the marker's x axis (a tilt the other way), centre kept.
Eigen::Matrix3d tilted(const MarkerTrial& t, double deg) {
    return t.R * Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

}  // namespace

TEST(MarkerScenario, CameraOfTheHeader) {
    EXPECT_EQ(kMarkerCamera.fx, 640 * std::sqrt(3.0));
    EXPECT_NEAR(2 * std::atan(kMarkerCamera.width / 2 / kMarkerCamera.fx) * 180 / kPi, 60, 1e-12);
    EXPECT_NEAR(kMarkerMaxTiltCos, std::cos(kMarkerMaxTiltDeg * kPi / 180), 1e-16);
}

TEST(MarkerScenario, DeterministicPerTrialSeedAndSigma) {
    const MarkerTrial a = generate_marker_trial(7, 3, 0.3), b = generate_marker_trial(7, 3, 0.3);
    EXPECT_EQ(a.R, b.R);
    EXPECT_EQ(a.t, b.t);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(a.pixels[i], b.pixels[i]);
    EXPECT_NE(a.t, generate_marker_trial(8, 3, 0.3).t);  // another seed
    EXPECT_NE(a.t, generate_marker_trial(7, 4, 0.3).t);  // another trial
    // Another sigma: the same marker, the same unit noise scaled.
    const MarkerTrial clean = generate_marker_trial(7, 3, 0), noisy = generate_marker_trial(7, 3, 1);
    EXPECT_EQ(clean.R, a.R);
    EXPECT_EQ(clean.t, a.t);
    for (int i = 0; i < 8; ++i)
        EXPECT_NEAR(a.pixels[i] - clean.pixels[i], 0.3 * (noisy.pixels[i] - clean.pixels[i]), 1e-9);
}

TEST(MarkerScenario, StatedProperties) {
    const ScenarioCamera& k = kMarkerCamera;
    double noise2 = 0, noise_sum = 0, min_d = 1e9, max_d = 0, max_tilt = 0, min_tilt = 90;
    int near_fronto = 0;
    for (int trial = 0; trial < kMarkerTrialsChecked; ++trial) {
        const MarkerTrial t = generate_marker_trial(1, trial, 0);
        const MarkerTrial n = generate_marker_trial(1, trial, 1);
        EXPECT_NEAR(t.R.determinant(), 1.0, 1e-12);
        EXPECT_LT((t.R * t.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
        const double d = t.t.norm();
        EXPECT_GE(d, kMarkerMinDistance);
        EXPECT_LT(d, kMarkerMaxDistance);
        min_d = std::min(min_d, d);
        max_d = std::max(max_d, d);
        // Facing the camera: the normal's angle to the line towards the camera at most 75 deg.
        const double tilt = std::acos(std::min(1.0, -t.R.col(2).dot(t.t) / d)) * 180 / kPi;
        EXPECT_LE(tilt, kMarkerMaxTiltDeg + 1e-9);
        max_tilt = std::max(max_tilt, tilt);
        min_tilt = std::min(min_tilt, tilt);
        near_fronto += tilt < 10;
        for (int i = 0; i < 4; ++i) {
            const Eigen::Vector3d p = t.R * marker_corner(i, kMarkerSize) + t.t;
            ASSERT_GT(p(2), 0);
            // Noise-free pixels are the projections, inside the image.
            EXPECT_NEAR(t.pixels[2 * i], k.fx * p(0) / p(2) + k.cx, 1e-9);
            EXPECT_NEAR(t.pixels[2 * i + 1], k.fy * p(1) / p(2) + k.cy, 1e-9);
            EXPECT_GE(t.pixels[2 * i], 0);
            EXPECT_LT(t.pixels[2 * i], k.width);
            EXPECT_GE(t.pixels[2 * i + 1], 0);
            EXPECT_LT(t.pixels[2 * i + 1], k.height);
            for (int c = 0; c < 2; ++c) {
                const double e = n.pixels[2 * i + c] - t.pixels[2 * i + c];
                noise2 += e * e;
                noise_sum += e;
            }
        }
        // The corners in the documented order: clockwise in the image (y down) seen from the front.
        const double ax = t.pixels[2] - t.pixels[0], ay = t.pixels[3] - t.pixels[1];
        const double bx = t.pixels[6] - t.pixels[0], by = t.pixels[7] - t.pixels[1];
        EXPECT_GT(ax * by - ay * bx, 0) << "corner order (trial " << trial << ")";
    }
    const double m = 8.0 * kMarkerTrialsChecked;
    EXPECT_NEAR(std::sqrt(noise2 / m), 1.0, 0.03);  // sigma 1 px: 16,000 values
    EXPECT_NEAR(noise_sum / m, 0.0, 0.03);
    // The ranges are covered (the near end thins out: close markers rarely fit in the image).
    EXPECT_LT(min_d, 0.3);
    EXPECT_GT(max_d, 1.9);
    EXPECT_GT(max_tilt, 70);
    EXPECT_LT(min_tilt, 2);
    // Uniform tilt in [0, 75]: 10/75 of the trials below 10 deg (not 2 %, as uniform on the cap).
    EXPECT_NEAR(near_fronto / static_cast<double>(kMarkerTrialsChecked), 10.0 / 75, 0.03);
}

TEST(MarkerScenario, TrialAndResultRoundTrip) {
    const MarkerTrial t = generate_marker_trial(2, 5, 1);
    double buf[kMarkerTrialDoubles];
    encode_marker_trial(t, buf);
    const MarkerTrial u = decode_marker_trial(buf);
    EXPECT_EQ(u.R, t.R);
    EXPECT_EQ(u.t, t.t);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(u.pixels[i], t.pixels[i]);
    const MarkerResult m = result_of(t.R, t.t, 2, tilted(t, 30), t.t * 2);
    double rb[kMarkerResultDoubles];
    encode_marker_result(m, rb);
    const MarkerResult r = decode_marker_result(rb);
    EXPECT_EQ(r.count, 2);
    EXPECT_EQ(r.R[1], m.R[1]);
    EXPECT_EQ(r.t[1], m.t[1]);
    EXPECT_EQ(r.us, 3);
}

TEST(MarkerScorer, TruthFlipAndFailure) {
    const MarkerTrial t = generate_marker_trial(3, 0, 0);
    // The truth: no error, no flip, within; reprojection 0 on noise-free corners.
    MarkerTrialScore s = score_marker_trial(t, result_of(t.R, t.t));
    EXPECT_FALSE(s.failed);
    EXPECT_NEAR(s.rotation_deg, 0, 1e-6);
    EXPECT_NEAR(s.position_rel, 0, 1e-15);
    EXPECT_LT(s.reprojection_px, 1e-9);
    // A flipped first pose (20 deg off) with the truth second: a flip, but within.
    const MarkerTrialScore flip = score_marker_trial(t, result_of(tilted(t, 20), t.t, 2, t.R, t.t));
    EXPECT_NEAR(flip.rotation_deg, 20, 1e-9);
    EXPECT_NEAR(flip.min_rotation_deg, 0, 1e-6);
    EXPECT_GT(flip.reprojection_px, 1);
    // The same flipped pose alone; a 4 deg error; no pose; a NaN pose.
    const MarkerTrialScore alone = score_marker_trial(t, result_of(tilted(t, 20), t.t));
    const MarkerTrialScore small = score_marker_trial(t, result_of(tilted(t, 4), t.t));
    const MarkerTrialScore none = score_marker_trial(t, result_of(t.R, t.t, 0));
    Eigen::Matrix3d nan = t.R;
    nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
    const MarkerTrialScore bad = score_marker_trial(t, result_of(nan, t.t));
    EXPECT_TRUE(none.failed);
    EXPECT_TRUE(bad.failed);
    EXPECT_TRUE(std::isinf(none.rotation_deg));
    MarkerAccumulator acc;
    for (const MarkerTrialScore& x : {s, flip, alone, small, none, bad}) acc.add(x);
    const MarkerReport r = acc.report();
    EXPECT_EQ(r.trials, 6u);
    EXPECT_EQ(r.failures, 2u);
    EXPECT_EQ(r.flips, 2u);   // flip, alone
    EXPECT_EQ(r.within, 3u);  // s, flip (its second pose), small
    EXPECT_DOUBLE_EQ(r.flip_rate, 2.0 / 6);
    EXPECT_DOUBLE_EQ(r.within_rate, 0.5);
    // Rotation errors 0, 20, 20, 4, inf, inf: nearest rank median (3rd) 20, p90 (6th) inf.
    EXPECT_NEAR(r.median_rot_deg, 20, 1e-9);
    EXPECT_TRUE(std::isinf(r.p90_rot_deg));
    EXPECT_EQ(r.median_us, 3);
    const std::string json = to_json(r);
    EXPECT_NE(json.find("\"flips\":2,"), std::string::npos) << json;
    EXPECT_NE(json.find("\"p90_rot_deg\":null"), std::string::npos) << json;
}
