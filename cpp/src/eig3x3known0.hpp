// Eigen-decomposition of a symmetric 3x3 matrix known to be singular (Alg. 2, "eig3x3known0").
//
// With one eigenvalue known to be 0, the other two are the roots of
//   sigma^2 - trace(M) sigma + (sum of principal 2x2 minors) = 0
// (Alg. 2 lines 11-12 as corrected in READING-NOTES). Eigenvectors come from cross products:
// the rows of (M - sigma I) span the plane orthogonal to sigma's eigenvector, so the largest of
// their three pairwise cross products is that eigenvector, whatever its components are (Alg. 2's
// GETEIGVECTOR divides by a cofactor that vanishes when the third component does). The
// larger-magnitude eigenvalue has the best separated eigenvector, so it is computed directly;
// the null vector likewise from M's rows, and the third eigenvector as their cross product.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace lambdatwist::detail {

struct Eig3x3Known0 {
    Eigen::Vector3d v_big;    // eigenvector of sigma_big, |sigma_big| >= |sigma_small|
    Eigen::Vector3d v_small;  // eigenvector of sigma_small
    Eigen::Vector3d v_null;   // eigenvector of the known zero eigenvalue
    double sigma_big;
    double sigma_small;
};

// Unit vector orthogonal to the rows r0, r1, r2 (assumed to span at most a plane): the
// longest of their pairwise cross products, normalised. Zero vector if all rows are parallel.
inline Eigen::Vector3d orthogonal_to_rows(const Eigen::Vector3d& r0, const Eigen::Vector3d& r1,
                                          const Eigen::Vector3d& r2) {
    const Eigen::Vector3d c01 = r0.cross(r1);
    const Eigen::Vector3d c02 = r0.cross(r2);
    const Eigen::Vector3d c12 = r1.cross(r2);
    const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
    if (n01 >= n02 && n01 >= n12) return n01 > 0 ? Eigen::Vector3d(c01 / std::sqrt(n01)) : c01;
    if (n02 >= n12) return c02 / std::sqrt(n02);
    return c12 / std::sqrt(n12);
}

inline Eig3x3Known0 eig3x3known0(const Eigen::Matrix3d& M) {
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
    e.v_big = orthogonal_to_rows(Eigen::Vector3d(m00 - s, m01, m02), Eigen::Vector3d(m01, m11 - s, m12),
                                 Eigen::Vector3d(m02, m12, m22 - s));
    e.v_null = orthogonal_to_rows(Eigen::Vector3d(m00, m01, m02), Eigen::Vector3d(m01, m11, m12),
                                  Eigen::Vector3d(m02, m12, m22));
    // Make the null vector exactly orthogonal to v_big before completing the basis.
    e.v_null -= e.v_null.dot(e.v_big) * e.v_big;
    const double nn = e.v_null.squaredNorm();
    if (nn > 0) e.v_null /= std::sqrt(nn);
    e.v_small = e.v_null.cross(e.v_big);
    return e;
}

}  // namespace lambdatwist::detail
