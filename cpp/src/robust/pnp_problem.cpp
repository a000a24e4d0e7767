// Validation and preparation of correspondences for robust pose estimation.
#include <cmath>

#include "robust/pnp_problem.hpp"

namespace lambdatwist::detail {

namespace {

// All points identical, or all on one line, relative to their spread (1e-12 of the coordinates'
// magnitude for identical, 1e-9 of the spread off the line for collinear).
bool degenerate_points(const double* X, int n) {
    double c[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) c[k] += X[3 * i + k];
    for (double& v : c) v /= n;
    int far = 0;
    double far2 = 0, mag2 = dot3(c, c);
    for (int i = 0; i < n; ++i) {
        const double d[3] = {X[3 * i] - c[0], X[3 * i + 1] - c[1], X[3 * i + 2] - c[2]};
        const double d2 = dot3(d, d);
        if (d2 > far2) {
            far2 = d2;
            far = i;
        }
    }
    if (!(far2 > 1e-24 * mag2) || far2 == 0) return true;  // all identical
    const double inv = 1 / std::sqrt(far2);
    const double u[3] = {(X[3 * far] - c[0]) * inv, (X[3 * far + 1] - c[1]) * inv, (X[3 * far + 2] - c[2]) * inv};
    double off2 = 0;
    for (int i = 0; i < n; ++i) {
        const double d[3] = {X[3 * i] - c[0], X[3 * i + 1] - c[1], X[3 * i + 2] - c[2]};
        const double a = dot3(d, u);
        const double e[3] = {d[0] - a * u[0], d[1] - a * u[1], d[2] - a * u[2]};
        off2 = std::fmax(off2, dot3(e, e));
    }
    return !(off2 > 1e-18 * far2);
}

PnPStatus check_common(const double* observations, int dims, const double* points3d, int n) {
    if (n < 4) return PnPStatus::too_few_points;
    if (!observations || !points3d) return PnPStatus::invalid_argument;
    if (!all_finite(observations, static_cast<long>(dims) * n) || !all_finite(points3d, 3L * n))
        return PnPStatus::non_finite_input;
    if (degenerate_points(points3d, n)) return PnPStatus::degenerate_points;
    return PnPStatus::ok;
}

void set_point(Correspondence& k, const double* X) {
    for (int j = 0; j < 3; ++j) k.X[j] = X[j];
}

}  // namespace

PoseRt to_rt(const CameraPose& pose) {
    PoseRt P;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) P.R[3 * r + c] = pose.R(r, c);
        P.t[r] = pose.t(r);
    }
    return P;
}

CameraPose to_camera_pose(const PoseRt& P) {
    CameraPose pose;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) pose.R(r, c) = P.R[3 * r + c];
        pose.t(r) = P.t[r];
    }
    pose.q = rotation_to_quaternion(pose.R);
    pose.R = quaternion_to_rotation(pose.q);
    return pose;
}

PnPStatus check_options(const RansacOptions& o) {
    // threshold^2 must stay a normal number, and 1e4 threshold^2 (the cost of a point behind
    // the camera) finite.
    if (!(o.threshold >= 1e-150 && o.threshold <= 1e150)) return PnPStatus::invalid_argument;
    if (!(o.confidence > 0 && o.confidence <= 1)) return PnPStatus::invalid_argument;
    if (o.min_iterations < 0 || o.max_iterations < 1 || o.min_iterations > o.max_iterations)
        return PnPStatus::invalid_argument;
    if (o.loss != RobustLoss::truncated && o.loss != RobustLoss::huber && o.loss != RobustLoss::cauchy)
        return PnPStatus::invalid_argument;
    return PnPStatus::ok;
}

PnPStatus prepare_pixels(const double* points2d, const double* points3d, int n, const Camera& camera, PnPProblem* pb) {
    PnPStatus s = check_common(points2d, 2, points3d, n);
    if (s != PnPStatus::ok) return s;
    if ((s = check_camera(camera)) != PnPStatus::ok) return s;
    pb->pts.resize(n);
    pb->s1 = camera.fx;
    pb->s2 = camera.fy;
    for (int i = 0; i < n; ++i) {
        Correspondence& k = pb->pts[i];
        set_point(k, points3d + 3 * i);
        double x, y;
        const bool ok = undistort(camera, (points2d[2 * i] - camera.cx) / camera.fx,
                                  (points2d[2 * i + 1] - camera.cy) / camera.fy, &x, &y);
        if (!ok) x = y = 0;
        const double a1[3] = {1, 0, -x}, a2[3] = {0, 1, -y}, c[3] = {0, 0, ok ? 1.0 : 0.0};
        const double inv = 1 / std::sqrt(x * x + y * y + 1);
        for (int j = 0; j < 3; ++j) {
            k.a1[j] = a1[j];
            k.a2[j] = a2[j];
            k.c[j] = c[j];
        }
        k.y[0] = x * inv;
        k.y[1] = y * inv;
        k.y[2] = inv;
    }
    return PnPStatus::ok;
}

PnPStatus prepare_bearings(const double* bearings, const double* points3d, int n, PnPProblem* pb) {
    const PnPStatus s = check_common(bearings, 3, points3d, n);
    if (s != PnPStatus::ok) return s;
    pb->pts.resize(n);
    pb->s1 = pb->s2 = 1;
    for (int i = 0; i < n; ++i) {
        const double* b = bearings + 3 * i;
        const double len2 = dot3(b, b);
        if (!(len2 > 1e-300)) return PnPStatus::degenerate_points;  // a zero bearing
        Correspondence& k = pb->pts[i];
        set_point(k, points3d + 3 * i);
        const double inv = 1 / std::sqrt(len2);
        for (int j = 0; j < 3; ++j) k.y[j] = k.c[j] = b[j] * inv;
        // a1: the unit vector normal to y in the plane of y and its smallest axis; a2 = y x a1.
        const double* y = k.y;
        const int m = (std::fabs(y[0]) <= std::fabs(y[1]) && std::fabs(y[0]) <= std::fabs(y[2])) ? 0
                      : (std::fabs(y[1]) <= std::fabs(y[2]))                                     ? 1
                                                                                                 : 2;
        double e[3] = {0, 0, 0};
        e[m] = 1;
        const double a = y[m];
        double a1[3] = {e[0] - a * y[0], e[1] - a * y[1], e[2] - a * y[2]};
        const double n1 = 1 / std::sqrt(dot3(a1, a1));
        for (double& v : a1) v *= n1;
        for (int j = 0; j < 3; ++j) k.a1[j] = a1[j];
        k.a2[0] = y[1] * a1[2] - y[2] * a1[1];
        k.a2[1] = y[2] * a1[0] - y[0] * a1[2];
        k.a2[2] = y[0] * a1[1] - y[1] * a1[0];
    }
    return PnPStatus::ok;
}

}  // namespace lambdatwist::detail
