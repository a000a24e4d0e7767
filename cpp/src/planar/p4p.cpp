// Four points in general position: solve_p4p, and the four-point step RANSAC shares.
//
// solve_p4p: P3P on each triple, the candidate with the smallest reprojection error on all four,
// then least-squares LM on the four; for coplanar points also both poses of the planar
// ambiguity (plane_pose.cpp), each refined, keeping the lowest error.
#include <cmath>
#include <limits>

#include "lambdatwist/robust_pose.hpp"
#include "p3p/p3p_rt.hpp"
#include "planar/planar.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist {

namespace detail {

double sum_squared_errors(const PnPProblem& pb, const PoseRt& P) {
    double cost = 0;
    for (const Correspondence& k : pb.pts) cost += squared_error(k, P, pb.s1, pb.s2);
    return cost;
}

int least_squares_lm(const PnPProblem& pb, PoseRt* P, double* H) {
    // Plain least squares: a huge threshold makes the truncated loss quadratic everywhere.
    // Converged at a step below 1e-12 (rad; relative for t) or a relative decrease of 1e-12:
    // fewer iterations than at rounding level (1e-14), with poses and rms errors that differ
    // from those only far below the noise of any pixel data (docs/benchmarks.md, "Robust
    // estimator and planar solvers: measurements").
    return robust_lm(pb, {50, 1e150, RobustLoss::truncated, 1e-24, 1e-12}, P, nullptr, H);
}

bool p4p_best(const PnPProblem& pb, PoseRt* out, int* lm_runs) {
    int runs_ = 0;
    int& runs = lm_runs ? *lm_runs : runs_;
    runs = 0;
    PoseRt best{};
    double best_cost = std::numeric_limits<double>::infinity();
    // The four triples (each leaving one point out), two at a time (p3p_rt_pair), in order.
    for (int first = 0; first < 4; first += 2) {
        double y9[2][9], x9[2][9];
        for (int q = 0; q < 2; ++q)
            for (int j = 0, m = 0; j < 4; ++j) {
                if (j == first + q) continue;
                for (int c = 0; c < 3; ++c) y9[q][3 * m + c] = pb.pts[j].y[c], x9[q][3 * m + c] = pb.pts[j].X[c];
                ++m;
            }
        PoseRt poses[2][4];
        int counts[2];
        p3p_rt_pair(y9, x9, poses, counts);
        for (int q = 0; q < 2; ++q)
            for (int c = 0; c < counts[q]; ++c) {
                const double cost = sum_squared_errors(pb, poses[q][c]);
                if (cost < best_cost) {
                    best_cost = cost;
                    best = poses[q][c];
                }
            }
    }
    if (std::isfinite(best_cost)) {
        least_squares_lm(pb, &best);
        ++runs;
    }
    // Coplanar points: also both poses of the planar ambiguity, refined; the lowest error wins
    // (ties keep the P3P pose, so the result is never worse than without them; and a planar pose
    // may exist where no P3P candidate has all four points in front).
    PlaneFrame f;
    if (plane_frame(pb, &f) && f.off_plane <= kPlanarTolerance) {
        PoseRt planar[2];
        const int count = planar_poses(pb, f, planar);
        runs += count;
        if (std::isfinite(best_cost)) best_cost = sum_squared_errors(pb, best);
        for (int i = 0; i < count; ++i) {
            const double cost = sum_squared_errors(pb, planar[i]);
            if (cost < best_cost) {
                best_cost = cost;
                best = planar[i];
            }
        }
    }
    if (!std::isfinite(best_cost)) return false;
    *out = best;
    return true;
}

}  // namespace detail

PnPStatus solve_p4p(const double* points2d, const double* points3d, const Camera& camera, CameraPose* pose) {
    if (!pose) return PnPStatus::invalid_argument;
    LAMBDATWIST_SCRATCH detail::PnPProblem pb;  // reused: no allocation after the first call
    const PnPStatus s = detail::prepare_pixels(points2d, points3d, 4, camera, &pb);
    if (s != PnPStatus::ok) return s;
    detail::PoseRt best;
    if (!detail::p4p_best(pb, &best)) return PnPStatus::no_model;
    *pose = detail::to_camera_pose(best);
    return PnPStatus::ok;
}

}  // namespace lambdatwist
