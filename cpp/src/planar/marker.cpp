// solve_planar_p4p and solve_square_marker: both poses of the planar ambiguity of four
// coplanar points (plane_pose.cpp), each refined, ordered by their reprojection error.
#include <cmath>

#include "lambdatwist/marker.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "planar/planar.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist {

namespace {

int fail(PnPStatus s, PnPStatus* status) {
    if (status) *status = s;
    return 0;
}

// Two refined poses are the same to 1e-6 (rotation entries, translation relative to its size).
// Plain scalar arithmetic, so that the decision is the same in every build.
bool same_pose(const CameraPose& pa, const CameraPose& pb) {
    const detail::PoseRt a = detail::to_rt(pa), b = detail::to_rt(pb);
    double dR = 0, dt2 = 0, a2 = 0, b2 = 0;
    for (int i = 0; i < 9; ++i) dR = std::fmax(dR, std::fabs(a.R[i] - b.R[i]));
    for (int r = 0; r < 3; ++r) {
        const double d = a.t[r] - b.t[r];
        dt2 += d * d;
        a2 += a.t[r] * a.t[r];
        b2 += b.t[r] * b.t[r];
    }
    return dR < 1e-6 && std::sqrt(dt2) <= 1e-6 * (std::sqrt(a2) + std::sqrt(b2));
}

}  // namespace

namespace detail {

int planar_p4p(const double* points2d, const double* points3d, const Camera& camera, MarkerPose out[2],
               PnPStatus* status, double (*H)[36], const PnPProblem** problem) {
    if (!out) return fail(PnPStatus::invalid_argument, status);
    LAMBDATWIST_SCRATCH detail::PnPProblem pb;  // reused: no allocation after the first call
    if (problem) *problem = &pb;
    const PnPStatus s = detail::prepare_pixels(points2d, points3d, 4, camera, &pb);
    if (s != PnPStatus::ok) return fail(s, status);
    detail::PlaneFrame f;
    if (!detail::plane_frame(pb, &f)) return fail(PnPStatus::degenerate_points, status);
    if (!(f.off_plane <= detail::kPlanarTolerance)) return fail(PnPStatus::invalid_argument, status);
    for (const detail::Correspondence& k : pb.pts)
        if (!(k.c[2] > 0)) return fail(PnPStatus::no_model, status);  // a pixel beyond the distortion's fold
    detail::PoseRt refined[2];
    double refined_H[2][36];
    int seeds = 0;
    const int n_refined = detail::planar_poses(pb, f, refined, &seeds, H ? refined_H : nullptr);
    if (seeds != 2) return fail(PnPStatus::degenerate_points, status);
    MarkerPose found[2];
    int from[2];  // the refined pose each found one is
    int count = 0;
    for (int r = 0; r < n_refined; ++r) {
        const detail::PoseRt& P = refined[r];
        MarkerPose m;
        m.pose = detail::to_camera_pose(P);
        const double cost = detail::sum_squared_errors(pb, detail::to_rt(m.pose));  // of the pose as returned
        if (!std::isfinite(cost)) continue;                                         // a point behind the camera
        m.rms_error = std::sqrt(0.25 * cost);
        if (count == 1 && same_pose(found[0].pose, m.pose)) {
            if (m.rms_error < found[0].rms_error) found[0] = m, from[0] = r;
            continue;
        }
        from[count] = r;
        found[count++] = m;
    }
    if (count == 0) return fail(PnPStatus::no_model, status);
    const bool swap = count == 2 && found[1].rms_error < found[0].rms_error;
    for (int i = 0; i < count; ++i) {
        const int k = swap ? 1 - i : i;
        out[i] = found[k];
        if (H)
            for (int a = 0; a < 36; ++a) H[i][a] = refined_H[from[k]][a];
    }
    if (status) *status = PnPStatus::ok;
    return count;
}

}  // namespace detail

int solve_planar_p4p(const double* points2d, const double* points3d, const Camera& camera, MarkerPose out[2],
                     PnPStatus* status) {
    return detail::planar_p4p(points2d, points3d, camera, out, status, nullptr, nullptr);
}

int detail::square_marker(const double* corners, double size, const Camera& camera, MarkerPose out[2],
                          PnPStatus* status, double (*H)[36], const PnPProblem** problem) {
    if (!corners || !out) return fail(PnPStatus::invalid_argument, status);
    if (!std::isfinite(size)) return fail(PnPStatus::non_finite_input, status);
    if (!(size > 0)) return fail(PnPStatus::invalid_argument, status);
    const double h = 0.5 * size;
    const double X[12] = {-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0};
    return planar_p4p(corners, X, camera, out, status, H, problem);
}

int solve_square_marker(const double* corners, double size, const Camera& camera, MarkerPose out[2],
                        PnPStatus* status) {
    return detail::square_marker(corners, size, camera, out, status, nullptr, nullptr);
}

}  // namespace lambdatwist
