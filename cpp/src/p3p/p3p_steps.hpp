// Small steps of Lambda Twist, kept apart so that tests can check each one on its own.
#pragma once

#include <cmath>

#include "math/choice3.hpp"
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
// +-inf).
// A discriminant B^2 - AC below zero by no more than 1e-12 of its terms is rounding, not a
// complex pair: the true roots are real, double or two close ones as far apart as
// 2 sqrt|disc| / A at most. Both -B/A +- sqrt|disc| / A are returned, so that Newton on Eq. (4)
// can reach both of two close solutions; where they are one (a double root), the solver keeps
// it once (its duplicate check). An exactly zero discriminant gives one root.
// A looseness num / den (in [0, 1]) divides that 1e-12 when A, B, C carry more than rounding:
// the solver passes it from the conditioning of the plane they come from (looseness,
// solve_steps.hpp), as a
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
// B^2 - AC and its terms' size B^2 + |AC|, which every test on it is relative to.
template <class T>
struct Discriminant {
    T disc, terms;
};
template <class T>
LAMBDATWIST_INLINE Discriminant<T> discriminant(T A, T B, T C) {
    return {B * B - A * C, B * B + fabs(A * C)};
}
// Whether quadratic_roots reads its looseness: a negative discriminant that is not strongly
// complex (so the caller can work the looseness out only then).
LAMBDATWIST_INLINE bool reads_looseness(const Discriminant<double>& d) {
    return d.disc < 0 && !strongly_complex(d.disc, d.terms);
}
// The roots for T = double or per lane, d = discriminant(A, B, C): roots[0] where has[0],
// roots[1] where has[1] (the second of two; absent for a double root); `active` lanes only. The
// stable form (q has the sign of -B, the second root from the product C/A) where the
// discriminant is positive, and -B/A +- sqrt|disc| / A for a near-zero one, computed only where a
// lane needs it.
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE void quadratic_roots(T A, T B, T C, const Discriminant<T>& d, T loose_num, T loose_den, Mk active,
                                        T roots[2], Mk has[2]) {
    const T disc = d.disc;
    const Mk negative = disc < 0, zero = disc == 0;
    // Computed for every sign: a test of `negative` first would be a branch on the data.
    const Mk none = negative & (strongly_complex(disc, d.terms) | (disc * loose_num < -1e-12 * d.terms * loose_den));
    has[0] = active & lnot(none);
    has[1] = has[0] & lnot(zero);
    if (!any(has[0])) {
        roots[0] = roots[1] = T{};
        return;
    }
    const T q = -(B + copysign(sqrt(disc), B));
    roots[0] = q / A, roots[1] = C / q;
    if (any(has[0] & (negative | zero))) {  // rare
        const T t = -B / A, h = sqrt(-disc) / A;
        roots[0] = select(negative, t - h, select(zero, t, roots[0]));
        roots[1] = select(negative, t + h, roots[1]);
    }
}
// The scalar form for tests: the number of roots (0, 1 or 2), written to roots[0 .. n).
inline int real_quadratic_roots(double A, double B, double C, double roots[2], double loose_num = 1,
                                double loose_den = 1) {
    bool has[2];
    quadratic_roots(A, B, C, discriminant(A, B, C), loose_num, loose_den, true, roots, has);
    return has[0] + has[1];
}

}  // namespace lambdatwist::detail

namespace lambdatwist::detail {

// The two planes of a rank-2 symmetric M with one positive and one negative eigenvalue, without
// its eigen-decomposition: such an M is (g h^T + h g^T)/2 for the plane normals g, h, its
// adjugate is -(g x h)(g x h)^T / 4, and with p = +-(g x h)/2 read off a column of the adjugate,
// M + [p]x = h g^T has rank one: its largest row is a multiple of g, the largest entry's column
// a multiple of h. Per lane (T = double, or a lane type): no_planes where the planes are a
// complex pair (M semi-definite, no real solution), else two_planes, or neither for a double
// plane (M of rank one: normals[0] alone).
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE void split_conic(const M3<T>& M, V3<T> normals[2], Mk& two_planes, Mk& no_planes) {
    const T m00 = M(0, 0), m01 = M(0, 1), m02 = M(0, 2), m11 = M(1, 1), m12 = M(1, 2), m22 = M(2, 2);
    const T B00 = m11 * m22 - m12 * m12, B11 = m00 * m22 - m02 * m02, B22 = m00 * m11 - m01 * m01;
    const T trace = m00 + m11 + m22;
    const T minors = B00 + B11 + B22;  // product of the two non-zero eigenvalues
    no_planes = minors > 1e-12 * trace * trace;
    two_planes = Mk{};
    if (all(no_planes)) {
        normals[0] = normals[1] = {{T{}, T{}, T{}}};
        return;
    }
    // The most negative diagonal entry of adj(M) gives the best-scaled column.
    const ChoiceOf<T> i = choice_of_max3(-B00, -B11, -B22);  // the smallest B_ii (negation is exact)
    const T Bd[3] = {B00, B11, B22};
    const T Bii = element(i, Bd);
    // -Bii is |g x h|^2 / 4: at rounding level (relative to trace^2) the planes coincide.
    const Mk rank_one = lnot(-Bii > 1e-15 * trace * trace);
    V3<T> p = {{T{}, T{}, T{}}};
    if (!all(rank_one)) {
        const T f = 1 / sqrt(-Bii);
        const T B01 = m02 * m12 - m01 * m22, B02 = m01 * m12 - m02 * m11, B12 = m01 * m02 - m00 * m12;
        const V3<T> cols[3] = {{{B00, B01, B02}}, {{B01, B11, B12}}, {{B02, B12, B22}}};
        p = select(rank_one, p, element(i, cols) * f);
    }
    // C = M + [p]x (rows).
    const V3<T> rows[3] = {
        {{m00, m01 - p[2], m02 + p[1]}}, {{m01 + p[2], m11, m12 - p[0]}}, {{m02 - p[1], m12 + p[0], m22}}};
    const T n0 = norm2(rows[0]), n1 = norm2(rows[1]), n2 = norm2(rows[2]);
    const V3<T> g = element(choice_of_max3(n0, n1, n2), rows);
    normals[0] = normals[1] = g;
    two_planes = lnot(no_planes | rank_one);
    if (!any(two_planes)) return;
    const ChoiceOf<T> c = choice_of_max3(fabs(g[0]), fabs(g[1]), fabs(g[2]));
    normals[1] = {{element(c, rows[0].v), element(c, rows[1].v), element(c, rows[2].v)}};
}
// The scalar form for tests: 2 (two planes), 1 (a double plane) or 0 (a complex pair).
inline int split_degenerate_conic(const Mat3& M, Vec3 normals[2]) {
    bool two_planes, no_planes;
    split_conic(M, normals, two_planes, no_planes);
    return no_planes ? 0 : (two_planes ? 2 : 1);
}

}  // namespace lambdatwist::detail
