// Newton refinement of Lambda on Eq. (4) (Sect. 3.8): three equations, three unknowns,
//   r_ij(Lambda) = |lambda_i y_i - lambda_j y_j|^2 - a_ij,   ij in {12, 13, 23}.
// The residual is evaluated in this vector form rather than as
// lambda_i^2 + lambda_j^2 - 2 b_ij lambda_i lambda_j: for nearly parallel bearings (b_ij ~ 1)
// the scalar form cancels catastrophically, the vector one does not.
// A step is kept only if it lowers the residual of the current iterate.
#pragma once

#include <cmath>

#include "vec3.hpp"

namespace lambdatwist::detail {

struct LambdaResidual {
    Vec3 z[3];  // lambda_i y_i - lambda_j y_j for ij = 12, 13, 23
    double r[3];
    double norm2;
};

LAMBDATWIST_INLINE LambdaResidual lambda_residual(const Vec3 y[3], const double a[3], const Vec3& L) {
    LambdaResidual res;
    const Vec3 p0 = y[0] * L[0], p1 = y[1] * L[1], p2 = y[2] * L[2];
    res.z[0] = p0 - p1;
    res.z[1] = p0 - p2;
    res.z[2] = p1 - p2;
    for (int k = 0; k < 3; ++k) res.r[k] = norm2(res.z[k]) - a[k];
    res.norm2 = res.r[0] * res.r[0] + res.r[1] * res.r[1] + res.r[2] * res.r[2];
    return res;
}

// Refines L in place and leaves in `cur` the residual at the final L (its z_ij give the
// rotation). b = (b12, b13, b23). Stops after `max_steps`, when a step fails to lower the
// residual, or once a step is below 1e-10 relative: Newton converges quadratically, so the
// next one would be below rounding.
LAMBDATWIST_INLINE void refine_lambda(const Vec3 y[3], const double a[3], const double b[3], Vec3& L, int max_steps,
                          LambdaResidual& cur) {
    cur = lambda_residual(y, a, L);
    for (int it = 0; it < max_steps && cur.norm2 > 0; ++it) {
        // J = 2 [ l1 - b12 l2   l2 - b12 l1       0       ]   =: [ p  q  0 ]
        //       [ l1 - b13 l3       0        l3 - b13 l1  ]      [ c  0  d ]
        //       [      0        l2 - b23 l3  l3 - b23 l2  ]      [ 0  e  f ]
        // (z_ij . y_i = l_i - b_ij l_j for unit bearings; J only steers, r decides.)
        const double p = 2 * (L[0] - b[0] * L[1]), q = 2 * (L[1] - b[0] * L[0]);
        const double c = 2 * (L[0] - b[1] * L[2]), d = 2 * (L[2] - b[1] * L[0]);
        const double e = 2 * (L[1] - b[2] * L[2]), f = 2 * (L[2] - b[2] * L[1]);
        const double det = p * d * e + q * c * f;
        if (det == 0) break;
        const double* r = cur.r;
        // delta = J^{-1} r via the adjugate.
        const double inv = 1 / det;
        const double d0 = (d * e * r[0] + q * f * r[1] - q * d * r[2]) * inv;
        const double d1 = (c * f * r[0] - p * f * r[1] + p * d * r[2]) * inv;
        const double d2 = (-c * e * r[0] + p * e * r[1] + q * c * r[2]) * inv;
        const Vec3 next = {{L[0] - d0, L[1] - d1, L[2] - d2}};
        const LambdaResidual res = lambda_residual(y, a, next);
        if (!(res.norm2 < cur.norm2)) break;
        L = next;
        cur = res;
        const double step = std::fabs(d0) + std::fabs(d1) + std::fabs(d2);
        if (step <= 1e-10 * (L[0] + L[1] + L[2])) break;
    }
}

}  // namespace lambdatwist::detail
