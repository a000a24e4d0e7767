// Small steps of Lambda Twist, kept apart so that tests can check each one on its own.
#pragma once

#include <cmath>

#include "math/vec3.hpp"

namespace lambdatwist::detail {

// Eqs. (5)-(6): D1 = a23 M12 - a12 M23, D2 = a23 M13 - a13 M23, a = (a12, a13, a23),
// b = (b12, b13, b23).
// T: double, or F2 for two problems (lanes.hpp).
template <class T>
LAMBDATWIST_INLINE void conic_matrices(const T a[3], const T b[3], M3<T>& D1, M3<T>& D2) {
    const T a12 = a[0], a13 = a[1], a23 = a[2], b12 = b[0], b13 = b[1], b23 = b[2];
    const T z{};
    D1 = {{{a23, -a23 * b12, z}, {-a23 * b12, a23 - a12, a12 * b23}, {z, a12 * b23, -a12}}};
    D2 = {{{a23, z, -a23 * b13}, {z, -a13, a13 * b23}, {-a23 * b13, a13 * b23, a23 - a13}}};
}

// det(D1 + gamma D2) = -a23 (c[3] gamma^3 + c[2] gamma^2 + c[1] gamma + c[0]): Eq. (10) with
// its c1/c2 swap corrected, expanded symbolically and divided by the common factor -a23.
// s_ij = 1 - b_ij^2.
template <class T>
LAMBDATWIST_INLINE void cubic_coefficients(const T a[3], const T b[3], T c[4]) {
    const T a12 = a[0], a13 = a[1], a23 = a[2], b12 = b[0], b13 = b[1], b23 = b[2];
    const T s12 = 1 - b12 * b12, s13 = 1 - b13 * b13, s23 = 1 - b23 * b23;
    const T t123 = 2 - 2 * b12 * b13 * b23;
    c[3] = a13 * (a23 * s13 - a13 * s23);
    c[2] = a12 * (a23 * s13 - 2 * a13 * s23) + a13 * (a23 * t123 - a13 * s23) - a23 * a23 * s13;
    c[1] = a12 * (a23 * t123 - a12 * s23 - 2 * a13 * s23) + a23 * (a13 * s12 - a23 * s12);
    c[0] = a12 * (a23 * s12 - a12 * s23);
}

// Real roots of A t^2 + 2 B t + C = 0 (A != 0 expected; a root at infinity comes back as
// +-inf). Returns the number of roots (0, 1 or 2).
// A discriminant B^2 - AC below zero by no more than 1e-12 of its terms is rounding, not a
// complex pair: the true roots are real, double or two close ones as far apart as
// 2 sqrt|disc| / A at most. Both -B/A +- sqrt|disc| / A are returned, so that Newton on Eq. (4)
// can reach both of two close solutions; where they are one (a double root), the solver keeps
// it once (its duplicate check). An exactly zero discriminant gives one root.
// A looseness num / den (in [0, 1]) divides that 1e-12 when A, B, C carry more than rounding:
// the solver passes it from the conditioning of the plane they come from (p3p.cpp), as a
// fraction so that no division waits on it. The roots of a pair that is truly complex are no
// solutions: Newton on Eq. (4) then does not converge from them, and the solver drops them; so a
// looser bound costs time, never a wrong pose.
// A discriminant below -1e-4 of its terms is a complex pair whatever the looseness: the looseness
// would have to be below 1e-8 to keep it. Tested first, so that the solver works the looseness
// out only for a discriminant near zero (p3p.cpp), not for every plane whose roots are complex.
inline constexpr double kStronglyComplex = 1e-4;
template <class T>
LAMBDATWIST_INLINE auto strongly_complex(T disc, T terms) {
    return disc < -kStronglyComplex * terms;
}
// Whether real_quadratic_roots reads its looseness for these A, B, C: a negative discriminant
// that is not strongly complex (so the caller can work the looseness out only then).
LAMBDATWIST_INLINE bool reads_looseness(double A, double B, double C) {
    const double disc = B * B - A * C;
    return disc < 0 && !strongly_complex(disc, B * B + std::fabs(A * C));
}
inline int real_quadratic_roots(double A, double B, double C, double roots[2], double loose_num = 1,
                                double loose_den = 1) {
    double disc = B * B - A * C;
    if (disc < 0) {
        const double terms = B * B + std::fabs(A * C);
        if (strongly_complex(disc, terms) || disc * loose_num < -1e-12 * terms * loose_den) return 0;
        const double t = -B / A, h = std::sqrt(-disc) / A;
        roots[0] = t - h;
        roots[1] = t + h;
        return 2;
    }
    if (disc == 0) {
        roots[0] = -B / A;
        return 1;
    }
    // No cancellation: q has the sign of -B, and the second root comes from the product C/A.
    const double q = -(B + std::copysign(std::sqrt(disc), B));
    roots[0] = q / A;
    roots[1] = C / q;
    return 2;
}

}  // namespace lambdatwist::detail

namespace lambdatwist::detail {

// The two planes of a rank-2 symmetric M with one positive and one negative eigenvalue, without
// its eigen-decomposition: such an M is (g h^T + h g^T)/2 for the plane normals g, h, its
// adjugate is -(g x h)(g x h)^T / 4, and with p = +-(g x h)/2 read off a column of the adjugate,
// M + [p]x = h g^T has rank one: its largest row is a multiple of g, the largest entry's column
// a multiple of h. Returns 2 (two planes), 1 (a double plane: M of rank one) or 0 (the planes
// are a complex pair: M semi-definite, no real solution).
inline int split_degenerate_conic(const Mat3& M, Vec3 normals[2]) {
    const double m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2), m11 = M(1, 1), m12 = M(1, 2), m22 = M(2, 2);
    const double B00 = m11 * m22 - m12 * m12, B11 = m00 * m22 - m02 * m02, B22 = m00 * m11 - m01 * m01;
    const double trace = m00 + m11 + m22;
    const double minors = B00 + B11 + B22;  // product of the two non-zero eigenvalues
    if (minors > 1e-12 * trace * trace) return 0;
    // The most negative diagonal entry of adj(M) gives the best-scaled column.
    const int i = index_of_max3(-B00, -B11, -B22);  // the smallest B_ii (negation is exact)
    const double Bd[3] = {B00, B11, B22};
    const double Bii = Bd[i];
    Vec3 p = {{0, 0, 0}};
    // -Bii is |g x h|^2 / 4: at rounding level (relative to trace^2) the planes coincide.
    const bool rank_one = !(-Bii > 1e-15 * trace * trace);
    if (!rank_one) {
        const double f = 1 / std::sqrt(-Bii);
        const double B01 = m02 * m12 - m01 * m22, B02 = m01 * m12 - m02 * m11, B12 = m01 * m02 - m00 * m12;
        const Vec3 cols[3] = {{{B00, B01, B02}}, {{B01, B11, B12}}, {{B02, B12, B22}}};
        p = cols[i] * f;
    }
    // C = M + [p]x (rows).
    const Vec3 rows[3] = {
        {{m00, m01 - p[2], m02 + p[1]}}, {{m01 + p[2], m11, m12 - p[0]}}, {{m02 - p[1], m12 + p[0], m22}}};
    const double n0 = norm2(rows[0]), n1 = norm2(rows[1]), n2 = norm2(rows[2]);
    const int r = index_of_max3(n0, n1, n2);
    const Vec3& g = rows[r];
    normals[0] = g;
    if (rank_one) return 1;
    const double a0 = std::fabs(g[0]), a1 = std::fabs(g[1]), a2 = std::fabs(g[2]);
    const int c = index_of_max3(a0, a1, a2);
    normals[1] = {{rows[0][c], rows[1][c], rows[2][c]}};
    return 2;
}

}  // namespace lambdatwist::detail
