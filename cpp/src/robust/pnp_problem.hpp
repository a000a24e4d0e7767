// Correspondences prepared for robust pose estimation, and the one error model every part of it
// (RANSAC scoring, Levenberg-Marquardt, the inlier mask) shares.
//
// Each observation is stored as two planes through the camera centre (normals a1, a2) and a
// viewing direction c: for p = R X + t the error is (s1 a1.p, s2 a2.p) / (c.p). Pixels give
// a1 = (1, 0, -x), a2 = (0, 1, -y), c = (0, 0, 1) and (s1, s2) = (fx, fy), i.e. the pixel
// reprojection error in the undistorted image; a bearing y gives an orthonormal a1, a2 normal
// to it and c = y, i.e. the tangent of the angular error along two axes.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "lambdatwist/pose.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "math/mat3.hpp"
#include "math/pose_rt.hpp"

namespace lambdatwist::detail {

struct Correspondence {
    double X[3];  // world point
    double a1[3], a2[3], c[3];
    double y[3];  // unit bearing, for the minimal solver
};

struct PnPProblem {
    std::vector<Correspondence> pts;
    double s1 = 1, s2 = 1;
    std::vector<std::uint8_t> active;  // scratch: the points a refinement runs on
    int size() const { return static_cast<int>(pts.size()); }
};

PoseRt to_rt(const CameraPose& pose);
CameraPose to_camera_pose(const PoseRt& pose);  // R re-orthonormalised through its quaternion

PnPStatus check_camera(const Camera& camera);
PnPStatus check_options(const RansacOptions& options);
// Validate and convert. Points that cannot be undistorted are kept with c = 0, so that they
// are never in front of the camera, i.e. never inliers.
PnPStatus prepare_pixels(const double* points2d, const double* points3d, int n, const Camera& camera,
                         PnPProblem* problem);
PnPStatus prepare_bearings(const double* bearings, const double* points3d, int n, PnPProblem* problem);

// No value among v[0 .. count - 1] is NaN or infinite.
inline bool all_finite(const double* v, long count) {
    for (long i = 0; i < count; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

inline void transform(const PoseRt& P, const double* X, double p[3]) {
    p[0] = P.R[0] * X[0] + P.R[1] * X[1] + P.R[2] * X[2] + P.t[0];
    p[1] = P.R[3] * X[0] + P.R[4] * X[1] + P.R[5] * X[2] + P.t[1];
    p[2] = P.R[6] * X[0] + P.R[7] * X[1] + P.R[8] * X[2] + P.t[2];
}

// Squared (scaled) error of one correspondence; +inf when the point is not in front.
inline double squared_error(const Correspondence& k, const PoseRt& P, double s1, double s2) {
    double p[3];
    transform(P, k.X, p);
    const double d = dot3(k.c, p);
    if (!(d > 0)) return std::numeric_limits<double>::infinity();
    const double inv = 1 / d;
    const double e1 = s1 * dot3(k.a1, p) * inv, e2 = s2 * dot3(k.a2, p) * inv;
    return e1 * e1 + e2 * e2;
}

// Error r (2) and its Jacobian J (2 rows of 6, row-major) for the update R <- Exp([w]x) R,
// t <- t + v, columns (w, v). False when the point is not in front.
inline bool residual_jacobian(const Correspondence& k, const PoseRt& P, double s1, double s2, double r[2],
                              double J[12]) {
    const double* X = k.X;
    const double q[3] = {P.R[0] * X[0] + P.R[1] * X[1] + P.R[2] * X[2], P.R[3] * X[0] + P.R[4] * X[1] + P.R[5] * X[2],
                         P.R[6] * X[0] + P.R[7] * X[1] + P.R[8] * X[2]};
    const double p[3] = {q[0] + P.t[0], q[1] + P.t[1], q[2] + P.t[2]};
    const double d = dot3(k.c, p);
    if (!(d > 0)) return false;
    const double inv = 1 / d;
    const double* a[2] = {k.a1, k.a2};
    const double s[2] = {s1, s2};
    for (int row = 0; row < 2; ++row) {
        const double n = dot3(a[row], p) * inv;  // unscaled error
        r[row] = s[row] * n;
        // d r / d p = s (a - n c) / d; d p / d w = -[q]x, so d r / d w = q x (d r / d p).
        const double g[3] = {s[row] * (a[row][0] - n * k.c[0]) * inv, s[row] * (a[row][1] - n * k.c[1]) * inv,
                             s[row] * (a[row][2] - n * k.c[2]) * inv};
        double* Jr = J + 6 * row;
        Jr[0] = q[1] * g[2] - q[2] * g[1];
        Jr[1] = q[2] * g[0] - q[0] * g[2];
        Jr[2] = q[0] * g[1] - q[1] * g[0];
        Jr[3] = g[0];
        Jr[4] = g[1];
        Jr[5] = g[2];
    }
    return true;
}

}  // namespace lambdatwist::detail
