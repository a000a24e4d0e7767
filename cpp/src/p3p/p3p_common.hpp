// Pieces of the scalar solver (p3p.cpp) that the two-lane batch solver (p3p_batch.cpp) shares.
#pragma once

#include <Eigen/Core>
#include <cfloat>
#include <cmath>

#include "lambdatwist/p3p.hpp"
#include "math/lanes.hpp"
#include "math/vec3.hpp"
#include "p3p/p3p_rt.hpp"

namespace lambdatwist::detail {

// p3p()'s input checks (prepare() of p3p.cpp) on flat arrays: the status, and for valid input
// the unit bearings and the points divided by *scale (a power of two; 1 unless they were near
// the ends of the double range), as the scalar solver goes on with them. Only for input that the
// lanes' quick checks turned away (p3p_batch.cpp): bad, tiny or huge.
P3PStatus prepare_flat(const double y9[9], const double x9[9], double y_out[9], double x_out[9], double* scale);

#if LAMBDATWIST_P3P_VIA_LANES
// p3p() with the default options, run on the batch solver's lanes (p3p_batch.cpp; lanes.hpp says
// where and why).
int p3p_via_lanes(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3], CameraPose poses[4],
                  P3PStatus* status);
#endif

// Relative size below which a configuration counts as exactly degenerate: distances between
// points relative to the largest, and the sine of the triangle's angle at x1. Exact data
// rounded to double sits near 1e-16, far below.
inline constexpr double kDegenerate = 1e-12;
// Bearings whose cosine rounds to within 4 ulp of 1 (angle below ~3e-8 rad) are parallel.
inline constexpr double kParallelCosine = 1 - 4 * DBL_EPSILON;

// 1/sqrt(s) for s = 1 + d: the series 1 - d/2 + 3d^2/8 (error 5|d|^3/16 < 1e-18 for
// |d| < 1e-6) with no square root or division on the common path, the root otherwise.
LAMBDATWIST_INLINE double inv_sqrt_near_one(double s) {
    const double d = s - 1;
    return std::fabs(d) < 1e-6 ? 1 - 0.5 * d * (1 - 0.75 * d) : 1 / std::sqrt(s);
}

// Unit quaternion (w >= 0) of an orthonormal R: Shepperd's method without its four-way branch.
// For a rotation, K = [[1+tr, R21-R12, R02-R20, R10-R01], [., 1+2R00-tr, R01+R10, R02+R20],
// [., ., 1+2R11-tr, R12+R21], [., ., ., 1+2R22-tr]] (symmetric) equals 4 q q^T, so its row with
// the largest diagonal, divided by 2 sqrt(that diagonal), is +-q with no cancellation.
inline Eigen::Vector4d quaternion_of(const Mat3& R) {
    const double tr = R(0, 0) + R(1, 1) + R(2, 2);
    const double d0 = 1 + tr, d1 = 1 + 2 * R(0, 0) - tr, d2 = 1 + 2 * R(1, 1) - tr, d3 = 1 + 2 * R(2, 2) - tr;
    const double k01 = R(2, 1) - R(1, 2), k02 = R(0, 2) - R(2, 0), k03 = R(1, 0) - R(0, 1);
    const double k12 = R(0, 1) + R(1, 0), k13 = R(0, 2) + R(2, 0), k23 = R(1, 2) + R(2, 1);
    const double K[4][4] = {{d0, k01, k02, k03}, {k01, d1, k12, k13}, {k02, k12, d2, k23}, {k03, k13, k23, d3}};
    const int a = pick(d0 >= d1, 0, 1), b = pick(d2 >= d3, 2, 3);  // branch-free: data (vec3.hpp)
    const int k = pick(K[a][a] >= K[b][b], a, b);
    const double* row = K[k];
    // R is orthonormal to rounding (F and G are), and so the quaternion is unit to rounding
    // without a normalising step, which would only cost time (docs/benchmarks.md, "P3P solver:
    // speed"). Then w >= 0.
    const double f = std::copysign(0.5 / std::sqrt(row[k]), row[0]);
    return Eigen::Vector4d(row[0] * f, row[1] * f, row[2] * f, row[3] * f);
}

}  // namespace lambdatwist::detail
