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

}  // namespace lambdatwist::detail
