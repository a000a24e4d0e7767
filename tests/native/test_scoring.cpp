// The Table 1 metrics on hand-made pose sets.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/scoring.hpp"

using namespace lambdatwist;

namespace {

Sample a_sample() { return generate_samples(Dataset::generic, 1, 17)[0]; }

CameraPose pose_of(const Sample& s) {
    CameraPose p;
    p.R = s.R;
    p.t = s.t;
    return p;
}

Eigen::Matrix3d small_rotation(double angle) {
    return Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
}

}  // namespace

void expect_counts(const SampleScore& score, int unique, int duplicates, int invalid) {
    EXPECT_EQ(score.unique, unique);
    EXPECT_EQ(score.duplicates, duplicates);
    EXPECT_EQ(score.invalid, invalid);
}

TEST(Scoring, ExactPoseIsASuccessWithZeroError) {
    const Sample s = a_sample();
    const CameraPose p = pose_of(s);
    const SampleScore score = score_sample(s, &p, 1);
    EXPECT_EQ(score.error, 0);
    expect_counts(score, 1, 0, 0);
}

TEST(Scoring, ErrorIsTheL1SumOfRotationAndTranslationDifferences) {
    const Sample s = a_sample();
    CameraPose p = pose_of(s);
    p.t += Eigen::Vector3d(1e-7, -2e-7, 0);
    p.R(0, 0) += 3e-7;  // not a rotation any more, but within the validity tolerance
    EXPECT_NEAR(pose_error(s, p.R, p.t), 6e-7, 1e-15);
}

TEST(Scoring, MinimumOverPosesDuplicatesAndInvalid) {
    const Sample s = a_sample();
    CameraPose poses[4];
    poses[0] = pose_of(s);
    poses[0].R = small_rotation(1e-3) * s.R;  // a distinct, wrong pose
    poses[1] = pose_of(s);                    // the truth
    poses[2] = pose_of(s);
    poses[2].R = small_rotation(1e-8) * s.R;  // duplicate of the truth (|dR|_1 < 1e-6)
    poses[3] = pose_of(s);
    poses[3].R *= 1.01;  // not in SO(3): invalid
    const SampleScore score = score_sample(s, poses, 4);
    EXPECT_LT(score.error, 1e-7);
    EXPECT_EQ(score.solutions, 4);
    expect_counts(score, 2, 1, 1);
}

TEST(Scoring, PointBehindTheCameraOrNaNIsInvalid) {
    const Sample s = a_sample();
    CameraPose p = pose_of(s);
    p.t = -p.t - 2 * s.R * s.x[0];  // moves the camera so that x1 has negative depth
    EXPECT_FALSE(pose_is_valid(s, p.R, p.t));
    CameraPose q = pose_of(s);
    q.t(1) = std::nan("");
    EXPECT_FALSE(pose_is_valid(s, q.R, q.t));
    const SampleScore score = score_sample(s, &q, 1);
    EXPECT_TRUE(std::isinf(score.error));
    EXPECT_EQ(score.invalid, 1);
}

TEST(Scoring, AccumulatorCountsAndPercentiles) {
    AccuracyAccumulator acc;
    for (int k = 1; k <= 1000; ++k) {
        SampleScore sc{k <= 990 ? k * 1e-12 : 1.0, k <= 995, 2, 2, 0, 0};
        acc.add(sc);
    }
    acc.add(SampleScore{std::numeric_limits<double>::infinity(), false, 0, 0, 0, 0});  // no solution
    const AccuracyReport r = acc.report();
    EXPECT_EQ(r.samples, 1001u);
    EXPECT_EQ(r.successes, 990u);
    EXPECT_EQ(r.failures, 11u);
    EXPECT_EQ(r.scale_free_failures, 6u);
    EXPECT_EQ(r.solutions, 2000u);
    EXPECT_NEAR(r.mean_solutions, 2000.0 / 1001, 1e-12);
    EXPECT_NEAR(r.p50, 501e-12, 1e-20);
    EXPECT_NEAR(r.p90, 901e-12, 1e-20);
    EXPECT_EQ(r.p99, 1.0);
    EXPECT_TRUE(std::isinf(r.max_error));
    const std::string json = to_json(r, "\"dataset\":\"x\",");
    for (const char* key :
         {"\"dataset\":\"x\"", "\"samples\":1001", "\"successes\":990", "\"failures\":11", "\"scale_free_failures\":6",
          "\"mean_solutions\":", "\"unique\":2000", "\"duplicates\":0", "\"invalid\":0", "\"max_error\":null"})
        EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
}

// The scale-free criterion: 1e-6 rad of rotation and 1e-6 of the scene's extent from the camera
// in t, whatever the scene's size; the absolute pose_error judges a 1 km scene by 1e-6 m.
TEST(Scoring, ScaleFreeSuccessScalesWithTheScene) {
    for (double scale : {1e-3, 1.0, 1e4}) {
        Sample s = generate_samples(Dataset::generic, 1, 3)[0];
        for (int i = 0; i < 3; ++i) s.x[i] *= scale;
        s.t *= scale;
        const Eigen::Vector3d c = -s.R.transpose() * s.t;
        double extent = 0;
        for (int i = 0; i < 3; ++i) extent = std::max(extent, (s.x[i] - c).norm());
        EXPECT_TRUE(scale_free_success(s, s.R, s.t));
        const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 2) / 3;
        EXPECT_TRUE(scale_free_success(s, s.R, s.t + 0.9e-6 * extent * dir)) << scale;
        EXPECT_FALSE(scale_free_success(s, s.R, s.t + 1.1e-6 * extent * dir)) << scale;
        // A rotation of 0.9e-6 rad passes, 1.1e-6 rad does not.
        for (double angle : {0.9e-6, 1.1e-6}) {
            const Eigen::Matrix3d Rd = Eigen::AngleAxisd(angle, dir).toRotationMatrix() * s.R;
            EXPECT_EQ(scale_free_success(s, Rd, s.t), angle < 1e-6) << scale << " " << angle;
        }
    }
}
