// Newton refinement of Lambda on Eq. (4) (Sect. 3.8): three equations, three unknowns,
//   r_ij(Lambda) = |lambda_i y_i - lambda_j y_j|^2 - a_ij,   ij in {12, 13, 23}.
// The residual is evaluated in this vector form rather than as
// lambda_i^2 + lambda_j^2 - 2 b_ij lambda_i lambda_j: for nearly parallel bearings (b_ij ~ 1)
// the scalar form cancels catastrophically, the vector one does not.
// A step is kept only if it lowers the residual of the current iterate.
#pragma once

#include <Eigen/Core>

namespace lambdatwist::detail {

struct LambdaResidual {
    Eigen::Vector3d z12, z13, z23;  // lambda_i y_i - lambda_j y_j
    Eigen::Vector3d r;
    double norm2;
};

inline LambdaResidual lambda_residual(const Eigen::Vector3d y[3], const double a[3], const Eigen::Vector3d& L) {
    LambdaResidual res;
    res.z12 = L(0) * y[0] - L(1) * y[1];
    res.z13 = L(0) * y[0] - L(2) * y[2];
    res.z23 = L(1) * y[1] - L(2) * y[2];
    res.r = Eigen::Vector3d(res.z12.squaredNorm() - a[0], res.z13.squaredNorm() - a[1], res.z23.squaredNorm() - a[2]);
    res.norm2 = res.r.squaredNorm();
    return res;
}

// Refines L in place; returns the residual at the final L (its z_ij give the rotation).
inline LambdaResidual refine_lambda(const Eigen::Vector3d y[3], const double a[3], Eigen::Vector3d& L, int max_steps) {
    LambdaResidual cur = lambda_residual(y, a, L);
    for (int it = 0; it < max_steps && cur.norm2 > 0; ++it) {
        // J = 2 [ z12.y1  -z12.y2     0    ]   =: [ p  q  0 ]
        //       [ z13.y1     0    -z13.y3  ]      [ c  0  d ]
        //       [   0     z23.y2  -z23.y3  ]      [ 0  e  f ]
        const double p = 2 * cur.z12.dot(y[0]), q = -2 * cur.z12.dot(y[1]);
        const double c = 2 * cur.z13.dot(y[0]), d = -2 * cur.z13.dot(y[2]);
        const double e = 2 * cur.z23.dot(y[1]), f = -2 * cur.z23.dot(y[2]);
        const double det = -(p * d * e + q * c * f);
        if (det == 0) break;
        const Eigen::Vector3d& r = cur.r;
        // delta = J^{-1} r via the adjugate.
        const Eigen::Vector3d delta(-d * e * r(0) - q * f * r(1) + q * d * r(2),  //
                                    -c * f * r(0) + p * f * r(1) - p * d * r(2),  //
                                    c * e * r(0) - p * e * r(1) - q * c * r(2));
        const Eigen::Vector3d next = L - delta / det;
        const LambdaResidual res = lambda_residual(y, a, next);
        if (!(res.norm2 < cur.norm2)) break;
        L = next;
        cur = res;
    }
    return cur;
}

}  // namespace lambdatwist::detail
