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
#include "math/lanes.hpp"
#include "math/mat3.hpp"
#include "math/pose_rt.hpp"

namespace lambdatwist::detail {

struct Correspondence {
    double X[3];  // world point
    double a1[3], a2[3], c[3];
    double y[3];  // unit bearing, for the minimal solver
};

// A function's scratch problem, reused so that a call allocates nothing after the first: one per
// thread. The wasm module runs on one thread, and thread-local storage there would make the
// linker ask for atomics (with bulk memory).
#if defined(__wasm__) && !defined(__wasm_atomics__)
#define LAMBDATWIST_SCRATCH static
#else
#define LAMBDATWIST_SCRATCH static thread_local
#endif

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

// The two error rows of one correspondence in the two lanes of F2 (row 0 in lane 0, s = (s1, s2)):
// the errors r and the six Jacobian columns J for the update R <- Exp([w]x) R, t <- t + v,
// columns (w, v). False when the point is not in front.
LAMBDATWIST_LANE_INLINE bool error_rows(const Correspondence& k, const PoseRt& P, F2 s, F2* r, F2 J[6]) {
    const double* X = k.X;
    const double q[3] = {P.R[0] * X[0] + P.R[1] * X[1] + P.R[2] * X[2], P.R[3] * X[0] + P.R[4] * X[1] + P.R[5] * X[2],
                         P.R[6] * X[0] + P.R[7] * X[1] + P.R[8] * X[2]};
    const double p[3] = {q[0] + P.t[0], q[1] + P.t[1], q[2] + P.t[2]};
    const double d = dot3(k.c, p);
    if (!(d > 0)) return false;
    const F2 inv = splat(1 / d);
    const F2 a0 = F2{k.a1[0], k.a2[0]}, a1 = F2{k.a1[1], k.a2[1]}, a2 = F2{k.a1[2], k.a2[2]};
    const F2 n = (a0 * splat(p[0]) + a1 * splat(p[1]) + a2 * splat(p[2])) * inv;  // unscaled errors
    *r = s * n;
    // d r / d p = s (a - n c) / d; d p / d w = -[q]x, so d r / d w = q x (d r / d p).
    const F2 g0 = s * (a0 - n * splat(k.c[0])) * inv, g1 = s * (a1 - n * splat(k.c[1])) * inv,
             g2 = s * (a2 - n * splat(k.c[2])) * inv;
    J[0] = splat(q[1]) * g2 - splat(q[2]) * g1;
    J[1] = splat(q[2]) * g0 - splat(q[0]) * g2;
    J[2] = splat(q[0]) * g1 - splat(q[1]) * g0;
    J[3] = g0;
    J[4] = g1;
    J[5] = g2;
    return true;
}

}  // namespace lambdatwist::detail
