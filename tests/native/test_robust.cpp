// The robust estimator: LM convergence and Jacobians, RANSAC on outliers, determinism, planar
// markers, distortion, and a typed status for every bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "lambdatwist/eval/pnp_scoring.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "random_draws.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/robust_lm.hpp"
#include "robust_scene.hpp"
#include "special_values.hpp"

using namespace lambdatwist;
using robust_test::make_scene;
using robust_test::Scene;

namespace {

double pose_distance(const CameraPose& a, const CameraPose& b) {
    return std::max((a.R - b.R).cwiseAbs().maxCoeff(), (a.t - b.t).cwiseAbs().maxCoeff());
}

CameraPose perturbed(const CameraPose& p, std::mt19937_64& rng, double rot_rad, double trans) {
    std::normal_distribution<double> N(0, 1);
    const Eigen::Vector3d axis = test_draws::draw3(N, rng).normalized();
    CameraPose q = p;
    q.R = Eigen::AngleAxisd(rot_rad, axis).toRotationMatrix() * p.R;
    q.t = p.t + trans * test_draws::draw3(N, rng).normalized();
    return q;
}

int count(const std::vector<std::uint8_t>& v) {
    int c = 0;
    for (auto x : v) c += x;
    return c;
}

}  // namespace

TEST(RobustLM, ConvergesFromPerturbedPosesToTheTruthOnExactData) {
    // Far starts (6 degrees, 0.2 units: tens of pixels of error) with the smooth losses, or with
    // the truncated one at a threshold that keeps every point; near starts (0.3 degrees) with
    // the default truncated loss at 4 px.
    struct Case {
        RobustLoss loss;
        double threshold, rot, trans;
    };
    const Case cases[] = {{RobustLoss::huber, 4, 0.1, 0.2},
                          {RobustLoss::cauchy, 4, 0.1, 0.2},
                          {RobustLoss::truncated, 1e4, 0.1, 0.2},
                          {RobustLoss::truncated, 4, 0.005, 0.005}};
    std::mt19937_64 rng(7);
    for (const Case& c : cases) {
        for (int trial = 0; trial < 30; ++trial) {
            const Scene s = make_scene(100 + trial, 30, 0, 0);
            const CameraPose start = perturbed(s.truth, rng, c.rot, c.trans);
            ASSERT_GT(pose_distance(start, s.truth), 1e-3);
            RansacOptions o;
            o.loss = c.loss;
            o.threshold = c.threshold;
            RansacResult r;
            ASSERT_EQ(refine_pose(s.pixels.data(), s.points.data(), 30, s.camera, start, o, &r), PnPStatus::ok);
            EXPECT_LT(pose_distance(r.pose, s.truth), 1e-9)
                << "loss " << static_cast<int>(c.loss) << " trial " << trial;
            EXPECT_EQ(r.num_inliers, 30);
            EXPECT_EQ(r.refinements, 1);
            EXPECT_GT(r.iterations, 1);
            EXPECT_LT(r.score, 1e-12);
        }
    }
}

TEST(RobustLM, JacobianMatchesFiniteDifferences) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> N(0, 1);
    for (int mode = 0; mode < 2; ++mode) {  // pixels, then bearings
        const Scene s = make_scene(11, 20, 0, 0.5);
        detail::PnPProblem pb;
        if (mode == 0) {
            ASSERT_EQ(detail::prepare_pixels(s.pixels.data(), s.points.data(), 20, s.camera, &pb), PnPStatus::ok);
        } else {
            std::vector<double> b(60);
            for (int i = 0; i < 20; ++i) {  // bearings of the noisy pixels, in all directions of length
                const double len = 0.5 + i;
                b[3 * i] = len * (s.pixels[2 * i] - 320) / 500;
                b[3 * i + 1] = len * (s.pixels[2 * i + 1] - 240) / 500;
                b[3 * i + 2] = len;
            }
            ASSERT_EQ(detail::prepare_bearings(b.data(), s.points.data(), 20, &pb), PnPStatus::ok);
        }
        const detail::PoseRt P = detail::to_rt(perturbed(s.truth, rng, 0.05, 0.05));
        const detail::F2 s12{pb.s1, pb.s2};
        for (const auto& k : pb.pts) {
            detail::F2 r, J[6];  // row 0 in lane 0, row 1 in lane 1
            ASSERT_TRUE(detail::error_rows(k, P, s12, &r, J));
            EXPECT_NEAR(r[0] * r[0] + r[1] * r[1], detail::squared_error(k, P, pb.s1, pb.s2), 1e-9 * (1 + r[0] * r[0]));
            for (int c = 0; c < 6; ++c) {
                const double h = 1e-6;
                double d[6] = {0, 0, 0, 0, 0, 0};
                detail::PoseRt plus = P, minus = P;
                d[c] = h;
                detail::apply_update(d, &plus);
                d[c] = -h;
                detail::apply_update(d, &minus);
                detail::F2 rp, rm, Jd[6];
                ASSERT_TRUE(detail::error_rows(k, plus, s12, &rp, Jd));
                ASSERT_TRUE(detail::error_rows(k, minus, s12, &rm, Jd));
                for (int row = 0; row < 2; ++row) {
                    const double fd = (rp[row] - rm[row]) / (2 * h);
                    EXPECT_NEAR(J[c][row], fd, 1e-6 * (1 + std::fabs(fd))) << "mode " << mode << " col " << c;
                }
            }
        }
    }
}

TEST(RobustLM, ExponentialMapIsARotation) {
    const double deltas[][6] = {
        {1e-12, 0, 0, 0, 0, 0}, {0.3, -0.2, 0.1, 0, 0, 0}, {2.5, 1.0, -1.5, 1, 2, 3}, {40, -3, 7, 0, 0, 0}};
    for (const auto& d : deltas) {
        detail::PoseRt P = detail::to_rt(CameraPose());
        detail::apply_update(d, &P);
        Eigen::Matrix3d R;
        for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = P.R[i];
        const Eigen::Vector3d w(d[0], d[1], d[2]);
        const Eigen::Matrix3d expected = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
        EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), 1e-13 * (1 + w.norm()));
        EXPECT_EQ(P.t[0], d[3]);
    }
    // Absurd steps (an LM step that blew up) still give a rotation, never NaN.
    for (double a : {1e6, 1e30, 1e200, 1.7e308}) {
        const double d[6] = {a, -a / 3, 0, 0, 0, 0};
        detail::PoseRt P = detail::to_rt(CameraPose());
        detail::apply_update(d, &P);
        Eigen::Matrix3d R;
        for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = P.R[i];
        ASSERT_TRUE(R.allFinite()) << a;
        EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12) << a;
    }
}

TEST(Ransac, FindsExactlyTheInliersOnNoiseFree50PercentOutliers) {
    for (int trial = 0; trial < 20; ++trial) {
        const Scene s = make_scene(200 + trial, 100, 0.5, 0);
        RansacResult r;
        ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, s.camera, RansacOptions{}, &r),
                  PnPStatus::ok);
        EXPECT_LT(pose_distance(r.pose, s.truth), 1e-9) << "trial " << trial;
        // Expected mask: points within the threshold under the true pose (a replaced pixel may
        // land within 4 px of its true projection by chance).
        int expected = 0;
        for (int i = 0; i < 100; ++i) {
            double uv[2];
            ASSERT_TRUE(project(s.camera, s.truth, &s.points[3 * i], uv));
            const double e2 = std::pow(uv[0] - s.pixels[2 * i], 2) + std::pow(uv[1] - s.pixels[2 * i + 1], 2);
            const int in = e2 < 16;
            expected += in;
            EXPECT_EQ(r.inliers[i], in) << "trial " << trial << " point " << i;
            if (!s.outlier[i]) EXPECT_EQ(r.inliers[i], 1);
        }
        EXPECT_EQ(r.num_inliers, expected);
        EXPECT_EQ(count(r.inliers), r.num_inliers);
        EXPECT_GE(r.refinements, 2);  // at least one local optimisation and the final one
        EXPECT_GT(r.iterations, 0);
        EXPECT_LE(r.iterations, 1000);
    }
}

TEST(Ransac, NoisyScenesWithOutliersAreSolvedWithEveryLoss) {
    const std::pair<int, double> cases[] = {{50, 0}, {100, 0.25}, {100, 0.5}, {200, 0.75}};
    for (RobustLoss loss : {RobustLoss::truncated, RobustLoss::huber, RobustLoss::cauchy}) {
        for (const auto& [n, ratio] : cases) {
            int ok = 0;
            for (int trial = 0; trial < 10; ++trial) {
                const Scene s = make_scene(300 + trial, n, ratio, 1.0);
                RansacOptions o;
                o.loss = loss;
                o.seed = trial;
                RansacResult r;
                ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), n, s.camera, o, &r), PnPStatus::ok);
                const double rot = rotation_error_deg(r.pose.R, s.truth.R);
                const double pos = (r.pose.center() - s.truth.center()).norm() / s.truth.center().norm();
                ok += rot < 1 && pos < 0.02;
            }
            EXPECT_GE(ok, 10) << "loss " << static_cast<int>(loss) << " n " << n << " outliers " << ratio;
        }
    }
}

TEST(Ransac, DeterministicForASeed) {
    const Scene s = make_scene(42, 100, 0.5, 1.0);
    RansacOptions o;
    o.seed = 1234;
    RansacResult a, b, c;
    ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, s.camera, o, &a), PnPStatus::ok);
    ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, s.camera, o, &b), PnPStatus::ok);
    EXPECT_EQ(std::memcmp(a.pose.R.data(), b.pose.R.data(), 9 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.pose.t.data(), b.pose.t.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(a.inliers, b.inliers);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.refinements, b.refinements);
    EXPECT_EQ(a.score, b.score);
    // Another seed draws other samples (iteration counts or poses differ in some of 5 seeds).
    bool differs = false;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        o.seed = seed;
        ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, s.camera, o, &c), PnPStatus::ok);
        differs = differs || c.iterations != a.iterations || c.pose.t != a.pose.t;
    }
    EXPECT_TRUE(differs);
}

// Each RansacOptions field alone against the defaults: a case where it must change the result
// or the iteration count, and one where it must not (seed: DeterministicForASeed above). The
// noisy scene: 100 points, 50 % outliers, 1 px noise, where the defaults stop adaptively after
// 143 iterations (w = 0.5: log(1e-4) / log(1 - 0.5^4)).
namespace {

struct Outcome {
    PnPStatus status;
    RansacResult r;
};

Outcome run_with(const Scene& s, const RansacOptions& o) {
    Outcome out;
    const int n = static_cast<int>(s.outlier.size());
    out.status = estimate_absolute_pose(s.pixels.data(), s.points.data(), n, s.camera, o, &out.r);
    return out;
}

bool same_bits(const RansacResult& a, const RansacResult& b) {
    return std::memcmp(a.pose.R.data(), b.pose.R.data(), 9 * sizeof(double)) == 0 &&
           std::memcmp(a.pose.t.data(), b.pose.t.data(), 3 * sizeof(double)) == 0 && a.inliers == b.inliers &&
           a.iterations == b.iterations && a.refinements == b.refinements && a.score == b.score;
}

const Scene& noisy_scene() {
    static const Scene s = make_scene(40, 100, 0.5, 1.0);
    return s;
}

const Scene& exact_scene() {  // every point an inlier, no noise
    static const Scene s = make_scene(43, 50, 0, 0);
    return s;
}

}  // namespace

TEST(RansacOptionsEach, DefaultsOnTheNoisySceneStopAdaptively) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    ASSERT_EQ(d.status, PnPStatus::ok);
    EXPECT_GT(d.r.iterations, 100);
    EXPECT_LT(d.r.iterations, 300);
    EXPECT_LT(rotation_error_deg(d.r.pose.R, noisy_scene().truth.R), 1);
}

TEST(RansacOptionsEach, Threshold) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    RansacOptions o;
    o.threshold = 2;  // must change: 1 px noise puts some true inliers beyond 2 px
    const Outcome t = run_with(noisy_scene(), o);
    ASSERT_EQ(t.status, PnPStatus::ok);
    EXPECT_LT(t.r.num_inliers, d.r.num_inliers);
    EXPECT_LT(t.r.score, 4.0 * t.r.inliers.size());  // the MSAC score is capped at threshold^2 per point
    // Must not change: exact data, all inliers: the truth and every point, at any threshold.
    for (double threshold : {1.0, 4.0, 16.0}) {
        o.threshold = threshold;
        const Outcome e = run_with(exact_scene(), o);
        ASSERT_EQ(e.status, PnPStatus::ok) << threshold;
        EXPECT_LT(pose_distance(e.r.pose, exact_scene().truth), 1e-9) << threshold;
        EXPECT_EQ(e.r.num_inliers, 50) << threshold;
    }
}

TEST(RansacOptionsEach, Confidence) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    RansacOptions o;
    // Must change: a lower confidence needs fewer samples (0.99: 72 at w = 0.5).
    for (double confidence : {0.5, 0.99}) {
        o.confidence = confidence;
        const Outcome c = run_with(noisy_scene(), o);
        ASSERT_EQ(c.status, PnPStatus::ok) << confidence;
        EXPECT_LT(c.r.iterations, d.r.iterations) << confidence;
    }
    o.confidence = 0.99;
    EXPECT_EQ(run_with(noisy_scene(), o).r.iterations, 72);
    // Must not change: with every point an inlier the count needed is 0 after the first model,
    // whatever the confidence, so the same bits.
    const Outcome e = run_with(exact_scene(), RansacOptions{});
    ASSERT_EQ(e.status, PnPStatus::ok);
    for (double confidence : {0.1, 0.5, 0.999999}) {
        o.confidence = confidence;
        EXPECT_TRUE(same_bits(run_with(exact_scene(), o).r, e.r)) << confidence;
    }
}

TEST(RansacOptionsEach, MinIterations) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    RansacOptions o;
    o.min_iterations = 300;  // must change: more than the adaptive count
    const Outcome m = run_with(noisy_scene(), o);
    ASSERT_EQ(m.status, PnPStatus::ok);
    EXPECT_EQ(m.r.iterations, 300);
    o.min_iterations = 500;
    EXPECT_EQ(run_with(exact_scene(), o).r.iterations, 500);  // even where 1 would do
    o.min_iterations = 5;                                     // must not change: fewer than the adaptive count
    EXPECT_TRUE(same_bits(run_with(noisy_scene(), o).r, d.r));
}

TEST(RansacOptionsEach, MaxIterations) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    ASSERT_GT(d.r.iterations, 40);
    RansacOptions o;
    // Must change: the loop stops at the cap with a model found (the branch where the cap, not
    // the adaptive count, ends the search), and returns that model.
    o.max_iterations = 40;
    const Outcome m = run_with(noisy_scene(), o);
    ASSERT_EQ(m.status, PnPStatus::ok);
    EXPECT_EQ(m.r.iterations, 40);
    EXPECT_GE(m.r.refinements, 2);
    EXPECT_LT(rotation_error_deg(m.r.pose.R, noisy_scene().truth.R), 1);
    // A cap of one sample: a model only if that sample was clean; never more iterations.
    o.max_iterations = 1;
    const Outcome one = run_with(noisy_scene(), o);
    EXPECT_EQ(one.r.iterations, 1);
    EXPECT_TRUE(one.status == PnPStatus::ok || one.status == PnPStatus::no_model);
    // Must not change: a cap above the adaptive count.
    o.max_iterations = 1000;
    EXPECT_TRUE(same_bits(run_with(noisy_scene(), o).r, d.r));
}

TEST(RansacOptionsEach, Loss) {
    const Scene s = make_scene(41, 100, 0.25, 1.0);
    // Must change: refine_pose runs the LM on every point, outliers included, so each loss
    // converges elsewhere; in the estimator (LM on the current inliers only) Cauchy still moves
    // the pose, Huber (quadratic within the threshold) does not there.
    RansacOptions o;
    std::vector<Eigen::Vector3d> t_refined;
    for (RobustLoss loss : {RobustLoss::truncated, RobustLoss::huber, RobustLoss::cauchy}) {
        o.loss = loss;
        RansacResult r;
        ASSERT_EQ(refine_pose(s.pixels.data(), s.points.data(), 100, s.camera, s.truth, o, &r), PnPStatus::ok);
        for (const auto& t : t_refined) EXPECT_GT((r.pose.t - t).norm(), 1e-6) << static_cast<int>(loss);
        t_refined.push_back(r.pose.t);
    }
    o = RansacOptions{};
    const Outcome truncated = run_with(s, o);
    o.loss = RobustLoss::cauchy;
    const Outcome cauchy = run_with(s, o);
    ASSERT_EQ(cauchy.status, PnPStatus::ok);
    EXPECT_FALSE(same_bits(cauchy.r, truncated.r));
    // Must not change: without refinement no loss is used (the MSAC score selects).
    o = RansacOptions{};
    o.refine = false;
    const Outcome plain = run_with(s, o);
    for (RobustLoss loss : {RobustLoss::huber, RobustLoss::cauchy}) {
        o.loss = loss;
        EXPECT_TRUE(same_bits(run_with(s, o).r, plain.r)) << static_cast<int>(loss);
    }
}

TEST(RansacOptionsEach, Refine) {
    const Outcome d = run_with(noisy_scene(), RansacOptions{});
    RansacOptions o;
    o.refine = false;  // must change: no LM run, and the best minimal sample scores worse
    const Outcome r = run_with(noisy_scene(), o);
    ASSERT_EQ(r.status, PnPStatus::ok);
    EXPECT_EQ(r.r.refinements, 0);
    EXPECT_GE(d.r.refinements, 2);
    EXPECT_GT(r.r.score, d.r.score);
    EXPECT_LT(rotation_error_deg(r.r.pose.R, noisy_scene().truth.R), 5);
    // Must not change: on exact data the minimal sample is already the truth.
    const Outcome e = run_with(exact_scene(), o);
    ASSERT_EQ(e.status, PnPStatus::ok);
    EXPECT_EQ(e.r.refinements, 0);
    EXPECT_LT(pose_distance(e.r.pose, exact_scene().truth), 1e-9);
    EXPECT_LT(pose_distance(run_with(exact_scene(), RansacOptions{}).r.pose, exact_scene().truth), 1e-9);
}

TEST(Ransac, BearingVariantRecoversTheTruth) {
    const Scene s = make_scene(46, 100, 0.5, 0);
    std::vector<double> b(300);
    for (int i = 0; i < 100; ++i) {  // bearings with assorted lengths
        const double len = 0.1 + 0.37 * i;
        b[3 * i] = len * (s.pixels[2 * i] - 320) / 500;
        b[3 * i + 1] = len * (s.pixels[2 * i + 1] - 240) / 500;
        b[3 * i + 2] = len;
    }
    RansacOptions o;
    o.threshold = 4.0 / 500;  // radians
    RansacResult r;
    ASSERT_EQ(estimate_absolute_pose_bearings(b.data(), s.points.data(), 100, o, &r), PnPStatus::ok);
    EXPECT_LT(pose_distance(r.pose, s.truth), 1e-9);
    for (int i = 0; i < 100; ++i)
        if (!s.outlier[i]) EXPECT_EQ(r.inliers[i], 1);
}

TEST(Camera, UndistortInvertsTheForwardModel) {
    const Camera cams[] = {{500, 500, 320, 240, -0.28, 0.07, 0.001, -0.0005, 0.0},
                           {600, 610, 300, 250, 0.1, -0.05, -0.002, 0.001, 0.01},
                           {500, 500, 320, 240, -0.1, 0, 0, 0, 0}};
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-0.6, 0.6);
    for (const Camera& c : cams) {
        for (int i = 0; i < 2000; ++i) {
            const double x = U(rng), y = U(rng);
            double xd, yd, xu, yu;
            distort(c, x, y, &xd, &yd);
            ASSERT_TRUE(undistort(c, xd, yd, &xu, &yu)) << x << " " << y;
            EXPECT_NEAR(xu, x, 1e-12);
            EXPECT_NEAR(yu, y, 1e-12);
        }
    }
    // Far beyond the fold of a barrel model there is no inverse: reported, not a garbage point.
    double xu, yu;
    EXPECT_FALSE(undistort(Camera{500, 500, 320, 240, -0.5, 0, 0, 0, 0}, 5.0, 5.0, &xu, &yu));
}

TEST(Ransac, DistortedPixelsAreUndistortedBeforeSolving) {
    const Camera cam{500, 500, 320, 240, -0.2, 0.05, 0.001, -0.001, 0};
    const Scene s = make_scene(47, 100, 0.25, 0, false, cam);
    RansacResult r;
    ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, cam, RansacOptions{}, &r), PnPStatus::ok);
    EXPECT_LT(pose_distance(r.pose, s.truth), 1e-9);
    // Ignoring the distortion gives a visibly different pose (the test is not vacuous).
    RansacResult plain;
    estimate_absolute_pose(s.pixels.data(), s.points.data(), 100, Camera{500, 500, 320, 240}, RansacOptions{}, &plain);
    EXPECT_GT(pose_distance(plain.pose, s.truth), 1e-3);
}

TEST(P4P, PlanarMarkersAreSolvedExactly) {
    std::mt19937_64 rng(9);
    const double corners[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const Camera cam{500, 500, 320, 240};
    int solved = 0;
    for (int trial = 0; trial < 500; ++trial) {
        const CameraPose truth = robust_test::look_at_origin(rng, true);
        double px[8];
        bool visible = true;
        for (int i = 0; i < 4; ++i) visible = visible && project(cam, truth, corners + 3 * i, px + 2 * i);
        ASSERT_TRUE(visible);
        CameraPose p;
        ASSERT_EQ(solve_p4p(px, corners, cam, &p), PnPStatus::ok);
        solved += pose_distance(p, truth) < 1e-9;
    }
    EXPECT_EQ(solved, 500);
}

TEST(Ransac, PlanarScenesWithOutliers) {
    int ok = 0;
    for (int trial = 0; trial < 50; ++trial) {
        const Scene s = make_scene(500 + trial, 50, 0.25, 1.0, true);
        RansacResult r;
        ASSERT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 50, s.camera, RansacOptions{}, &r),
                  PnPStatus::ok);
        ok += rotation_error_deg(r.pose.R, s.truth.R) < 5 &&
              (r.pose.center() - s.truth.center()).norm() < 0.05 * s.truth.center().norm();
    }
    EXPECT_GE(ok, 49);
}

TEST(RobustBadInput, EveryDegenerateInputGetsATypedStatus) {
    const Scene s = make_scene(48, 10, 0, 0.5);
    const Camera cam = s.camera;
    const RansacOptions o;
    RansacResult r;
    auto run = [&](const std::vector<double>& px, const std::vector<double>& X, int n, const Camera& c,
                   const RansacOptions& opt) {
        r.num_inliers = 99;
        const PnPStatus st = estimate_absolute_pose(px.data(), X.data(), n, c, opt, &r);
        if (st != PnPStatus::ok) EXPECT_EQ(r.num_inliers, 0);
        return st;
    };
    EXPECT_EQ(run(s.pixels, s.points, 3, cam, o), PnPStatus::too_few_points);
    EXPECT_EQ(run(s.pixels, s.points, 0, cam, o), PnPStatus::too_few_points);
    EXPECT_EQ(run(s.pixels, s.points, -5, cam, o), PnPStatus::too_few_points);
    std::vector<double> same(30);
    for (int i = 0; i < 10; ++i) same[3 * i] = same[3 * i + 1] = same[3 * i + 2] = 0.25;
    EXPECT_EQ(run(s.pixels, same, 10, cam, o), PnPStatus::degenerate_points);
    std::vector<double> line(30);
    for (int i = 0; i < 10; ++i) {
        line[3 * i] = 0.1 * i;
        line[3 * i + 1] = -0.3 * i + 1;
        line[3 * i + 2] = 0.2 * i;
    }
    EXPECT_EQ(run(s.pixels, line, 10, cam, o), PnPStatus::degenerate_points);
    for (double bad : {kNaN, kInf, -kInf}) {
        auto px = s.pixels;
        px[7] = bad;
        EXPECT_EQ(run(px, s.points, 10, cam, o), PnPStatus::non_finite_input);
        auto X = s.points;
        X[29] = bad;
        EXPECT_EQ(run(s.pixels, X, 10, cam, o), PnPStatus::non_finite_input);
        Camera c = cam;
        c.k2 = bad;
        EXPECT_EQ(run(s.pixels, s.points, 10, c, o), PnPStatus::invalid_camera);
    }
    for (double f : {0.0, -500.0, kNaN}) {
        Camera c = cam;
        c.fy = f;
        EXPECT_EQ(run(s.pixels, s.points, 10, c, o), PnPStatus::invalid_camera);
    }
    RansacOptions bad = o;
    bad.threshold = 0;
    EXPECT_EQ(run(s.pixels, s.points, 10, cam, bad), PnPStatus::invalid_argument);
    for (double t : {-1.0, 1e-151, 1e151, kNaN, kInf}) {  // a square that overflows or underflows is refused
        bad = o;
        bad.threshold = t;
        EXPECT_EQ(run(s.pixels, s.points, 10, cam, bad), PnPStatus::invalid_argument) << t;
    }
    bad = o;
    bad.confidence = 1.5;
    EXPECT_EQ(run(s.pixels, s.points, 10, cam, bad), PnPStatus::invalid_argument);
    bad = o;
    bad.max_iterations = 0;
    EXPECT_EQ(run(s.pixels, s.points, 10, cam, bad), PnPStatus::invalid_argument);
    bad = o;
    bad.loss = static_cast<RobustLoss>(17);
    EXPECT_EQ(run(s.pixels, s.points, 10, cam, bad), PnPStatus::invalid_argument);
    EXPECT_EQ(estimate_absolute_pose(nullptr, s.points.data(), 10, cam, o, &r), PnPStatus::invalid_argument);
    EXPECT_EQ(estimate_absolute_pose(s.pixels.data(), s.points.data(), 10, cam, o, nullptr),
              PnPStatus::invalid_argument);
    // Every pixel the same: no sample has a pose, so no model (with a typed status).
    std::vector<double> one(20, 100.0);
    EXPECT_EQ(run(one, s.points, 10, cam, o), PnPStatus::no_model);
    // Bearings: a zero bearing.
    std::vector<double> b(30, 1.0);
    b[3] = b[4] = b[5] = 0;
    EXPECT_EQ(estimate_absolute_pose_bearings(b.data(), s.points.data(), 10, o, &r), PnPStatus::degenerate_points);
    // refine_pose: a NaN or non-rotation initial pose.
    CameraPose init = s.truth;
    init.t(1) = kNaN;
    EXPECT_EQ(refine_pose(s.pixels.data(), s.points.data(), 10, cam, init, o, &r), PnPStatus::non_finite_input);
    init = s.truth;
    init.R *= 2;
    EXPECT_EQ(refine_pose(s.pixels.data(), s.points.data(), 10, cam, init, o, &r), PnPStatus::invalid_argument);
    // P4P: collinear or identical corners.
    CameraPose p;
    EXPECT_EQ(solve_p4p(s.pixels.data(), line.data(), cam, &p), PnPStatus::degenerate_points);
    EXPECT_EQ(solve_p4p(s.pixels.data(), same.data(), cam, &p), PnPStatus::degenerate_points);
    auto px = s.pixels;
    px[0] = kNaN;
    EXPECT_EQ(solve_p4p(px.data(), s.points.data(), cam, &p), PnPStatus::non_finite_input);
    // The estimator still works after every rejection (no state left behind).
    ASSERT_EQ(run(s.pixels, s.points, 10, cam, o), PnPStatus::ok);
    EXPECT_LT(rotation_error_deg(r.pose.R, s.truth.R), 1);
    EXPECT_STREQ(to_string(PnPStatus::degenerate_points), "degenerate_points");
}

TEST(RobustBadInput, RandomAndExtremeInputNeverGivesANonFinitePose) {
    // Garbage of every scale (including values whose products overflow), duplicated points,
    // all-outlier pixels: a typed status, and on ok a finite pose with R in SO(3).
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> U(-1, 1);
    std::uniform_int_distribution<int> pick(0, 5);
    const double scales[] = {1e-300, 1e-150, 1e-8, 1, 1e8, 1e150, 1e300};
    int ok = 0;
    for (int trial = 0; trial < 600; ++trial) {
        const int n = 4 + trial % 30;
        std::vector<double> px(2 * n), X(3 * n);
        const double sx = scales[trial % 7], sp = scales[(trial / 7) % 7];
        for (auto& v : px) v = sp * U(rng);
        for (auto& v : X) v = sx * U(rng);
        if (pick(rng) == 0)  // duplicated points
            for (int i = 1; i < n; i += 2) std::copy(&X[3 * (i - 1)], &X[3 * i], &X[3 * i]);
        Camera cam{500, 500, 320, 240};
        if (pick(rng) == 0) cam.k1 = U(rng);
        RansacOptions o;
        o.max_iterations = 200;
        o.loss = static_cast<RobustLoss>(trial % 3);
        RansacResult r;
        const PnPStatus s = estimate_absolute_pose(px.data(), X.data(), n, cam, o, &r);
        ASSERT_TRUE(s == PnPStatus::ok || s == PnPStatus::no_model || s == PnPStatus::degenerate_points)
            << static_cast<int>(s);
        if (s != PnPStatus::ok) continue;
        ++ok;
        ASSERT_TRUE(r.pose.R.allFinite() && r.pose.t.allFinite() && r.pose.q.allFinite()) << "trial " << trial;
        EXPECT_LT((r.pose.R.transpose() * r.pose.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_TRUE(std::isfinite(r.score));
        EXPECT_EQ(count(r.inliers), r.num_inliers);
        RansacResult rr;
        const PnPStatus sr = refine_pose(px.data(), X.data(), n, cam, r.pose, o, &rr);
        ASSERT_EQ(sr, PnPStatus::ok);
        ASSERT_TRUE(rr.pose.R.allFinite() && rr.pose.t.allFinite());
    }
    EXPECT_GT(ok, 50) << ok;  // plenty of garbage has 4 points that fit a pose
}
