// Newton refinement of Lambda on Eq. (4) (Sect. 3.8): three equations, three unknowns,
//   r_ij(Lambda) = |lambda_i y_i - lambda_j y_j|^2 - a_ij,   ij in {12, 13, 23}.
// The residual is evaluated in this vector form rather than as
// lambda_i^2 + lambda_j^2 - 2 b_ij lambda_i lambda_j: for nearly parallel bearings (b_ij ~ 1)
// the scalar form cancels catastrophically, the vector one does not.
// A step is kept only if it lowers the residual of the current iterate.
#pragma once

#include <cmath>

#include "math/choice3.hpp"
#include "math/vec3.hpp"
#include "p3p/p3p_steps.hpp"

namespace lambdatwist::detail {

template <class T>
struct LambdaResidualT {
    V3<T> z[3];  // lambda_i y_i - lambda_j y_j for ij = 12, 13, 23
    T r[3];
    // sum_ij (r_ij / a_ij)^2: each equation relative to its own a_ij. With absolute residuals a
    // short edge beside two long ones (two near points and a far one) is judged at the long
    // ones' rounding (eps a_long), and Newton stops, or rejects its own step, while the short
    // edge's lambdas are still off by 1e-8 (extreme-depth data).
    T norm2;
};
using LambdaResidual = LambdaResidualT<double>;

// Converged: norm2 at most (3e-14)^2, i.e. 3e-14 of a_ij per equation (for equal edges, about
// 1e-14 sum_ij a_ij in absolute residuals).
inline constexpr double kConvergedNorm2 = 9e-28;
// A refined root is a solution of Eq. (4) only if norm2 is at most (3e-5)^2.
inline constexpr double kSolutionNorm2 = 9e-10;
// The slow path is for roots that Newton brought near a solution but not onto it (1e-2 of a_ij
// per equation, norm2 1e-4): farther, the start was no solution's (the mean of a complex pair
// taken for a close real one, p3p.cpp's looseness), and 40 double-double steps and a fold
// split would only cost time, most of all on narrow-far data (docs/benchmarks.md, "P3P solver:
// hard geometry").
inline constexpr double kSlowPathNorm2 = 1e-4;

// ia = (1/a12, 1/a13, 1/a23).
template <class T>
LAMBDATWIST_INLINE LambdaResidualT<T> lambda_residual(const V3<T> y[3], const T a[3], const T ia[3], const V3<T>& L) {
    LambdaResidualT<T> res;
    const V3<T> p0 = y[0] * L[0], p1 = y[1] * L[1], p2 = y[2] * L[2];
    res.z[0] = p0 - p1;
    res.z[1] = p0 - p2;
    res.z[2] = p1 - p2;
    for (int k = 0; k < 3; ++k) res.r[k] = norm2(res.z[k]) - a[k];
    const T w0 = res.r[0] * ia[0], w1 = res.r[1] * ia[1], w2 = res.r[2] * ia[2];
    res.norm2 = w0 * w0 + w1 * w1 + w2 * w2;
    return res;
}

// The residual in double-double arithmetic (Dekker's error-free products and Knuth's two-sum,
// no fused multiply-add, so still identical on every platform): exact to ~1e-30 relative of
// its terms. For near-degenerate data cond(J) reaches 1e8, and a residual rounded to double
// (~1e-16 of a_ij) then limits lambda to ~1e-8: the accurate residual lets Newton go on to the
// data's own precision. Only the slow path below uses it.
struct DoubleDouble {
    double hi, lo;
};
LAMBDATWIST_INLINE DoubleDouble two_sum(double a, double b) {
    const double s = a + b, bb = s - a;
    return {s, (a - (s - bb)) + (b - bb)};
}
LAMBDATWIST_INLINE void veltkamp_split(double a, double& hi, double& lo) {
    const double c = 134217729.0 * a;  // 2^27 + 1
    hi = c - (c - a);
    lo = a - hi;
}
LAMBDATWIST_INLINE DoubleDouble two_prod(double a, double b) {
    const double p = a * b;
    double ah, al, bh, bl;
    veltkamp_split(a, ah, al);
    veltkamp_split(b, bh, bl);
    return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}
LAMBDATWIST_INLINE DoubleDouble dd_add(DoubleDouble a, DoubleDouble b) {
    const DoubleDouble s = two_sum(a.hi, b.hi);
    return two_sum(s.hi, s.lo + a.lo + b.lo);
}
LAMBDATWIST_INLINE DoubleDouble dd_square(DoubleDouble a) {
    const DoubleDouble p = two_prod(a.hi, a.hi);
    return two_sum(p.hi, p.lo + 2 * a.hi * a.lo);
}
// |x_i - x_j|^2 in double-double, from the original (rounded) coordinates.
LAMBDATWIST_INLINE DoubleDouble dd_distance2(const Vec3& xi, const Vec3& xj) {
    DoubleDouble s = {0, 0};
    for (int c = 0; c < 3; ++c) s = dd_add(s, dd_square(two_sum(xi[c], -xj[c])));
    return s;
}
// p[i][c] = l_i y_i[c] exactly (two_prod).
LAMBDATWIST_INLINE void dd_points(const Vec3 y[3], const Vec3& l, DoubleDouble p[3][3]) {
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) p[i][c] = two_prod(l[i], y[i][c]);
}
// r_ij = |l_i y_i - l_j y_j|^2 - a_ij from pi = l_i y_i and pj = l_j y_j (dd_points), rounded
// once at the end.
LAMBDATWIST_INLINE double dd_residual(const DoubleDouble pi[3], const DoubleDouble pj[3], DoubleDouble a) {
    DoubleDouble s = {-a.hi, -a.lo};
    for (int c = 0; c < 3; ++c) s = dd_add(s, dd_square(dd_add(pi[c], {-pj[c].hi, -pj[c].lo})));
    return s.hi + s.lo;
}

// The Newton step for the current iterate: delta = J^{-1} r, with
//   J = 2 [ l1 - b12 l2   l2 - b12 l1       0       ]   =: [ p  q  0 ]
//         [ l1 - b13 l3       0        l3 - b13 l1  ]      [ c  0  d ]
//         [      0        l2 - b23 l3  l3 - b23 l2  ]      [ 0  e  f ]
// (z_ij . y_i = l_i - b_ij l_j for unit bearings; J only steers, r decides). Returns
// det(J) != 0 (false: J singular, delta meaningless); per lane for T = F2.
// The two terms of det J = pde + qcf, kept from the last step taken: |det| relative to them
// (near 0 when they cancel) says how nearly singular J is. Computed once, after the loop.
template <class T>
struct JacobianTerms {
    T pde, qcf;
};
// |det J| / (|pde| + |qcf|) > 1e-5, without the division (false for 0/0 and NaN, as the
// quotient's comparison would be).
template <class T>
LAMBDATWIST_INLINE auto well_conditioned(const JacobianTerms<T>& j) {
    return fabs(j.pde + j.qcf) > 1e-5 * (fabs(j.pde) + fabs(j.qcf));
}

template <class T>
LAMBDATWIST_INLINE auto solve_jacobian(T p, T q, T c, T d, T e, T f, const T r[3], V3<T>& delta,
                                       JacobianTerms<T>* terms) {
    const T pde = p * d * e, qcf = q * c * f;
    const T det = pde + qcf;
    if (terms) *terms = {pde, qcf};
    const T inv = 1 / det;  // J^{-1} = adj(J) / det(J), signs folded in
    delta = {{(d * e * r[0] + q * f * r[1] - q * d * r[2]) * inv, (c * f * r[0] - p * f * r[1] + p * d * r[2]) * inv,
              (-c * e * r[0] + p * e * r[1] + q * c * r[2]) * inv}};
    return det != 0;
}

// J's six entries p, q, c, d, e, f (above) from the b_ij: cheap, and accurate enough to steer
// while J is well conditioned.
template <class T>
struct JacobianB {
    T p, q, c, d, e, f;
};
template <class T>
LAMBDATWIST_INLINE JacobianB<T> jacobian_b(const T b[3], const V3<T>& L) {
    return {2 * (L[0] - b[0] * L[1]), 2 * (L[1] - b[0] * L[0]), 2 * (L[0] - b[1] * L[2]),
            2 * (L[2] - b[1] * L[0]), 2 * (L[1] - b[2] * L[2]), 2 * (L[2] - b[2] * L[1])};
}

// The terms of det J at L, as solve_jacobian forms them.
template <class T>
LAMBDATWIST_INLINE JacobianTerms<T> jacobian_terms(const T b[3], const V3<T>& L) {
    const JacobianB<T> j = jacobian_b(b, L);
    return {j.p * j.d * j.e, j.q * j.c * j.f};
}

template <class T>
LAMBDATWIST_INLINE auto newton_step(const T b[3], const V3<T>& L, const T r[3], V3<T>& delta,
                                    JacobianTerms<T>* terms = nullptr) {
    const JacobianB<T> j = jacobian_b(b, L);
    return solve_jacobian<T>(j.p, j.q, j.c, j.d, j.e, j.f, r, delta, terms);
}

// J from the z_ij (2 z_ij . y_i, -2 z_ij . y_j): l_i - b_ij l_j cancels for nearly parallel
// bearings, the dot products of the difference vectors do not. Rows r12, r13, r23.
LAMBDATWIST_INLINE void accurate_jacobian(const Vec3 y[3], const Vec3& L, Vec3 J[3]) {
    const Vec3 p0 = y[0] * L[0], p1 = y[1] * L[1], p2 = y[2] * L[2];
    const Vec3 z12 = p0 - p1, z13 = p0 - p2, z23 = p1 - p2;
    J[0] = {{2 * dot(z12, y[0]), -2 * dot(z12, y[1]), 0}};
    J[1] = {{2 * dot(z13, y[0]), 0, -2 * dot(z13, y[2])}};
    J[2] = {{0, 2 * dot(z23, y[1]), -2 * dot(z23, y[2])}};
}
LAMBDATWIST_INLINE bool newton_step_accurate(const Vec3 y[3], const Vec3& L, const double r[3], Vec3& delta,
                                             JacobianTerms<double>* terms = nullptr) {
    Vec3 J[3];
    accurate_jacobian(y, L, J);
    return solve_jacobian<double>(J[0][0], J[0][1], J[1][0], J[1][2], J[2][1], J[2][2], r, delta, terms);
}

// The unit vector most nearly orthogonal to v[0], v[1], v[2] (rows of a nearly singular 3x3):
// the longest of their pairwise cross products, normalised.
LAMBDATWIST_INLINE Vec3 null_direction(const Vec3 v[3]) {
    const Vec3 c[3] = {cross(v[0], v[1]), cross(v[0], v[2]), cross(v[1], v[2])};
    const int k = index_of_max3(norm2(c[0]), norm2(c[1]), norm2(c[2]));
    const double n = norm2(c[k]);
    return n > 0 ? c[k] * (1 / std::sqrt(n)) : c[k];
}

// The slow path of refine_lambda, kept out of line: it is rare, and inlined it would only
// crowd the hot path.
//
// First Newton with backtracking on the double-double residual. Where that stalls, or ends at
// a J that is nearly singular, L sits at a fold of Eq. (4): two solutions about to merge (the
// mirror pair of a nearly collinear triangle, or of a near and a far point), J singular between
// them, and Newton's accuracy there only sqrt(eps). Eq. (4) is quadratic, so along any
// direction v it is exactly f(L + s v) = f(L) + s J v + s^2 Q(v), Q_ij(v) = |v_i y_i - v_j y_j|^2.
// With v J's null direction and u its left one, u . f(L + s v) = 0 is a quadratic in s whose two
// roots put a start beside each solution of the pair; Newton from there converges to it. Of
// the two, L becomes the one nearer the candidate root it started from (the other member of
// the pair comes from the plane's other root). This is what keeps the candidate roots of
// near-degenerate and extreme-depth data that Newton alone would lose or leave at 1e-6.
//
// The double-double residual r_ij is exact to ~1e-30; what limits it is L itself, a double:
// rounding lambda_i and lambda_j moves r_ij by about 2 eps |z_ij| (lambda_i + lambda_j). So each
// equation is measured against that floor, r_ij / (|e_ij| (lambda_i + lambda_j)), and L counts
// as converged within 4e-15 (~20 eps) of it. (An absolute bound, 1e-14 sum_ij a_ij, would pass
// a short edge beside two long ones with r_12 at 1 % of a_12: extreme-depth data.)
inline constexpr double kFloorConverged = 4e-15;
#if defined(__GNUC__) || defined(__clang__)
__attribute__((noinline))
#endif
inline void
refine_lambda_slow(const Vec3 y[3], const Vec3 x[3], const double a[3], const double ia[3], Vec3& L,
                   LambdaResidual& cur) {
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    DoubleDouble add[3];
    double len[3];
    for (int k = 0; k < 3; ++k) add[k] = dd_distance2(x[pairs[k][0]], x[pairs[k][1]]), len[k] = std::sqrt(a[k]);
    const double converged = kFloorConverged;
    auto accurate = [&](const Vec3& l, double r[3]) {
        DoubleDouble p[3][3];
        dd_points(y, l, p);
        double n2 = 0;
        for (int k = 0; k < 3; ++k) {
            const int i = pairs[k][0], j = pairs[k][1];
            r[k] = dd_residual(p[i], p[j], add[k]);
            const double w = r[k] / (len[k] * (l[i] + l[j]));
            n2 += w * w;
        }
        return n2;
    };
    // Newton with backtracking from l; returns the final squared residual, r at the final l.
    auto polish = [&](Vec3& l, double r[3]) {
        double n2 = accurate(l, r);
        Vec3 delta;
        for (int it = 0; it < 40 && n2 > 0; ++it) {
            if (!newton_step_accurate(y, l, r, delta)) break;
            // Full steps while they help; halved ones only while far from converged (an
            // ill-conditioned J near a double root overshoots).
            const int halvings = n2 > converged * converged ? 6 : 1;
            bool improved = false;
            // Moves l to `next` if its residual is lower.
            const auto try_step = [&](const Vec3& next) {
                double rn[3];
                const double nn = accurate(next, rn);
                if (!(nn < n2)) return false;
                l = next;
                n2 = nn;
                for (int k = 0; k < 3; ++k) r[k] = rn[k];
                return improved = true;
            };
            const Vec3 full = delta;
            for (int h = 0; h < halvings && !improved; ++h) {
                try_step(l - delta);
                delta = delta * 0.5;
            }
            if (!improved && halvings == 1) {
                // At rounding level a step can trade one equation's rounding for another's: with a
                // far point, the step that fixes the near lambdas (the far pairs' difference) rounds
                // the near pair's residual up, and the ulp of lambda_far moves both far residuals.
                // One more Newton step from there, both kept if together they help.
                const Vec3 next = l - full;
                double rn[3];
                accurate(next, rn);
                Vec3 d2;
                if (newton_step_accurate(y, next, rn, d2) && try_step(next - d2))
                    delta = d2 * 0.5;  // the step test below reads delta halved once
            }
            if (!improved) break;
            const double step = std::fabs(delta[0]) + std::fabs(delta[1]) + std::fabs(delta[2]);  // halved once
            if (step <= 1e-16 * (l[0] + l[1] + l[2])) break;  // below rounding of L itself
        }
        return n2;
    };
    const Vec3 start = L;
    double r[3];
    const double n2 = polish(L, r);
    Vec3 J[3];
    accurate_jacobian(y, L, J);
    const JacobianTerms<double> terms = {J[0][0] * J[1][2] * J[2][1], J[0][1] * J[1][0] * J[2][2]};  // pde, qcf
    if (!(n2 > converged * converged) && well_conditioned(terms)) {
        cur = lambda_residual(y, a, ia, L);  // the z_ij at the final L, for the rotation
        return;
    }
    // The fold: u . (f + s J v + s^2 Q(v)) = 0.
    const Vec3 columns[3] = {
        {{J[0][0], J[1][0], J[2][0]}}, {{J[0][1], J[1][1], J[2][1]}}, {{J[0][2], J[1][2], J[2][2]}}};
    const Vec3 v = null_direction(J), u = null_direction(columns);
    const Vec3 yv0 = y[0] * v[0], yv1 = y[1] * v[1], yv2 = y[2] * v[2];
    const Vec3 Q = {{norm2(yv0 - yv1), norm2(yv0 - yv2), norm2(yv1 - yv2)}};
    const Vec3 Jv = {{dot(J[0], v), dot(J[1], v), dot(J[2], v)}};
    const Vec3 f = {{r[0], r[1], r[2]}};
    double s[2];
    const int ns = real_quadratic_roots(dot(u, Q), 0.5 * dot(u, Jv), dot(u, f), s);
    double nearest = 0;
    bool found = false;
    Vec3 best = L;
    for (int m = 0; m < ns; ++m) {
        Vec3 l = L + v * s[m];
        double rl[3];
        if (!(polish(l, rl) <= converged * converged)) continue;  // NaN too (v = 0 and s = inf)
        const double d = norm2(l - start);
        if (!found || d < nearest) best = l, nearest = d, found = true;
    }
    L = best;
    cur = lambda_residual(y, a, ia, L);
}

// A far point beside near ones (depths spanning 1e3 or more): then the far pairs' equations
// (a_ij ~ lambda_far^2) are known in double only to an ulp of a_ij, and their difference, which
// fixes the near lambdas along the far bearing, to ~ulp / lambda_far; with the near pair's
// equation that can leave the near lambdas 1e-8 off at a residual of rounding level (norm2 ~
// 1e-31: converged for the test below), so the pose 1e-6 rad off (most of extreme-depth's
// failures without this test). The slow path's double-double residual resolves it. Tested once
// per problem on the edges: depths spanning 1e3 make the longest edge at least ~500 times the
// shortest (lambda_far - lambda_near against at most 2 lambda_near), so a_max > 2.5e5 a_min
// covers them (and, rarely, a pair of close points among far ones, which then pays the slow path
// too). Generic data practically never takes it, narrow-far and extreme-depth data nearly always
// (the counts: docs/benchmarks.md, "P3P solver: hard geometry").
inline constexpr double kWideEdgeSpread2 = 2.5e5;
template <class T>
LAMBDATWIST_INLINE auto wide_spread(T amax, T amin) {
    return amax > kWideEdgeSpread2 * amin;
}

// No Newton step where the root is already at rounding level: norm2 at most 1e-28 (1e-14 of
// a_ij per equation) with J well conditioned (|det J| above 1e-2 of its terms) and no far point.
// On generic data most candidates qualify, and a Newton step would move their Lambda by
// rounding noise only: skipping it makes p3p() faster and changes no dataset's failures.
// Skipping it for more candidates (|det J| down to 1e-5 of its terms, or norm2 up to 9e-28)
// loses near-degenerate poses (docs/benchmarks.md, "P3P solver: speed").
inline constexpr double kSkipNorm2 = 1e-28;
template <class T>
LAMBDATWIST_INLINE auto skip_newton(const LambdaResidualT<T>& cur, const JacobianTerms<T>& j) {
    return (cur.norm2 <= kSkipNorm2) & (fabs(j.pde + j.qcf) > 1e-2 * (fabs(j.pde) + fabs(j.qcf)));
}

// Refines L in place and leaves in `cur` the residual at the final L (its z_ij give the
// rotation). b = (b12, b13, b23), ia = (1/a12, 1/a13, 1/a23).
//
// The common case: full Newton steps, at most `max_steps`, each kept only if it lowers the
// residual of the current iterate, stopping once a step is below 1e-10 relative (Newton
// converges quadratically, so the next would be below rounding).
// Near-degenerate data (two solutions about to merge, J nearly singular) converge slowly and
// overshoot: if the residual is then still above rounding level, Newton goes on with
// backtracking on the double-double residual, and from the fold of the pair if it stalls
// (refine_lambda_slow); so does a well-converged but ill-conditioned J (|det J| below 1e-5 of
// its terms), where the double residual's rounding limits lambda.
//
// Written once for T = double and per lane (candidate_lanes.hpp): each lane stops where its own
// iteration does, and keeps its value from then on. Returns, for the `present` lanes, where the
// slow path is to run.
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE Mk refine_newton(const V3<T> y[3], const T a[3], const T ia[3], const T b[3], Mk wide, int max_steps,
                                    Mk present, V3<T>& L, LambdaResidualT<T>& cur) {
    cur = lambda_residual(y, a, ia, L);
    if (max_steps <= 0) return Mk{};
    JacobianTerms<T> terms = {broadcast<T>(1.0), T{}};  // conditioning 1 until a step is taken
    Mk active = present & (cur.norm2 > 0) & lnot(skip_newton(cur, jacobian_terms(b, L)) & lnot(wide));
    // With no lane stepping, the test at the end reduces to this: the terms are still {1, 0} (well
    // conditioned), and a lane that skipped Newton has norm2 <= kSkipNorm2 <= kConvergedNorm2.
    static_assert(kSkipNorm2 <= kConvergedNorm2);
    if (!any(active)) return present & wide & (cur.norm2 <= kSlowPathNorm2);
    for (int it = 0; it < max_steps && any(active); ++it) {
        V3<T> delta;
        JacobianTerms<T> step_terms;
        const Mk invertible = newton_step(b, L, cur.r, delta, &step_terms);
        const V3<T> next = L - delta;
        const LambdaResidualT<T> res = lambda_residual(y, a, ia, next);
        const Mk accept = active & invertible & (res.norm2 < cur.norm2);
        if (all(accept)) {  // the common case: no blends
            terms = step_terms;
            L = next;
            cur = res;
        } else {
            // A step's terms are kept even where it is not taken (a singular J's among them).
            terms = {select(active, step_terms.pde, terms.pde), select(active, step_terms.qcf, terms.qcf)};
            L = select(accept, next, L);
            for (int k = 0; k < 3; ++k) {
                cur.z[k] = select(accept, res.z[k], cur.z[k]);
                cur.r[k] = select(accept, res.r[k], cur.r[k]);
            }
            cur.norm2 = select(accept, res.norm2, cur.norm2);
        }
        active = accept;
        const T step = fabs(delta[0]) + fabs(delta[1]) + fabs(delta[2]);
        active &= lnot(step <= 1e-10 * (L[0] + L[1] + L[2])) & (cur.norm2 > 0);
    }
    // cur is the residual of the final L in every lane (computed where that L was), so it is
    // not recomputed.
    return present & ((cur.norm2 > kConvergedNorm2) | lnot(well_conditioned(terms)) | wide) &
           (cur.norm2 <= kSlowPathNorm2);
}
LAMBDATWIST_INLINE void refine_lambda(const Vec3 y[3], const Vec3 x[3], const double a[3], const double ia[3],
                                      const double b[3], Vec3& L, int max_steps, bool wide, LambdaResidual& cur) {
    if (refine_newton(y, a, ia, b, wide, max_steps, true, L, cur)) refine_lambda_slow(y, x, a, ia, L, cur);
}

}  // namespace lambdatwist::detail
