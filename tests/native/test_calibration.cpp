// calibrate_camera (calibration.hpp) and the calibration scenario (eval/calib_scenario.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "calibration/small_linalg.hpp"
#include "lambdatwist/calibration.hpp"
#include "lambdatwist/eval/calib_scenario.hpp"
#include "special_values.hpp"

namespace lambdatwist {
namespace {

// The problem's pixels made again from its poses under `camera`, without noise.
void reproject(CalibProblem* p, const Camera& camera) {
    p->camera = camera;
    const int n = static_cast<int>(p->points.size() / 3);
    for (std::size_t v = 0; v < p->poses.size(); ++v)
        for (int i = 0; i < n; ++i) ASSERT_TRUE(project(camera, p->poses[v], &p->points[3 * i], &p->pixels[v][2 * i]));
}

struct ModelCase {
    DistortionModel distortion;
    bool fix_aspect, fix_centre;
};

TEST(Calibration, RecoversEveryModelExactlyFromNoiseFreeViews) {
    const ModelCase cases[] = {{DistortionModel::none, true, true},          {DistortionModel::k1, true, true},
                               {DistortionModel::k1_k2, true, false},        {DistortionModel::k1_k2, false, false},
                               {DistortionModel::k1_k2_p1_p2, false, false}, {DistortionModel::full, false, false},
                               {DistortionModel::full, true, true}};
    for (const ModelCase& mc : cases) {
        CalibProblem p = generate_calib_problem({CalibTarget::chessboard, 10, 0}, 7, 3);
        Camera truth = p.camera;
        const int level = static_cast<int>(mc.distortion);
        if (level < 2) truth.k2 = 0;
        if (level < 1) truth.k1 = 0;
        if (level >= 3) truth.p1 = 1e-3, truth.p2 = -8e-4;
        if (level >= 4) truth.k3 = 0.02;
        if (!mc.fix_aspect) truth.fy = 1.02 * truth.fx;
        if (mc.fix_centre) truth.cx = p.width / 2, truth.cy = p.height / 2;
        reproject(&p, truth);
        CalibrationOptions o;
        o.distortion = mc.distortion;
        o.fix_aspect_ratio = mc.fix_aspect;
        o.fix_principal_point = mc.fix_centre;
        o.principal_point_prior = 0;  // the maximum-likelihood fit: exact on exact data
        CalibrationResult r;
        SCOPED_TRACE(testing::Message() << "model " << level << " aspect " << mc.fix_aspect << " centre "
                                        << mc.fix_centre);
        ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, o, &r), CalibrationStatus::ok);
        EXPECT_EQ(r.distortion, mc.distortion);
        EXPECT_EQ(r.principal_point_estimated, !mc.fix_centre);
        EXPECT_NEAR(r.camera.fx, truth.fx, 1e-6 * truth.fx);
        EXPECT_NEAR(r.camera.fy, truth.fy, 1e-6 * truth.fy);
        EXPECT_NEAR(r.camera.cx, truth.cx, 1e-6);
        EXPECT_NEAR(r.camera.cy, truth.cy, 1e-6);
        for (auto [got, want] : {std::pair{r.camera.k1, truth.k1},
                                 {r.camera.k2, truth.k2},
                                 {r.camera.p1, truth.p1},
                                 {r.camera.p2, truth.p2},
                                 {r.camera.k3, truth.k3}})
            EXPECT_NEAR(got, want, 1e-7);
        EXPECT_LT(r.rms, 1e-7);
        EXPECT_EQ(r.views_used, 10);
        for (std::size_t v = 0; v < p.poses.size(); ++v) {
            EXPECT_LT((r.views[v].pose.R - p.poses[v].R).norm(), 1e-8);
            EXPECT_LT((r.views[v].pose.t - p.poses[v].t).norm(), 1e-9);
        }
        EXPECT_EQ(r.degrees_of_freedom, 2 * 54 * 10 - 6 * 10 - (mc.fix_aspect ? 1 : 2) - (mc.fix_centre ? 0 : 2) -
                                            (level == 0   ? 0
                                             : level == 1 ? 1
                                             : level == 2 ? 2
                                             : level == 3 ? 4
                                                          : 5));
    }
}

TEST(Calibration, RecoversTheDefaultModelFromNoiseFreeMarkerViews) {
    const CalibProblem p = generate_calib_problem({CalibTarget::marker, 12, 0}, 1, 0);
    CalibrationResult r;
    CalibrationOptions o;
    o.principal_point_prior = 0;
    ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, o, &r), CalibrationStatus::ok);
    EXPECT_NEAR(r.camera.fx, p.camera.fx, 1e-6 * p.camera.fx);
    EXPECT_NEAR(r.camera.cx, p.camera.cx, 1e-5);
    EXPECT_NEAR(r.camera.k1, p.camera.k1, 1e-6);
    EXPECT_NEAR(r.camera.k2, p.camera.k2, 1e-6);
    EXPECT_LT(ray_error_px(p.camera, r.camera, p.width, p.height), 1e-4);
}

// One tilted four-point view, principal point at the centre, square pixels.
CalibProblem one_marker_view(double sigma, std::uint64_t index) {
    CalibProblem p = generate_calib_problem({CalibTarget::marker, 1, 0}, 3, index);
    Camera c = p.camera;
    c.cx = p.width / 2, c.cy = p.height / 2, c.k1 = c.k2 = 0;
    reproject(&p, c);
    const CalibProblem noise = generate_calib_problem({CalibTarget::marker, 1, 1}, 3, index);
    const CalibProblem clean = generate_calib_problem({CalibTarget::marker, 1, 0}, 3, index);
    for (int i = 0; i < 8; ++i) p.pixels[0][i] += sigma * (noise.pixels[0][i] - clean.pixels[0][i]);
    return p;
}

TEST(Calibration, OneTiltedViewGivesTheFocal) {
    const CalibProblem p = one_marker_view(0, 0);
    CalibrationResult r;
    ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, CalibrationOptions(), &r), CalibrationStatus::ok);
    EXPECT_EQ(r.distortion, DistortionModel::none);  // the default k1 k2 reduced: 8 residuals, 7 unknowns
    EXPECT_FALSE(r.principal_point_estimated);
    EXPECT_EQ(r.degrees_of_freedom, 1);
    EXPECT_NEAR(r.camera.fx, p.camera.fx, 1e-6 * p.camera.fx);
    EXPECT_EQ(r.camera.cx, p.width / 2);
    // With noise: a finite deviation. Sigma comes from one degree of freedom, so the error over
    // it is Student-t distributed with 1 degree of freedom: within 3 sd in 80 % of views.
    int covered = 0, close = 0;
    for (std::uint64_t k = 0; k < 40; ++k) {
        const CalibProblem q = one_marker_view(0.5, k);
        ASSERT_EQ(calibrate_camera(calib_views(q), q.width, q.height, CalibrationOptions(), &r), CalibrationStatus::ok);
        ASSERT_TRUE(std::isfinite(r.stddev.fx) && r.stddev.fx > 0);
        covered += std::fabs(r.camera.fx - q.camera.fx) <= 3 * r.stddev.fx;
        close += std::fabs(r.camera.fx - q.camera.fx) <= 0.1 * q.camera.fx;
    }
    EXPECT_GE(covered, 28);
    EXPECT_GE(close, 30);
}

TEST(Calibration, FrontalViewsGiveAnErrorOrAHugeDeviation) {
    const Camera c{1000, 1000, 640, 360};
    const double corners[12] = {-0.05, 0.05, 0, 0.05, 0.05, 0, 0.05, -0.05, 0, -0.05, -0.05, 0};
    const double shift[3][2] = {{0, 0}, {0.1, -0.05}, {-0.08, 0.04}};
    std::vector<std::vector<double>> pixels(3, std::vector<double>(8));
    std::vector<CalibrationView> views;
    for (int v = 0; v < 3; ++v) {
        CameraPose pose;
        pose.t = Eigen::Vector3d(shift[v][0], shift[v][1], 0.5 + 0.1 * v);
        for (int i = 0; i < 4; ++i) project(c, pose, corners + 3 * i, &pixels[v][2 * i]);
        views.push_back({pixels[v].data(), corners, 4});
    }
    CalibrationResult r;
    CalibrationOptions o;
    o.distortion = DistortionModel::none;
    // The closed form may give some camera from rounding or noise; its focal's deviation is then
    // huge. Exact data, then with noise, then the default distortion model.
    const double noise[8] = {0.3, -0.2, 0.1, 0.25, -0.3, 0.05, 0.2, -0.1};
    for (int round = 0; round < 3; ++round) {
        SCOPED_TRACE(round);
        if (round == 1)
            for (int v = 0; v < 3; ++v)
                for (int i = 0; i < 8; ++i) pixels[v][i] += noise[(i + 3 * v) % 8];
        if (round == 2) o = CalibrationOptions();
        const CalibrationStatus s = calibrate_camera(views, 1280, 720, o, &r);
        if (s == CalibrationStatus::ok)
            EXPECT_GT(r.stddev.fx, 0.2 * r.camera.fx);
        else
            EXPECT_EQ(s, CalibrationStatus::degenerate_views);
    }
}

// Four views of a chessboard in one orientation at several positions, the pixels of camera c moved
// by amplitude times a fixed pattern (into *points and *pixels, which the views point into).
std::vector<CalibrationView> parallel_views(const Camera& c, double amplitude, std::vector<double>* points,
                                            std::vector<std::vector<double>>* pixels) {
    points->clear();
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 9; ++j) points->insert(points->end(), {(j - 4) * 0.025, (i - 2.5) * 0.025, 0});
    CameraPose pose;
    pose.R << 1, 0, 0, 0, std::cos(0.5), -std::sin(0.5), 0, std::sin(0.5), std::cos(0.5);
    const double shifts[4][3] = {{0, 0, 0.5}, {0.05, 0.02, 0.55}, {-0.04, -0.03, 0.6}, {0.02, -0.05, 0.45}};
    pixels->assign(4, std::vector<double>(108));
    std::vector<CalibrationView> views;
    for (int v = 0; v < 4; ++v) {
        pose.t = Eigen::Vector3d(shifts[v][0], shifts[v][1], shifts[v][2]);
        std::vector<double>& px = (*pixels)[v];
        for (int i = 0; i < 54; ++i) project(c, pose, &(*points)[3 * i], &px[2 * i]);
        for (int i = 0; i < 108; ++i) px[i] += amplitude * std::sin(17.0 * i + v);
        views.push_back({px.data(), points->data(), 54});
    }
    return views;
}

// Parallel views do not separate the focal from a free principal point: a huge deviation without
// the centre's prior; with it, a finite one.
TEST(Calibration, ParallelViewsGiveAHugeDeviationForAFreeCentre) {
    const Camera c{900, 900, 652, 349};
    std::vector<double> points;
    std::vector<std::vector<double>> pixels;
    const std::vector<CalibrationView> views = parallel_views(c, 0.3, &points, &pixels);
    CalibrationOptions o;
    o.distortion = DistortionModel::none;
    o.principal_point_prior = 0;
    CalibrationResult r;
    const CalibrationStatus s = calibrate_camera(views, 1280, 720, o, &r);
    if (s == CalibrationStatus::ok) {
        EXPECT_GT(r.stddev.fx, r.camera.fx);
        EXPECT_GT(r.stddev.cy, 100);
    } else {
        EXPECT_EQ(s, CalibrationStatus::degenerate_views);
    }
    o.principal_point_prior = 0.02;
    ASSERT_EQ(calibrate_camera(views, 1280, 720, o, &r), CalibrationStatus::ok);
    EXPECT_LT(r.stddev.fx, 0.05 * r.camera.fx);
    EXPECT_LE(std::fabs(r.camera.fx - 900), 3 * r.stddev.fx);
}

// The centre's prior is a deviation in pixels whatever the pixels' noise: where the views say
// almost nothing about the centre (parallel views), the stated deviation of cy is nearly the
// prior's own at 0.03 px as at 0.3 px of noise (a prior weighed as if the noise were 1 px would
// state a tenth or a hundredth of it), and the focal stays within its stated deviation.
TEST(Calibration, TheCentresPriorSaysTheSameAtAnyNoise) {
    const Camera c{900, 900, 652, 349};
    const double prior_sd = CalibrationOptions().principal_point_prior * 1280;
    for (const double amplitude : {0.03, 0.3}) {
        std::vector<double> points;
        std::vector<std::vector<double>> pixels;
        const std::vector<CalibrationView> views = parallel_views(c, amplitude, &points, &pixels);
        CalibrationOptions o;
        o.distortion = DistortionModel::none;
        CalibrationResult r;
        ASSERT_EQ(calibrate_camera(views, 1280, 720, o, &r), CalibrationStatus::ok);
        EXPECT_GT(r.stddev.cy, 0.8 * prior_sd) << amplitude;
        EXPECT_LE(r.stddev.cy, prior_sd) << amplitude;
        EXPECT_LE(std::fabs(r.camera.fx - 900), 3 * r.stddev.fx) << amplitude;
        EXPECT_LE(std::fabs(r.camera.cy - 349), 3 * r.stddev.cy) << amplitude;
    }
}

// Noise-free views: the priors vanish with the noise, and the default call gives the camera.
TEST(Calibration, ThePriorsVanishOnExactViews) {
    CalibProblem p = generate_calib_problem({CalibTarget::marker, 12, 1}, 3, 2);
    Camera truth = p.camera;
    truth.cx += 9, truth.cy -= 7;  // off the prior's centre
    reproject(&p, truth);
    CalibrationResult r;
    ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, CalibrationOptions(), &r), CalibrationStatus::ok);
    EXPECT_NEAR(r.camera.fx, truth.fx, 1e-6 * truth.fx);
    EXPECT_NEAR(r.camera.cx, truth.cx, 1e-5);
    EXPECT_NEAR(r.camera.cy, truth.cy, 1e-5);
    EXPECT_NEAR(r.camera.k1, truth.k1, 1e-7);
}

// Scenario problems of four-point views at 0.3 px under strong barrel distortion (k1 near -0.3 at
// a focal near 600 px) where the fits from both closed-form starts stop in a local minimum far
// above the noise (a ray error of 36-55 px): the barrel start or the single views' median focal
// reaches the camera.
TEST(Calibration, StrongBarrelDistortionFromFourPointViews) {
    const std::uint64_t seeds[3][2] = {{2, 90}, {7, 172}, {13, 234}};
    for (const auto& s : seeds) {
        const CalibProblem p = generate_calib_problem({CalibTarget::marker, 12, 0.3}, s[0], s[1]);
        ASSERT_LT(p.camera.k1, -0.25);
        CalibrationResult r;
        ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, CalibrationOptions(), &r), CalibrationStatus::ok);
        EXPECT_LT(r.sigma, 0.6) << s[0] << " " << s[1];
        EXPECT_LT(ray_error_px(p.camera, r.camera, p.width, p.height), 8) << s[0] << " " << s[1];
    }
}

TEST(Calibration, BadInputGivesItsStatus) {
    const CalibProblem p = generate_calib_problem({CalibTarget::marker, 3, 0.3}, 1, 5);
    const CalibrationOptions o;
    CalibrationResult r;
    auto status = [&](std::vector<CalibrationView> views, double w = 1280, double h = 720,
                      const CalibrationOptions& opt = CalibrationOptions()) {
        return calibrate_camera(views, w, h, opt, &r);
    };
    const std::vector<CalibrationView> good = calib_views(p);
    EXPECT_EQ(status(good), CalibrationStatus::ok);
    EXPECT_EQ(status({}), CalibrationStatus::no_views);
    std::vector<CalibrationView> v = good;
    v[1].n = 3;
    EXPECT_EQ(status(v), CalibrationStatus::too_few_points);
    for (double bad : {kNaN, kInf}) {
        std::vector<double> pixels = p.pixels[2], points = p.points;
        pixels[3] = bad;
        v = good;
        v[2].pixels = pixels.data();
        EXPECT_EQ(status(v), CalibrationStatus::non_finite_input);
        points[4] = bad;
        v[2].pixels = p.pixels[2].data();
        v[2].points = points.data();
        EXPECT_EQ(status(v), CalibrationStatus::non_finite_input);
    }
    std::vector<double> lifted = p.points;
    lifted[5] = 0.01;
    v = good;
    v[0].points = lifted.data();
    EXPECT_EQ(status(v), CalibrationStatus::non_planar_points);
    const double line[12] = {0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 0.3, 0, 0};
    v = good;
    v[0].points = line;
    EXPECT_EQ(status(v), CalibrationStatus::degenerate_points);
    const double three_on_a_line[12] = {0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 0.1, 0.1, 0};
    v[0].points = three_on_a_line;
    EXPECT_EQ(status(v), CalibrationStatus::degenerate_points);
    const double same_pixel[8] = {100, 100, 100, 100, 100, 100, 100, 100};
    v = good;
    v[1].pixels = same_pixel;
    EXPECT_EQ(status(v), CalibrationStatus::degenerate_points);
    for (auto [w, h] : {std::pair{0.0, 720.0}, {1280.0, -1.0}, {kNaN, 720.0}, {1280.0, kInf}})
        EXPECT_EQ(status(good, w, h), CalibrationStatus::invalid_image_size);
    CalibrationOptions bad = o;
    bad.max_iterations = 0;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad = o;
    bad.outlier_ratio = kNaN;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad = o;
    bad.principal_point_prior = -0.1;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad.principal_point_prior = kInf;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad = o;
    bad.distortion_prior = -0.5;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad.distortion_prior = kNaN;
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    bad = o;
    bad.distortion = static_cast<DistortionModel>(7);
    EXPECT_EQ(status(good, 1280, 720, bad), CalibrationStatus::invalid_argument);
    // One four-point view cannot carry k1 and k2 besides the focal and the pose.
    bad = o;
    bad.reduce_model = false;
    EXPECT_EQ(status({good[0]}, 1280, 720, bad), CalibrationStatus::underdetermined);
    EXPECT_EQ(status({good[0]}, 1280, 720, o), CalibrationStatus::ok);
    EXPECT_EQ(r.distortion, DistortionModel::none);
}

TEST(Calibration, TheFocalDeviationIsHonest) {
    for (CalibCase c : {CalibCase{CalibTarget::marker, 12, 1}, CalibCase{CalibTarget::chessboard, 10, 1}}) {
        int covered = 0;
        for (std::uint64_t k = 0; k < 200; ++k) {
            const CalibProblem p = generate_calib_problem(c, 11, k);
            CalibrationResult r;
            ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, CalibrationOptions(), &r),
                      CalibrationStatus::ok);
            covered += std::fabs(r.camera.fx - p.camera.fx) <= 2 * r.stddev.fx;
        }
        EXPECT_GE(covered, 180) << "target " << static_cast<int>(c.target);
    }
}

TEST(Calibration, DropsABadView) {
    CalibProblem p = generate_calib_problem({CalibTarget::chessboard, 10, 0.3}, 2, 4);
    for (std::size_t i = 0; i < p.pixels[6].size(); i += 4) p.pixels[6][i] += 25;  // a mismatched view
    CalibrationResult robust, plain;
    ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, CalibrationOptions(), &robust),
              CalibrationStatus::ok);
    CalibrationOptions keep;
    keep.outlier_ratio = 0;
    ASSERT_EQ(calibrate_camera(calib_views(p), p.width, p.height, keep, &plain), CalibrationStatus::ok);
    EXPECT_FALSE(robust.views[6].used);
    EXPECT_EQ(robust.views_used, 9);
    for (int v = 0; v < 10; ++v)
        if (v != 6) EXPECT_TRUE(robust.views[v].used);
    EXPECT_GT(robust.views[6].rms, 5);
    EXPECT_LT(ray_error_px(p.camera, robust.camera, p.width, p.height), 3);
    EXPECT_GT(ray_error_px(p.camera, plain.camera, p.width, p.height),
              3 * ray_error_px(p.camera, robust.camera, p.width, p.height));
}

TEST(CalibScenario, IsSeededAndScoresTheTruthAsExact) {
    const CalibCase c{CalibTarget::chessboard, 10, 1};
    const CalibProblem a = generate_calib_problem(c, 1, 9), b = generate_calib_problem(c, 1, 9);
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_EQ(a.camera.fx, b.camera.fx);
    EXPECT_NE(generate_calib_problem(c, 1, 10).camera.fx, a.camera.fx);
    EXPECT_GE(a.camera.fx, 550);
    EXPECT_LT(a.camera.fx, 1500);
    EXPECT_LT(std::hypot(a.camera.cx - 640, a.camera.cy - 360), 25);
    EXPECT_EQ(a.points.size(), 3u * 54);
    EXPECT_LT(ray_error_px(a.camera, a.camera, 1280, 720), 1e-9);
    // A focal 1 % off is a ray error of the order of 1 % of the grid's angles times f.
    Camera off = a.camera;
    off.fx = off.fy = 1.01 * a.camera.fx;
    const double e = ray_error_px(a.camera, off, 1280, 720);
    EXPECT_GT(e, 0.5);
    EXPECT_LT(e, 5);
    // A rotation is absorbed: the same camera is exact whatever the pose, and a principal point
    // moved by d px is less than d px of ray error.
    Camera moved = a.camera;
    moved.cx += 10;
    EXPECT_LT(ray_error_px(a.camera, moved, 1280, 720), 10);
    const CalibTrialScore none = score_calibration(a, false, a.camera, 1, 0);
    EXPECT_TRUE(none.failed);
    const CalibTrialScore exact = score_calibration(a, true, a.camera, 1, 0);
    EXPECT_FALSE(exact.failed);
    EXPECT_EQ(exact.focal_rel, 0);
    EXPECT_TRUE(exact.within_2sd);
}

// The information bound's fits: each holds what it knows at the truth, recovers the truth from
// exact views, and on noisy views the fit of the focal alone is closer than the fit of all.
TEST(CalibScenario, OracleFitsHoldWhatTheyKnow) {
    const CalibProblem exact = generate_calib_problem({CalibTarget::marker, 12, 0}, 5, 1);
    for (int k = 0; k < 3; ++k) {
        const Camera c = oracle_calibration(exact, static_cast<CalibOracleFit>(k));
        EXPECT_NEAR(c.fx, exact.camera.fx, 1e-6 * exact.camera.fx) << k;
        EXPECT_LT(ray_error_px(exact.camera, c, 1280, 720), 1e-6) << k;
    }
    double focal = 0, all = 0;
    for (int i = 0; i < 20; ++i) {
        const CalibProblem p = generate_calib_problem({CalibTarget::marker, 12, 1}, 5, i);
        const Camera f = oracle_calibration(p, CalibOracleFit::focal);
        const Camera d = oracle_calibration(p, CalibOracleFit::focal_k1k2);
        const Camera a = oracle_calibration(p, CalibOracleFit::focal_centre_k1k2);
        EXPECT_EQ(f.fy, f.fx);
        EXPECT_EQ(f.cx, p.camera.cx);
        EXPECT_EQ(f.k1, p.camera.k1);
        EXPECT_EQ(f.k2, p.camera.k2);
        EXPECT_EQ(d.cy, p.camera.cy);
        EXPECT_NE(d.k1, p.camera.k1);
        EXPECT_NE(a.cx, p.camera.cx);
        focal += ray_error_px(p.camera, f, 1280, 720);
        all += ray_error_px(p.camera, a, 1280, 720);
    }
    EXPECT_LT(focal, all);
}

// The calibration's own small linear algebra against Eigen's.
TEST(CalibrationLinalg, JacobiEigenMatchesEigensSolver) {
    std::mt19937 gen(3);
    std::normal_distribution<double> g;
    for (int n : {2, 5, 9}) {
        Eigen::MatrixXd B(n + 3, n);
        for (int i = 0; i < B.size(); ++i) B.data()[i] = g(gen);
        const Eigen::MatrixXd A = B.transpose() * B;
        double a[81], w[9], V[81];
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) a[n * i + j] = A(i, j);
        detail::symmetric_eigen(a, n, w, V);
        Eigen::MatrixXd Vm(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) Vm(i, j) = V[n * i + j];
        const Eigen::MatrixXd back = Vm * Eigen::Map<Eigen::VectorXd>(w, n).asDiagonal() * Vm.transpose();
        EXPECT_LT((back - A).norm(), 1e-12 * A.norm()) << n;
        EXPECT_LT((Vm.transpose() * Vm - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-12) << n;
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref(A);
        std::vector<double> sorted(w, w + n);
        std::sort(sorted.begin(), sorted.end());
        for (int i = 0; i < n; ++i) EXPECT_NEAR(sorted[i], ref.eigenvalues()(i), 1e-12 * A.norm()) << n;
        // The null vector of a rank-deficient matrix.
        Eigen::MatrixXd C = A;
        const Eigen::VectorXd z = ref.eigenvectors().col(0);
        C -= ref.eigenvalues()(0) * z * z.transpose();
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) a[n * i + j] = C(i, j);
        double x[9], smallest, second, largest;
        detail::null_vector(a, n, x, &smallest, &second, &largest);
        EXPECT_NEAR(std::fabs(Eigen::Map<Eigen::VectorXd>(x, n).dot(z)), 1, 1e-10) << n;
        EXPECT_LT(std::fabs(smallest), 1e-12 * largest);
    }
}

TEST(CalibrationLinalg, NearestRotationIsThePolarFactor) {
    std::mt19937 gen(5);
    std::normal_distribution<double> g;
    for (int k = 0; k < 20; ++k) {
        Eigen::Matrix3d M;
        for (int i = 0; i < 9; ++i) M.data()[i] = g(gen);
        if (M.determinant() < 0) M.col(0) *= -1;
        double m[9], r[9];
        for (int i = 0; i < 9; ++i) m[i] = M(i / 3, i % 3);
        detail::nearest_rotation(m, r);
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Matrix3d ref = svd.matrixU() * svd.matrixV().transpose();
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(r[i], ref(i / 3, i % 3), 1e-12);
    }
}

TEST(CalibrationLinalg, CholeskySolves) {
    const double A[9] = {4, 2, 0.4, 2, 5, 1, 0.4, 1, 3}, b[3] = {1, -2, 0.5};
    double L[9], x[3];
    std::copy(A, A + 9, L);
    ASSERT_TRUE(detail::cholesky(L, 3));
    detail::cholesky_solve(L, 3, b, x);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2], b[i], 1e-14);
    const double indefinite[4] = {1, 2, 2, 1};
    double M[4];
    std::copy(indefinite, indefinite + 4, M);
    EXPECT_FALSE(detail::cholesky(M, 2));
}

}  // namespace
}  // namespace lambdatwist
