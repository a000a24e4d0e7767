// Four points (e.g. the corners of a planar marker): P3P on each triple, the candidate with
// the smallest reprojection error on all four, then least-squares LM on the four.
#include <cmath>

#include "lambdatwist/p3p.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist {

PnPStatus solve_p4p(const double* points2d, const double* points3d, const Camera& camera, CameraPose* pose) {
    if (!pose) return PnPStatus::invalid_argument;
    detail::PnPProblem pb;
    pb.pts.reserve(4);
    const PnPStatus s = detail::prepare_pixels(points2d, points3d, 4, camera, &pb);
    if (s != PnPStatus::ok) return s;
    detail::PoseRt best{};
    double best_cost = std::numeric_limits<double>::infinity();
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
    // Plain least squares: a huge threshold makes the truncated loss quadratic everywhere.
    detail::robust_lm(pb, {50, 1e150, RobustLoss::truncated}, &best);
    *pose = detail::to_camera_pose(best);
    return PnPStatus::ok;
}

}  // namespace lambdatwist
