// Planar four-point poses: solve_square_marker and solve_planar_p4p (both poses of the planar
// ambiguity), solve_p4p on planar input, and estimate_absolute_pose on the four corners of a
// marker (the least-squares fallback for few points).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "lambdatwist/eval/pnp_scoring.hpp"
#include "lambdatwist/eval/track_scenario.hpp"
#include "lambdatwist/marker.hpp"
#include "lambdatwist/p3p.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "planar/planar.hpp"
#include "random_draws.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/robust_lm.hpp"
#include "robust_scene.hpp"
#include "special_values.hpp"

using namespace lambdatwist;

namespace {

// Largest rotation-entry difference and translation difference relative to |t|.
double relative_pose_distance(const CameraPose& a, const CameraPose& b) {
    return std::max((a.R - b.R).cwiseAbs().maxCoeff(), (a.t - b.t).norm() / std::max(1e-300, b.t.norm()));
}

// Whether one of the first `count` poses is within `tol` of the truth (relative_pose_distance).
bool any_near(const MarkerPose* poses, int count, const CameraPose& truth, double tol) {
    for (int i = 0; i < count; ++i)
        if (relative_pose_distance(poses[i].pose, truth) < tol) return true;
    return false;
}

void marker_corners(double size, double X[12]) {
    const double h = 0.5 * size;
    const double c[12] = {-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0};
    std::memcpy(X, c, sizeof c);
}

// A square marker seen by an HD camera (fx = fy in [1000, 1400], 1280x720 or 1920x1080): its
// centre at distance [0.3, 3] m anywhere in the image, tilted by up to max_tilt_deg from the line
// of sight, any in-plane rotation; all four corners in the image (20 px margin).
struct MarkerScene {
    Camera camera{1000, 1000, 640, 360};
    double width = 1280, height = 720;
    double size = 0.15;
    CameraPose truth;
    double X[12];
    double exact[8], pixels[8];
};

struct MarkerRange {
    double min_distance = 0.3, max_distance = 3;  // of the marker's centre, m
    double min_size = 0.05, max_size = 0.2;       // side, m
    double max_tilt_deg = 70;
};

MarkerScene make_marker(std::mt19937_64& rng, double noise_px, const MarkerRange& range = {}) {
    std::uniform_real_distribution<double> U(0, 1);
    std::normal_distribution<double> N(0, 1);
    MarkerScene s;
    const bool hd = U(rng) < 0.5;
    s.width = hd ? 1920 : 1280;
    s.height = hd ? 1080 : 720;
    const double f = 1000 + 400 * U(rng);
    s.camera = Camera{f, f, 0.5 * s.width + 10 * (U(rng) - 0.5), 0.5 * s.height + 10 * (U(rng) - 0.5)};
    s.size = range.min_size + (range.max_size - range.min_size) * U(rng);
    marker_corners(s.size, s.X);
    for (;;) {
        const double d = range.min_distance + (range.max_distance - range.min_distance) * U(rng);
        const double u = s.width * U(rng), v = s.height * U(rng);
        const Eigen::Vector3d l =
            Eigen::Vector3d((u - s.camera.cx) / s.camera.fx, (v - s.camera.cy) / s.camera.fy, 1).normalized();
        const Eigen::Vector3d C = d * l;
        // Marker facing the camera (its +z towards it), tilted about an axis normal to the line
        // of sight, turned in its plane, and the camera axis turned onto the line of sight.
        const Eigen::Matrix3d R0 = Eigen::Vector3d(1, -1, -1).asDiagonal();
        const double az = 2 * M_PI * U(rng), tilt = range.max_tilt_deg * M_PI / 180 * U(rng), roll = 2 * M_PI * U(rng);
        const Eigen::Matrix3d Rtilt =
            Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(az), std::sin(az), 0)).toRotationMatrix();
        const Eigen::Matrix3d Rl = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), l).toRotationMatrix();
        s.truth.R = Rl * Rtilt * R0 * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        s.truth.t = C;
        s.truth.q = rotation_to_quaternion(s.truth.R);
        bool ok = true;
        for (int i = 0; i < 4 && ok; ++i) {
            ok = project(s.camera, s.truth, s.X + 3 * i, s.exact + 2 * i);
            ok = ok && s.exact[2 * i] > 20 && s.exact[2 * i] < s.width - 20 && s.exact[2 * i + 1] > 20 &&
                 s.exact[2 * i + 1] < s.height - 20;
        }
        if (ok) break;
    }
    for (int i = 0; i < 8; ++i) s.pixels[i] = s.exact[i] + noise_px * N(rng);
    return s;
}

// Root mean square pixel error of a pose on four points (no distortion in these cameras).
double rms(const Camera& cam, const CameraPose& pose, const double* X, const double* px) {
    double e2 = 0;
    for (int i = 0; i < 4; ++i) {
        double uv[2];
        if (!project(cam, pose, X + 3 * i, uv)) return kInf;
        e2 += (uv[0] - px[2 * i]) * (uv[0] - px[2 * i]) + (uv[1] - px[2 * i + 1]) * (uv[1] - px[2 * i + 1]);
    }
    return std::sqrt(e2 / 4);
}

double max_error(const Camera& cam, const CameraPose& pose, const double* X, const double* px) {
    double m = 0;
    for (int i = 0; i < 4; ++i) {
        double uv[2];
        if (!project(cam, pose, X + 3 * i, uv)) return kInf;
        m = std::max(m, std::hypot(uv[0] - px[2 * i], uv[1] - px[2 * i + 1]));
    }
    return m;
}

bool finite(const CameraPose& p) { return p.R.allFinite() && p.t.allFinite() && p.q.allFinite(); }

// solve_p4p as it was before the planar branches (P3P on each triple, the candidate of least
// error on all four, least-squares LM), rebuilt from the library's parts (its LM is the
// library's, so that only the planar branches differ).
PnPStatus old_solve_p4p(const double* points2d, const double* points3d, const Camera& camera, CameraPose* pose) {
    detail::PnPProblem pb;
    const PnPStatus s = detail::prepare_pixels(points2d, points3d, 4, camera, &pb);
    if (s != PnPStatus::ok) return s;
    detail::PoseRt best{};
    double best_cost = kInf;
    Eigen::Vector3d y[3], x[3];
    CameraPose poses[4];
    for (int skip = 0; skip < 4; ++skip) {
        for (int j = 0, m = 0; j < 4; ++j) {
            if (j == skip) continue;
            const detail::Correspondence& k = pb.pts[j];
            y[m] = Eigen::Vector3d(k.y[0], k.y[1], k.y[2]);
            x[m] = Eigen::Vector3d(k.X[0], k.X[1], k.X[2]);
            ++m;
        }
        const int count = p3p(y, x, poses);
        for (int c = 0; c < count; ++c) {
            const detail::PoseRt P = detail::to_rt(poses[c]);
            double cost = 0;
            for (const auto& k : pb.pts) cost += detail::squared_error(k, P, pb.s1, pb.s2);
            if (cost < best_cost) {
                best_cost = cost;
                best = P;
            }
        }
    }
    if (!std::isfinite(best_cost)) return PnPStatus::no_model;
    detail::least_squares_lm(pb, &best);  // the same refinement as solve_p4p's
    *pose = detail::to_camera_pose(best);
    return PnPStatus::ok;
}

}  // namespace

TEST(SquareMarker, NoiseFreePosesMatchTheTruth) {
    std::mt19937_64 rng(161);
    int matched = 0, two = 0, first = 0;
    const int trials = 2000;
    for (int trial = 0; trial < trials; ++trial) {
        const MarkerScene s = make_marker(rng, 0);
        MarkerPose out[2];
        PnPStatus st = PnPStatus::no_model;
        const int count = solve_square_marker(s.pixels, s.size, s.camera, out, &st);
        ASSERT_EQ(st, PnPStatus::ok);
        ASSERT_GE(count, 1);
        ASSERT_LE(count, 2);
        two += count == 2;
        bool hit = false;
        for (int i = 0; i < count; ++i) {
            ASSERT_TRUE(finite(out[i].pose));
            hit = hit || relative_pose_distance(out[i].pose, s.truth) < 1e-9;
        }
        first += relative_pose_distance(out[0].pose, s.truth) < 1e-9;
        EXPECT_TRUE(hit) << "trial " << trial << ": " << relative_pose_distance(out[0].pose, s.truth);
        matched += hit;
        // The exact pose fits to rounding and comes first.
        EXPECT_LT(out[0].rms_error, 1e-6);
        if (count == 2) EXPECT_LE(out[0].rms_error, out[1].rms_error);
    }
    std::printf("noise-free: %d / %d matched to 1e-9, first pose %d, two poses returned %d\n", matched, trials, first,
                two);
    EXPECT_EQ(matched, trials);
    EXPECT_EQ(first, trials);
    EXPECT_GT(two, trials / 2);  // the second branch is a distinct pose except near frontal views
}

// least_squares_lm stops on the decreases' geometric tail (robust_lm.hpp): on noisy marker corners,
// from both planar seeds, its cost is within 1e-9 (relative) of the minimum an LM run to rounding
// reaches from the same seed, except on the rare runs that reach its iteration cap.
TEST(PlanarLM, StopsWithinTheToleranceOfTheMinimum) {
    const double h = 0.05;
    const double X[12] = {-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0};
    const Camera cam{1000, 1000, 640, 360};
    const detail::LMSettings to_rounding{200, 1e150, RobustLoss::truncated, 0, 0};
    int runs = 0, capped = 0;
    double worst = 0;
    for (double sigma : {0.5, 1.0})
        for (int seq = 0; seq < 8; ++seq)
            for (const TrackFrame& f : generate_track_sequence(5, seq, sigma)) {
                if (!f.detected) continue;
                detail::PnPProblem pb, local;
                ASSERT_EQ(detail::prepare_pixels(f.corners, X, 4, cam, &pb), PnPStatus::ok);
                detail::PlaneFrame frame;
                ASSERT_TRUE(detail::plane_frame(pb, &frame));
                detail::PoseRt seeds[2];
                if (detail::planar_seeds(pb, frame, seeds) != 2) continue;
                detail::plane_problem(pb, frame, &local);
                for (const detail::PoseRt& seed : seeds) {
                    detail::PoseRt stopped = seed, converged = seed;
                    const int its = detail::least_squares_lm(local, &stopped);
                    detail::robust_lm(local, to_rounding, &converged);
                    const double a = detail::sum_squared_errors(local, stopped);
                    const double b = detail::sum_squared_errors(local, converged);
                    ASSERT_TRUE(std::isfinite(a) && std::isfinite(b));
                    ++runs;
                    if (its >= 50) {  // the iteration cap: a seed crawling towards the other branch's minimum
                        ++capped;
                        continue;
                    }
                    worst = std::fmax(worst, (a - b) / b);
                }
            }
    std::printf(
        "planar LM: %d runs, %d at the iteration cap; the others' largest relative cost above the minimum %.2e\n", runs,
        capped, worst);
    EXPECT_GT(runs, 8000);
    EXPECT_LT(capped, runs / 500);
    EXPECT_LT(worst, 1e-9);
}

TEST(SquareMarker, FrontalViewGivesOnePose) {
    // Frontal, centred: both branches are the same pose, returned once.
    const Camera cam{1000, 1000, 640, 360};
    CameraPose truth;
    truth.R = Eigen::Vector3d(1, -1, -1).asDiagonal();
    truth.t = Eigen::Vector3d(0, 0, 1);
    truth.q = rotation_to_quaternion(truth.R);
    double X[12], px[8];
    marker_corners(0.1, X);
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(project(cam, truth, X + 3 * i, px + 2 * i));
    MarkerPose out[2];
    PnPStatus st;
    ASSERT_EQ(solve_square_marker(px, 0.1, cam, out, &st), 1);
    EXPECT_EQ(st, PnPStatus::ok);
    EXPECT_LT(relative_pose_distance(out[0].pose, truth), 1e-12);
    // The order of the corners is the documented one: (-s/2, +s/2) is top left in the image.
    EXPECT_LT(px[0], px[2]);
    EXPECT_LT(px[1], px[7]);
}

// sigma 0, 0.3, 1 px over 2,000 seeded trials each, in two ranges: a 15-20 cm marker at
// 0.3-0.8 m (side 100-1000 px), where the four corners fix the rotation to a few degrees, and
// 5-20 cm at 0.3-3 m (side about 10-900 px), where for small markers the least-squares pose itself is
// often more than 5 deg off (there, the check is against LM started from the truth).
TEST(SquareMarker, NoisyCornersOneOfTheTwoPosesIsRight) {
    const int trials = 2000;
    MarkerRange near_range;
    near_range.min_distance = 0.3;
    near_range.max_distance = 0.8;
    near_range.min_size = 0.15;
    near_range.max_size = 0.2;
    const MarkerRange wide_range;
    for (int wide = 0; wide < 2; ++wide) {
        for (double sigma : {0.0, 0.3, 1.0}) {
            std::mt19937_64 rng(1600 + static_cast<int>(10 * sigma) + 100 * wide);
            int either = 0, flips = 0, ordered = 0, count2 = 0, truth_basin = 0, missed = 0;
            for (int trial = 0; trial < trials; ++trial) {
                const MarkerScene s = make_marker(rng, sigma, wide ? wide_range : near_range);
                MarkerPose out[2];
                PnPStatus st;
                const int count = solve_square_marker(s.pixels, s.size, s.camera, out, &st);
                ASSERT_EQ(st, PnPStatus::ok);
                ASSERT_GE(count, 1);
                count2 += count == 2;
                bool any = false;
                for (int i = 0; i < count; ++i) {
                    ASSERT_TRUE(finite(out[i].pose));
                    ASSERT_TRUE(std::isfinite(out[i].rms_error));
                    // rms_error is the pixel rms of the pose as returned.
                    EXPECT_NEAR(out[i].rms_error, rms(s.camera, out[i].pose, s.X, s.pixels), 1e-9);
                    any = any || rotation_error_deg(out[i].pose.R, s.truth.R) < 5;
                }
                ordered += count == 1 || out[0].rms_error <= out[1].rms_error;
                either += any;
                flips += !(rotation_error_deg(out[0].pose.R, s.truth.R) < 5);
                // The least-squares minimum of the truth's basin: LM from the truth.
                RansacOptions o;
                o.threshold = 1e6;
                RansacResult r;
                ASSERT_EQ(refine_pose(s.pixels, s.X, 4, s.camera, s.truth, o, &r), PnPStatus::ok);
                const bool reachable = rotation_error_deg(r.pose.R, s.truth.R) < 5;
                truth_basin += reachable;
                missed += reachable && !any;
            }
            std::printf(
                "%s range, sigma %.1f px: one of the poses within 5 deg %d / %d (%.2f %%), first-pose flip rate "
                "(> 5 deg) %.2f %%, two poses %d; LM from the truth within 5 deg %d, of which missed %d\n",
                wide ? "wide" : "near", sigma, either, trials, 100.0 * either / trials, 100.0 * flips / trials, count2,
                truth_basin, missed);
            EXPECT_EQ(ordered, trials);
            // Where the rotation is observable, one of the two poses is right.
            if (!wide || sigma == 0) EXPECT_GE(either, static_cast<int>(std::ceil(0.995 * trials)));
            // The solver finds the truth's least-squares pose whenever it is within 5 deg.
            EXPECT_LE(missed, trials / 400);
            // The first pose is the better fit, so usually the right one near the marker; a flip
            // rate near 50 % would mean the ordering carries no information.
            if (!wide) EXPECT_LT(flips, trials / 50);
            if (sigma == 0) EXPECT_EQ(flips, 0);
        }
    }
}

TEST(SquareMarker, NoiseFreeWithDistortion) {
    std::mt19937_64 rng(162);
    int matched = 0;
    for (int trial = 0; trial < 300; ++trial) {
        MarkerScene s = make_marker(rng, 0);
        s.camera.k1 = -0.1;
        s.camera.k2 = 0.02;
        s.camera.p1 = 1e-3;
        s.camera.p2 = -5e-4;
        for (int i = 0; i < 4; ++i) ASSERT_TRUE(project(s.camera, s.truth, s.X + 3 * i, s.pixels + 2 * i));
        MarkerPose out[2];
        const int count = solve_square_marker(s.pixels, s.size, s.camera, out);
        ASSERT_GE(count, 1);
        matched += any_near(out, count, s.truth, 1e-8);
    }
    EXPECT_EQ(matched, 300);
}

TEST(PlanarP4P, AnyPlaneAndAnyPlanarQuadrilateral) {
    std::mt19937_64 rng(163);
    std::uniform_real_distribution<double> U(-1, 1);
    int matched = 0, same_as_marker = 0;
    const int trials = 1000;
    for (int trial = 0; trial < trials; ++trial) {
        const MarkerScene s = make_marker(rng, trial % 2 ? 0.5 : 0);
        // The marker's points moved into an arbitrary plane of the world: X_w = A X_m + b, so
        // the camera pose of the world is R A^T, t - R A^T b.
        const Eigen::Vector4d wxyz = test_draws::draw4(U, rng);
        const Eigen::Matrix3d A =
            Eigen::Quaterniond(wxyz(0), wxyz(1), wxyz(2), wxyz(3)).normalized().toRotationMatrix();
        const Eigen::Vector3d b = 10 * test_draws::draw3(U, rng);
        double Xw[12];
        for (int i = 0; i < 4; ++i)
            Eigen::Map<Eigen::Vector3d>(Xw + 3 * i) = A * Eigen::Map<const Eigen::Vector3d>(s.X + 3 * i) + b;
        CameraPose truth_w;
        truth_w.R = s.truth.R * A.transpose();
        truth_w.t = s.truth.t - truth_w.R * b;
        MarkerPose ow[2], om[2];
        PnPStatus st;
        const int cw = solve_planar_p4p(s.pixels, Xw, s.camera, ow, &st);
        ASSERT_EQ(st, PnPStatus::ok);
        const int cm = solve_square_marker(s.pixels, s.size, s.camera, om, &st);
        ASSERT_EQ(st, PnPStatus::ok);
        if (cw == cm) {
            bool same = true;
            for (int i = 0; i < cw; ++i) {
                CameraPose mw;
                mw.R = om[i].pose.R * A.transpose();
                mw.t = om[i].pose.t - mw.R * b;
                same = same && relative_pose_distance(ow[i].pose, mw) < 1e-6 &&
                       std::fabs(ow[i].rms_error - om[i].rms_error) < 1e-6;
            }
            same_as_marker += same;
        }
        if (trial % 2 == 0) {
            matched += any_near(ow, cw, truth_w, 1e-8);
        }
    }
    EXPECT_EQ(matched, trials / 2);
    EXPECT_GE(same_as_marker, trials - 5);  // the same poses whatever the plane's frame

    // Non-square planar targets (random convex or not quadrilaterals in z = 0), noise-free.
    int quads = 0;
    for (int trial = 0; trial < 500; ++trial) {
        MarkerScene s = make_marker(rng, 0);
        for (int i = 0; i < 4; ++i) {
            s.X[3 * i] += 0.3 * s.size * U(rng);
            s.X[3 * i + 1] += 0.3 * s.size * U(rng);
        }
        bool visible = true;
        for (int i = 0; i < 4; ++i) visible = visible && project(s.camera, s.truth, s.X + 3 * i, s.pixels + 2 * i);
        ASSERT_TRUE(visible);
        MarkerPose out[2];
        const int count = solve_planar_p4p(s.pixels, s.X, s.camera, out);
        quads += any_near(out, count, s.truth, 1e-8);
    }
    EXPECT_EQ(quads, 500);
}

TEST(PlanarP4P, BadInputGivesAStatusAndNoPose) {
    std::mt19937_64 rng(164);
    const MarkerScene s = make_marker(rng, 0);
    const Camera cam = s.camera;
    auto run = [&](const double* px, double size, const Camera& c) {
        MarkerPose out[2];
        out[0].rms_error = -7;
        PnPStatus st = PnPStatus::ok;
        const int count = solve_square_marker(px, size, c, out, &st);
        EXPECT_EQ(count, 0);
        EXPECT_EQ(out[0].rms_error, -7);  // untouched
        return st;
    };
    double px[8];
    for (int k = 0; k < 8; ++k) {
        for (double bad : {kNaN, kInf, -kInf}) {
            std::memcpy(px, s.pixels, sizeof px);
            px[k] = bad;
            EXPECT_EQ(run(px, s.size, cam), PnPStatus::non_finite_input);
        }
    }
    EXPECT_EQ(run(s.pixels, 0, cam), PnPStatus::invalid_argument);
    EXPECT_EQ(run(s.pixels, -0.1, cam), PnPStatus::invalid_argument);
    EXPECT_EQ(run(s.pixels, kNaN, cam), PnPStatus::non_finite_input);
    EXPECT_EQ(run(s.pixels, kInf, cam), PnPStatus::non_finite_input);
    // Coincident corners, all four or two of them; collinear corners.
    for (int k = 0; k < 8; ++k) px[k] = s.pixels[k % 2];
    EXPECT_EQ(run(px, s.size, cam), PnPStatus::degenerate_points);
    std::memcpy(px, s.pixels, sizeof px);
    px[2] = px[0];
    px[3] = px[1];
    EXPECT_EQ(run(px, s.size, cam), PnPStatus::degenerate_points);
    for (int i = 0; i < 4; ++i) {
        px[2 * i] = 100 + 50 * i;
        px[2 * i + 1] = 200 + 25 * i;
    }
    EXPECT_EQ(run(px, s.size, cam), PnPStatus::degenerate_points);
    std::memcpy(px, s.pixels, sizeof px);  // three of four on a line
    px[4] = 0.5 * (px[2] + px[6]);
    px[5] = 0.5 * (px[3] + px[7]);
    EXPECT_EQ(run(px, s.size, cam), PnPStatus::degenerate_points);
    // Invalid cameras.
    for (Camera c : {Camera{0, 1000, 640, 360}, Camera{1000, -1, 640, 360}, Camera{kNaN, 1000, 640, 360},
                     Camera{1000, 1000, kInf, 360}, Camera{1000, 1000, 640, 360, kNaN}}) {
        EXPECT_EQ(run(s.pixels, s.size, c), PnPStatus::invalid_camera);
    }
    // Null pointers.
    MarkerPose out[2];
    PnPStatus st = PnPStatus::ok;
    EXPECT_EQ(solve_square_marker(nullptr, s.size, cam, out, &st), 0);
    EXPECT_EQ(st, PnPStatus::invalid_argument);
    EXPECT_EQ(solve_square_marker(s.pixels, s.size, cam, nullptr, &st), 0);
    EXPECT_EQ(st, PnPStatus::invalid_argument);
    EXPECT_EQ(solve_planar_p4p(s.pixels, nullptr, cam, out, &st), 0);
    EXPECT_EQ(st, PnPStatus::invalid_argument);
    EXPECT_GE(solve_square_marker(s.pixels, s.size, cam, out, nullptr), 1);  // status is optional

    // The general planar version: points off their plane, collinear or identical, three of them
    // on one line in their plane.
    auto planar = [&](const double* X) {
        MarkerPose o[2];
        PnPStatus status = PnPStatus::ok;
        EXPECT_EQ(solve_planar_p4p(s.pixels, X, cam, o, &status), 0);
        return status;
    };
    double X[12];
    std::memcpy(X, s.X, sizeof X);
    X[2] = 0.01 * s.size;  // 1 % of the side off the plane
    EXPECT_EQ(planar(X), PnPStatus::invalid_argument);
    X[2] = 1e-6 * s.size;  // within the tolerance: solved
    {
        MarkerPose o[2];
        EXPECT_GE(solve_planar_p4p(s.pixels, X, cam, o, &st), 1);
        EXPECT_EQ(st, PnPStatus::ok);
    }
    for (int i = 0; i < 4; ++i) {
        X[3 * i] = i;
        X[3 * i + 1] = 2 * i;
        X[3 * i + 2] = 0;
    }
    EXPECT_EQ(planar(X), PnPStatus::degenerate_points);
    for (double& v : X) v = 1;
    EXPECT_EQ(planar(X), PnPStatus::degenerate_points);
    std::memcpy(X, s.X, sizeof X);
    X[3] = 0.5 * (X[0] + X[6]);
    X[4] = 0.5 * (X[1] + X[7]);
    EXPECT_EQ(planar(X), PnPStatus::degenerate_points);
    std::memcpy(X, s.X, sizeof X);
    X[5] = kNaN;
    EXPECT_EQ(planar(X), PnPStatus::non_finite_input);
}

TEST(PlanarP4P, RandomAndExtremeInputNeverGivesANonFinitePose) {
    std::mt19937_64 rng(165);
    std::uniform_real_distribution<double> U(-1, 1);
    const double scales[] = {1e-300, 1e-150, 1e-20, 1e-3, 1, 1e3, 1e20, 1e150, 1e300};
    int solved = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        double px[8];
        // A value, then its scale: one draw per statement (see random_draws.hpp).
        const auto scaled = [&](double v) { return v * scales[rng() % 9]; };
        for (double& v : px) v = scaled(U(rng));
        const double size = scaled(std::fabs(U(rng)));
        const double fx = scaled(std::fabs(U(rng)));
        const double fy = scaled(std::fabs(U(rng)));
        Camera cam{fx, fy, U(rng) * 1000, U(rng) * 1000};
        if (trial % 3 == 0) cam.k1 = U(rng);
        MarkerPose out[2];
        PnPStatus st = PnPStatus::ok;
        const int count = solve_square_marker(px, size, cam, out, &st);
        ASSERT_GE(count, 0);
        ASSERT_LE(count, 2);
        EXPECT_EQ(count > 0, st == PnPStatus::ok);
        for (int i = 0; i < count; ++i) {
            EXPECT_TRUE(finite(out[i].pose)) << "trial " << trial;
            EXPECT_TRUE(std::isfinite(out[i].rms_error) && out[i].rms_error >= 0) << "trial " << trial;
        }
        solved += count > 0;
    }
    std::printf("random input: %d / 4000 with a pose\n", solved);

    // Valid scenes with one corner moved by 1e-12 .. 1e12 px (near-coincident, near-collinear,
    // folded or absurd quadrilaterals), and every solver on the four points.
    int with_pose = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        MarkerScene s = make_marker(rng, 0);
        const int k = static_cast<int>(rng() % 8);
        const double sign = U(rng);
        s.pixels[k] += sign * std::pow(10.0, -12 + 24 * std::fabs(U(rng)));
        if (trial % 4 == 0) s.pixels[k ^ 2] = s.pixels[k] + 1e-9 * U(rng);  // near another corner
        MarkerPose out[2];
        PnPStatus st;
        const int count = solve_square_marker(s.pixels, s.size, s.camera, out, &st);
        EXPECT_EQ(count > 0, st == PnPStatus::ok);
        for (int i = 0; i < count; ++i) {
            EXPECT_TRUE(finite(out[i].pose)) << "trial " << trial;
            EXPECT_TRUE(std::isfinite(out[i].rms_error)) << "trial " << trial;
        }
        with_pose += count > 0;
        CameraPose p;
        if (solve_p4p(s.pixels, s.X, s.camera, &p) == PnPStatus::ok) EXPECT_TRUE(finite(p)) << "trial " << trial;
        RansacResult r;
        RansacOptions o;
        o.seed = static_cast<std::uint64_t>(trial);
        o.max_iterations = 200;
        if (estimate_absolute_pose(s.pixels, s.X, 4, s.camera, o, &r) == PnPStatus::ok) {
            EXPECT_TRUE(finite(r.pose)) << "trial " << trial;
            EXPECT_EQ(r.num_inliers, 4);
        }
    }
    std::printf("perturbed corners: %d / 4000 with a pose\n", with_pose);
}

TEST(P4P, PlanarIsNeverWorseThanBeforeAndNonPlanarIsUnchanged) {
    std::mt19937_64 rng(166);
    int better = 0, worse = 0, total = 0, first_flip_old = 0, first_flip_new = 0;
    const int trials = 2000;
    for (int trial = 0; trial < trials; ++trial) {
        const MarkerScene s = make_marker(rng, 1.0);
        CameraPose now, before;
        ASSERT_EQ(solve_p4p(s.pixels, s.X, s.camera, &now), PnPStatus::ok);
        ASSERT_EQ(old_solve_p4p(s.pixels, s.X, s.camera, &before), PnPStatus::ok);
        const double e_now = rms(s.camera, now, s.X, s.pixels), e_before = rms(s.camera, before, s.X, s.pixels);
        ++total;
        worse += e_now > e_before * (1 + 1e-9) + 1e-12;
        better += e_now < e_before * (1 - 1e-6);
        first_flip_old += rotation_error_deg(before.R, s.truth.R) > 5;
        first_flip_new += rotation_error_deg(now.R, s.truth.R) > 5;
    }
    std::printf(
        "planar solve_p4p, sigma 1 px: better rms than before in %d / %d, worse in %d; "
        "rotation error > 5 deg: before %d, now %d\n",
        better, total, worse, first_flip_old, first_flip_new);
    EXPECT_EQ(worse, 0);
    EXPECT_GT(better, 0);  // the planar branches change something

    // Non-planar points: bit-identical to the old solver.
    std::uniform_real_distribution<double> U(-1, 1);
    std::normal_distribution<double> N(0, 1);
    int identical = 0, nonplanar = 0;
    for (int trial = 0; trial < 1000; ++trial) {
        const MarkerScene s = make_marker(rng, 0);
        double X[12], px[8];
        std::memcpy(X, s.X, sizeof X);
        for (int i = 0; i < 4; ++i) X[3 * i + 2] = s.size * (0.1 + 0.5 * std::fabs(U(rng))) * (i % 2 ? 1 : -1);
        bool visible = true;
        for (int i = 0; i < 4; ++i) visible = visible && project(s.camera, s.truth, X + 3 * i, px + 2 * i);
        if (!visible) continue;
        for (double& v : px) v += N(rng);
        CameraPose now, before;
        const PnPStatus a = solve_p4p(px, X, s.camera, &now), b = old_solve_p4p(px, X, s.camera, &before);
        ASSERT_EQ(a, b);
        if (a != PnPStatus::ok) continue;
        identical += std::memcmp(now.R.data(), before.R.data(), 9 * sizeof(double)) == 0 &&
                     std::memcmp(now.t.data(), before.t.data(), 3 * sizeof(double)) == 0 &&
                     std::memcmp(now.q.data(), before.q.data(), 4 * sizeof(double)) == 0;
        ++nonplanar;
    }
    EXPECT_EQ(identical, nonplanar);
    EXPECT_GT(identical, 900);
}

TEST(Ransac, FourNoisyMarkerCornersNeverGiveNoModelWhenALeastSquaresPoseFits) {
    std::mt19937_64 rng(167);
    const int trials = 2000;
    int no_model = 0, violations = 0, p4p_fits = 0, close = 0;
    RansacOptions o;  // threshold 4 px
    for (int trial = 0; trial < trials; ++trial) {
        const MarkerScene s = make_marker(rng, 1.0);
        o.seed = static_cast<std::uint64_t>(trial);
        RansacResult r;
        const PnPStatus st = estimate_absolute_pose(s.pixels, s.X, 4, s.camera, o, &r);
        CameraPose p;
        ASSERT_EQ(solve_p4p(s.pixels, s.X, s.camera, &p), PnPStatus::ok);
        const bool fits = max_error(s.camera, p, s.X, s.pixels) < o.threshold;
        p4p_fits += fits;
        no_model += st == PnPStatus::no_model;
        violations += fits && st != PnPStatus::ok;
        if (st == PnPStatus::ok) {
            EXPECT_EQ(r.num_inliers, 4);
            close += rotation_error_deg(r.pose.R, s.truth.R) < 5;
            // With all four within the threshold, MSAC is the sum of squares: no worse than solve_p4p's.
            if (fits)
                EXPECT_LE(rms(s.camera, r.pose, s.X, s.pixels), rms(s.camera, p, s.X, s.pixels) * (1 + 1e-9) + 1e-12);
        }
    }
    std::printf(
        "estimate_absolute_pose on 4 noisy corners (sigma 1 px, threshold 4 px): no_model %d / %d; "
        "solve_p4p fits all four in %d; no_model where it fits: %d; "
        "pose within 5 deg of the truth %d\n",
        no_model, trials, p4p_fits, violations, close);
    EXPECT_EQ(violations, 0);
    EXPECT_GT(p4p_fits, trials * 9 / 10);
}

// Few points, thresholds near the noise: no_model only where not even the least-squares pose
// (LM from the truth on all points) has 4 inliers. Before the least-squares fallback these 500
// scenes per case gave no_model 180 / 9 / 0 / 39 / 5 times, 172 / 7 / 0 / 1 / 1 of them with a
// fitting least-squares pose.
TEST(Ransac, FewPointsGiveNoModelOnlyWithoutAFittingPose) {
    struct Case {
        int n;
        double threshold;
    };
    for (const Case c : {Case{4, 2.0}, Case{5, 2.0}, Case{6, 2.0}, Case{7, 0.7}, Case{7, 1.0}}) {
        int no_model = 0, violations = 0;
        for (int trial = 0; trial < 500; ++trial) {
            const robust_test::Scene s =
                robust_test::make_scene(77000 + trial + 1000 * c.n, c.n, 0.0, 1.0, trial % 2 == 0);
            RansacOptions o;
            o.threshold = c.threshold;
            o.seed = static_cast<std::uint64_t>(trial);
            o.max_iterations = 2000;
            RansacResult r;
            const PnPStatus st = estimate_absolute_pose(s.pixels.data(), s.points.data(), c.n, s.camera, o, &r);
            RansacOptions ls_options;
            ls_options.threshold = 1e6;
            RansacResult ls;
            ASSERT_EQ(refine_pose(s.pixels.data(), s.points.data(), c.n, s.camera, s.truth, ls_options, &ls),
                      PnPStatus::ok);
            int inliers = 0;
            for (int i = 0; i < c.n; ++i) {
                double uv[2];
                inliers += project(s.camera, ls.pose, &s.points[3 * i], uv) &&
                           std::hypot(uv[0] - s.pixels[2 * i], uv[1] - s.pixels[2 * i + 1]) < c.threshold;
            }
            no_model += st == PnPStatus::no_model;
            violations += st == PnPStatus::no_model && inliers >= 4;
            if (st == PnPStatus::ok) EXPECT_GE(r.num_inliers, 4);
        }
        std::printf(
            "n %d, threshold %.1f px, sigma 1 px: no_model %d / 500, where the least-squares pose has 4 "
            "inliers %d\n",
            c.n, c.threshold, no_model, violations);
        EXPECT_EQ(violations, 0);
    }
}

// Up to 6 points the least-squares fallback tries every triple, so sampling stops at 100
// minimal samples: with no sample passing the fourth-point test it used to run all
// max_iterations (~6 ms a call from JS on 4 noisy corners). Beyond 6 points it does not.
TEST(Ransac, FewPointsSampleAtMost100MinimalSamples) {
    for (const int n : {4, 7}) {
        for (int trial = 0; trial < 20; ++trial) {
            // Pixel noise of 1 px and a threshold of 0.01 px: no minimal sample passes.
            const robust_test::Scene s = robust_test::make_scene(91000 + trial + 1000 * n, n, 0.0, 1.0, false);
            RansacOptions o;
            o.threshold = 0.01;
            o.max_iterations = 1000;
            o.seed = static_cast<std::uint64_t>(trial);
            RansacResult r;
            estimate_absolute_pose(s.pixels.data(), s.points.data(), n, s.camera, o, &r);
            if (n == 4)
                EXPECT_EQ(r.iterations, 100) << "trial " << trial;
            else
                EXPECT_GT(r.iterations, 100) << "trial " << trial;  // the cap is for few points only
        }
    }
}
