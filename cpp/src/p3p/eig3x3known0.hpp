// Eigen-decomposition of a symmetric 3x3 matrix known to be singular (Alg. 2, "eig3x3known0").
//
// With one eigenvalue known to be 0, the other two are the roots of
//   sigma^2 - trace(M) sigma + (sum of principal 2x2 minors) = 0
// (Alg. 2 lines 11-12 print p1 = m1 - m5 - m9 and a p0 with m9 for m1 m9: the coefficients are
// minus the trace and the sum of the principal minors). Eigenvectors come from cross products:
// the rows of (M - sigma I) span the plane orthogonal to sigma's eigenvector, so the largest of
// their three pairwise cross products is that eigenvector, whatever its components are (Alg. 2's
// GETEIGVECTOR divides by a cofactor that vanishes when the third component does). The
// larger-magnitude eigenvalue has the best separated eigenvector, so it is computed directly;
// the null vector likewise from M's rows, and the third eigenvector as their cross product.
#pragma once

#include <cmath>

#include "math/vec3.hpp"

namespace lambdatwist::detail {

struct Eig3x3Known0 {
    Vec3 v_big;    // unit eigenvector of sigma_big, |sigma_big| >= |sigma_small|
    Vec3 v_small;  // unit eigenvector of sigma_small
    Vec3 v_null;   // unit eigenvector of the known zero eigenvalue
    double sigma_big;
    double sigma_small;
};

// Unit vector orthogonal to the rows r0, r1, r2 (assumed to span at most a plane): the
// longest of their pairwise cross products, normalised. Zero if all rows are parallel.
inline Vec3 orthogonal_to_rows(const Vec3& r0, const Vec3& r1, const Vec3& r2) {
    const Vec3 c01 = cross(r0, r1), c02 = cross(r0, r2), c12 = cross(r1, r2);
    const double n01 = norm2(c01), n02 = norm2(c02), n12 = norm2(c12);
    Vec3 c = c12;
    double n = n12;
    if (n01 >= n02 && n01 >= n12) {
        c = c01, n = n01;
    } else if (n02 >= n12) {
        c = c02, n = n02;
    }
    return n > 0 ? c * (1 / std::sqrt(n)) : c;
}

// M symmetric; only its upper triangle is read.
inline Eig3x3Known0 eig3x3known0(const Mat3& M) {
    const double m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2);
    const double m11 = M(1, 1), m12 = M(1, 2), m22 = M(2, 2);
    const double trace = m00 + m11 + m22;
    const double minors = (m00 * m11 - m01 * m01) + (m00 * m22 - m02 * m02) + (m11 * m22 - m12 * m12);
    const double disc = trace * trace - 4.0 * minors;  // = (sigma_1 - sigma_2)^2 >= 0
    const double root = std::sqrt(disc > 0 ? disc : 0.0);

    Eig3x3Known0 e;
    // Stable pair: the larger one without cancellation, the smaller from the product.
    e.sigma_big = 0.5 * (trace >= 0 ? trace + root : trace - root);
    e.sigma_small = e.sigma_big != 0 ? minors / e.sigma_big : 0.0;

    const double s = e.sigma_big;
    e.v_big = orthogonal_to_rows({{m00 - s, m01, m02}}, {{m01, m11 - s, m12}}, {{m02, m12, m22 - s}});
    Vec3 null = orthogonal_to_rows({{m00, m01, m02}}, {{m01, m11, m12}}, {{m02, m12, m22}});
    // Make the null vector exactly orthogonal to v_big before completing the basis.
    null = null - e.v_big * dot(null, e.v_big);
    const double nn = norm2(null);
    e.v_null = nn > 0 ? null * (1 / std::sqrt(nn)) : null;
    e.v_small = cross(e.v_null, e.v_big);
    return e;
}

}  // namespace lambdatwist::detail
