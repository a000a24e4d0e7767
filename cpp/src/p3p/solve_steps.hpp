// The steps of a solve, each written once for the scalar solver (T = double, p3p.cpp) and for
// the lanes of the batch solver (T = F2 or F4, p3p_batch.cpp). A step takes its choices with
// select3 and is_first / is_second / is_third (choice3.hpp) and its per-lane branches as masks:
// in scalar code they are indices and bools, in lane code selects, with the same operations in
// the same order, so both solvers return the same poses bit for bit. Where the scalar solver
// can skip work (an early continue, a lazily computed value) its caller does so around a step,
// never inside it.
#pragma once

#include <cfloat>
#include <cmath>

#include "math/choice3.hpp"
#include "math/vec3.hpp"
#include "p3p/p3p_common.hpp"
#include "p3p/p3p_steps.hpp"

namespace lambdatwist::detail {

// --- The input checks (p3p()'s statuses; the lanes send a lane that fails one to p3p()).

// A bearing's squared length in the range where it is normalised without rescaling.
template <class T>
LAMBDATWIST_INLINE MaskOf<T> bearing_in_range(T n2) {
    return (n2 > DBL_MIN) & (n2 < DBL_MAX);
}
// The edges x1 - x2, x1 - x3, x2 - x3 and their squared lengths a12, a13, a23.
template <class T>
LAMBDATWIST_INLINE void triangle_edges(const V3<T> x[3], V3<T> e[3], T a[3]) {
    e[0] = x[0] - x[1], e[1] = x[0] - x[2], e[2] = x[1] - x[2];
    for (int k = 0; k < 3; ++k) a[k] = norm2(e[k]);
}
// Squared edge lengths in the range where the points are used without rescaling.
template <class T>
LAMBDATWIST_INLINE MaskOf<T> points_in_range(const T a[3]) {
    return (a[0] < 1e150) & (a[1] < 1e150) & (a[2] < 1e150) & (a[0] + a[1] + a[2] > 1e-150);
}
// b12, b13, b23.
template <class T>
LAMBDATWIST_INLINE void bearing_cosines(const V3<T> y[3], T b[3]) {
    b[0] = dot(y[0], y[1]), b[1] = dot(y[0], y[2]), b[2] = dot(y[1], y[2]);
}
template <class T>
LAMBDATWIST_INLINE MaskOf<T> parallel_bearings(const T b[3]) {
    return (b[0] > kParallelCosine) | (b[1] > kParallelCosine) | (b[2] > kParallelCosine);
}
// The largest and smallest squared edge (max2/min2: for finite, non-negative a_ij the same
// values as any order of comparisons) and the largest |x_i|^2.
template <class T>
struct Extent {
    T amax, amin, xmax2;
};
template <class T>
LAMBDATWIST_INLINE Extent<T> triangle_extent(const T a[3], const V3<T> x[3]) {
    const T n0 = norm2(x[0]), n1 = norm2(x[1]), n2 = norm2(x[2]);
    return {max2(max2(a[0], a[1]), a[2]), min2(min2(a[0], a[1]), a[2]), max2(max2(n0, n1), n2)};
}
// Points that are not coincident: no edge below kDegenerate of the longest, and none below 1e-9
// of the coordinates' magnitude (~10^7 ulps; e.g. 1e-25 apart at 1e-13), where the pose would
// be at the rounding level.
template <class T>
LAMBDATWIST_INLINE MaskOf<T> separated_points(const Extent<T>& s) {
    return (s.amin > kDegenerate * kDegenerate * s.amax) & (s.amin > 1e-18 * s.xmax2);
}
// The sine of the triangle's angle at x1 above kDegenerate.
template <class T>
LAMBDATWIST_INLINE MaskOf<T> non_collinear(const V3<T> e[3], const T a[3]) {
    return norm2(cross(e[0], e[1])) > kDegenerate * kDegenerate * a[0] * a[1];
}

// --- The pencil (Eqs. 5-10).

// The pencil's labelling: the shortest edge as x1 x2 (its a12), edges (0 1 2), (1 0 2) or
// (2 0 1) for a12, a13 or a23 shortest. Why (p3p.cpp, relabel): the crowd of degenerate members
// that a far point beside a near pair brings sits at mu = 0, where the reversed cubic resolves it.
template <class T, class C>
LAMBDATWIST_INLINE void pencil_labels(const T a[3], const T b[3], const C& shortest, T pa[3], T pb[3]) {
    pa[0] = element(shortest, a), pb[0] = element(shortest, b);
    pa[1] = select(is_first(shortest), a[1], a[0]), pb[1] = select(is_first(shortest), b[1], b[0]);
    pa[2] = select(is_third(shortest), a[1], a[2]), pb[2] = select(is_third(shortest), b[1], b[2]);
}
// A Lambda in the pencil's labels back in the caller's: pencil label k is point (0 1 2),
// (0 2 1) or (1 2 0)[k].
template <class T, class C>
LAMBDATWIST_INLINE V3<T> caller_labels(const V3<T>& Lp, const C& shortest) {
    return {{select(is_third(shortest), Lp[2], Lp[0]), select3(shortest, Lp[1], Lp[2], Lp[0]),
             select(is_first(shortest), Lp[2], Lp[1])}};
}

// The better conditioned of the cubic in gamma (forward, det(D1 + gamma D2)) and the reversed
// one in mu = 1/gamma, made monic: x^3 + m[0] x^2 + m[1] x + m[2].
template <class T>
LAMBDATWIST_INLINE MaskOf<T> monic_pencil_cubic(const T c[4], T m[3]) {
    const MaskOf<T> forward = fabs(c[3]) >= fabs(c[0]);
    const T inv = 1 / select(forward, c[3], c[0]);
    m[0] = select(forward, c[2], c[1]) * inv, m[1] = select(forward, c[1], c[2]) * inv;
    m[2] = select(forward, c[0], c[3]) * inv;
    return forward;
}

// The degenerate member D0 = w1 D1 + w2 D2 for the cubic's root (one of w1, w2 is 1: D1 +
// gamma D2 forward, mu D1 + D2 reversed; an exactly vanishing end coefficient gives D2 for c3 = 0
// and D1 for c0 = 0), and which conic the tau quadratic uses: the one of D1, D2 farther from D0
// (on the planes of D0, D1 = -gamma D2, so the nearer one nearly vanishes there).
template <class T>
struct PencilMember {
    T w1, w2;
    MaskOf<T> quadratic_on_d1;
};
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE PencilMember<T> pencil_member(const T c[4], Mk forward, T root) {
    const Mk c3_zero = c[3] == 0, c0_zero = lnot(c3_zero) & (c[0] == 0);
    const T one = broadcast<T>(1.0);
    PencilMember<T> m;
    m.w1 = select(c3_zero, T{}, select(c0_zero, one, select(forward, one, root)));
    m.w2 = select(c3_zero, one, select(c0_zero, T{}, select(forward, root, one)));
    const Mk big = fabs(root) > 1, small = fabs(root) <= 1;  // both false for a NaN root
    m.quadratic_on_d1 = c3_zero | (lnot(c0_zero) & ((forward & big) | (lnot(forward) & small)));
    return m;
}

// Balanced unknowns where the depths differ by orders of magnitude (a far point beside near
// ones: lambda_far / lambda_near up to 1e4 and more): with Lambda = S mu, S = diag(s_i), the
// planes and the tau quadratic are solved in mu, on S D0 S and S D S (the cubic is the same,
// det(S D0 S) = det(S)^2 det D0). Unbalanced, a plane's coefficient of lambda_far is 1e-4 of the
// others and carries that much less precision: the close pair of solutions on it turns complex.
// s_i = sqrt(min_j a_ij), the shortest edge at x_i, estimates lambda_i's scale; used only when
// the s_i^2 spread past 1e4 (never in generic data), s = 1 otherwise (x * 1 is exact).
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE Mk balance_scales(const T pa[3], T s[3]) {
    const T bal[3] = {min2(pa[0], pa[1]), min2(pa[0], pa[2]), min2(pa[1], pa[2])};
    const T bmax = max2(max2(bal[0], bal[1]), bal[2]);
    const Mk balanced = bmax > 1e4 * min2(min2(bal[0], bal[1]), bal[2]);
    const T one = broadcast<T>(1.0);
    for (int k = 0; k < 3; ++k) s[k] = one;
    if (any(balanced))
        for (int k = 0; k < 3; ++k) s[k] = select(balanced, sqrt(bal[k] / bmax), one);
    return balanced;
}
// D0, balanced (S D0 S) where `balanced`.
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE void pencil_member_conic(const M3<T>& D1, const M3<T>& D2, const PencilMember<T>& m, const T s[3],
                                            Mk balanced, M3<T>& D0) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) D0(r, c) = m.w1 * D1(r, c) + m.w2 * D2(r, c);
    if (!any(balanced)) return;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) D0(r, c) = D0(r, c) * (s[r] * s[c]);
}
// The tau quadratic's conic: D1 or D2 as the member says, balanced (S D S) where `balanced`. The
// scalar solver reads an unbalanced one in place; `buffer` holds it otherwise.
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE const M3<T>& tau_conic(const M3<T>& D1, const M3<T>& D2, const PencilMember<T>& m, const T s[3],
                                          Mk balanced, M3<T>& buffer) {
    const M3<T>* D = &buffer;
    if constexpr (LaneTraits<T>::N == 1) {
        D = m.quadratic_on_d1 ? &D1 : &D2;
    } else {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) buffer(r, c) = select(m.quadratic_on_d1, D1(r, c), D2(r, c));
    }
    if (!any(balanced)) return *D;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) buffer(r, c) = (*D)(r, c) * (s[r] * s[c]);
    return buffer;
}

// --- The tau quadratics (Sect. 3.7).

// How far A, B, C of the tau quadratics may be off, as a factor num / den on the 1e-12 rounding
// bound of quadratic_roots (p3p_steps.hpp): for two nearly equal planes (sin^2 of their angle
// small) the adjugate split divides D0's errors by that sine, and a spread of edge lengths
// (amin / amax small) brings cancellation into the cubic's coefficients, so a near-tangent
// plane's pair of close solutions turns complex. Such a pair's mean is still a start beside
// them for Newton (which also splits the pair, lambda_refine.hpp). looseness = sin^2 (amin /
// amax), pa0 the shortest edge; 0 for a double plane (its pair is kept unless strongly complex).
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE void looseness(const V3<T> normals[2], Mk two_planes, T pa0, T amax, T& num, T& den) {
    num = select(two_planes, norm2(cross(normals[0], normals[1])) * pa0, T{});
    den = select(two_planes, norm2(normals[0]) * norm2(normals[1]) * amax, broadcast<T>(1.0));
}

// A plane n . mu = 0 solved for its largest coefficient (the paper always takes lambda_1, whose
// coefficient in Eq. 13 can vanish): mu_i = 1, mu_j = tau, mu_k = alpha + beta tau with (i, j,
// k) = (1, 2, 0), (0, 2, 1) or (0, 1, 2); on the conic D, (v0 + tau v1)^T D (v0 + tau v1) =
// A tau^2 + 2 B tau + C with v0 = e_i + alpha e_k, v1 = e_j + beta e_k. `solvable`: n_k != 0.
template <class T>
struct PlaneQuadratic {
    ChoiceOf<T> k;
    T alpha, beta, A, B, C;
    MaskOf<T> solvable;
};
// What a plane's quadratic reads: n_i, n_j and D's entries D(i, j) as d.ij, with i < j the two
// indices other than the plane's k. The scalar form loads them by index: picked by select, they
// become a branch on k (both gcc and clang duplicate the plane's code on k == 0), which
// mispredicts, since k follows the data.
template <class T>
struct PlaneEntries {
    T ni, nj, ii, jj, kk, ij, ik, jk, kj;
};
// The two indices other than k, i < j: (1, 2), (0, 2) or (0, 1), by arithmetic.
struct OtherIndices {
    int i, j;
};
LAMBDATWIST_INLINE OtherIndices others_of(int k) { return {k == 0, 2 - (k >> 1)}; }
LAMBDATWIST_INLINE PlaneEntries<double> plane_entries(int k, const Vec3& n, const Mat3& D) {
    const auto [i, j] = others_of(k);
    return {n[i], n[j], D(i, i), D(j, j), D(k, k), D(i, j), D(i, k), D(j, k), D(k, j)};
}
template <class Mk, class T>
LAMBDATWIST_INLINE PlaneEntries<T> plane_entries(const Choice3<Mk>& k, const V3<T>& n, const M3<T>& D) {
    return {select(is_first(k), n[1], n[0]),       select(is_third(k), n[1], n[2]),
            select(is_first(k), D(1, 1), D(0, 0)), select(is_third(k), D(1, 1), D(2, 2)),
            select3(k, D(0, 0), D(1, 1), D(2, 2)), select3(k, D(1, 2), D(0, 2), D(0, 1)),
            select3(k, D(1, 0), D(0, 1), D(0, 2)), select3(k, D(2, 0), D(2, 1), D(1, 2)),
            select3(k, D(0, 2), D(1, 2), D(2, 1))};
}
template <class T>
LAMBDATWIST_INLINE PlaneQuadratic<T> plane_quadratic(const V3<T>& n, const M3<T>& D) {
    PlaneQuadratic<T> q;
    q.k = choice_of_first_max3(fabs(n[0]), fabs(n[1]), fabs(n[2]));
    const ChoiceOf<T>& k = q.k;
    const T nk = element(k, n.v);
    q.solvable = nk != 0;
    const T inv_nk = -1 / nk;
    const PlaneEntries<T> d = plane_entries(k, n, D);
    q.alpha = d.ni * inv_nk, q.beta = d.nj * inv_nk;
    const T alpha = q.alpha, beta = q.beta;
    q.A = d.jj + beta * (2 * d.jk + beta * d.kk);
    q.B = d.ij + alpha * d.kj + beta * (d.ik + alpha * d.kk);
    q.C = d.ii + alpha * (2 * d.ik + alpha * d.kk);
    return q;
}
// mu from mu_k and tau: mu_i = 1, mu_j = tau (i < j the indices other than k); the scalar form
// by indexed stores, as plane_entries loads.
template <class Mk, class T>
LAMBDATWIST_INLINE V3<T> plane_coordinates(const Choice3<Mk>& k, T mk, T tau) {
    const T one = broadcast<T>(1.0);
    return {{select(is_first(k), mk, one), select(is_first(k), one, select(is_second(k), mk, tau)),
             select(is_third(k), mk, tau)}};
}
LAMBDATWIST_INLINE Vec3 plane_coordinates(int k, double mk, double tau) {
    const OtherIndices o = others_of(k);
    Vec3 mu;
    mu[o.i] = 1, mu[o.j] = tau, mu[k] = mk;
    return mu;
}
// The plane's point mu for a root tau, and (ok narrowed to) where it is a candidate: tau and
// mu_k positive and finite.
template <class T, class Mk = MaskOf<T>>
LAMBDATWIST_INLINE V3<T> plane_point(const PlaneQuadratic<T>& q, T tau, Mk& ok) {
    const T mk = q.alpha + q.beta * tau;
    ok = ok & (tau > 0) & (tau < DBL_MAX) & (mk > 0);
    return plane_coordinates(q.k, mk, tau);
}
// The candidate Lambda of a plane point: Lambda = S mu scaled onto Eq. (4), all three equations
// at once (sum_ij |l_i y_i - l_j y_j|^2 = sum_ij a_ij), in the caller's labels.
template <class T, class C>
LAMBDATWIST_INLINE V3<T> candidate_lambda(const V3<T>& mu, const T s[3], const T pb[3], T a_sum, const C& shortest) {
    const V3<T> Lp = {{mu[0] * s[0], mu[1] * s[1], mu[2] * s[2]}};
    const T q_sum = 2 * (Lp[0] * Lp[0] + Lp[1] * Lp[1] + Lp[2] * Lp[2]) -
                    2 * (pb[0] * Lp[0] * Lp[1] + pb[1] * Lp[0] * Lp[2] + pb[2] * Lp[1] * Lp[2]);
    const T scale = sqrt(a_sum / q_sum);
    return caller_labels(Lp * scale, shortest);
}

// --- The world frame (Eqs. 17-21 made exactly orthogonal).

// G has the longest edge as first axis and the triangle's normal as third; its second edge is
// the shortest (for a thin triangle, long x short is the well-conditioned normal, where two long
// edges are nearly parallel), or where that is the longest (all equal) the first other one. The
// camera frame is built the same way from z_ij = R e_ij, whose lengths are known, so a pose
// needs no square root (candidate_pose, candidate_lanes.hpp).
template <class T>
struct WorldFrame {
    ChoiceOf<T> primary, secondary;
    T inv_len_p, inv_a_p, inv_len_n;
    V3<T> G[3];  // columns
};
template <class T>
LAMBDATWIST_INLINE void world_frame(const V3<T> e[3], const T a[3], const ChoiceOf<T>& shortest, WorldFrame<T>& w) {
    const ChoiceOf<T> p = choice_of_first_max3(a[0], a[1], a[2]);
    const MaskOf<T> same = same_choice(shortest, p);
    w.primary = p;
    using Mk = MaskOf<T>;
    w.secondary = make_choice(Mk((same & lnot(is_first(p))) | (lnot(same) & is_first(shortest))),
                              Mk((same & is_first(p)) | (lnot(same) & is_second(shortest))));
    const V3<T> ep = element(p, e), es = element(w.secondary, e);
    const V3<T> g3 = cross(ep, es);
    const T area2 = norm2(g3);
    w.inv_len_p = 1 / sqrt(element(p, a));
    w.inv_a_p = w.inv_len_p * w.inv_len_p;
    w.inv_len_n = 1 / sqrt(area2);
    w.G[0] = ep * w.inv_len_p;
    w.G[2] = g3 * w.inv_len_n;
    w.G[2] = normalized(w.G[2] - w.G[0] * dot(w.G[2], w.G[0]));  // exactly normal to G[0] (thin triangles)
    w.G[1] = cross(w.G[2], w.G[0]);
}

// --- The checks of a pose.

// Two rotations are one pose where the sum of their entries' differences is at most this.
inline constexpr double kDuplicateRotation = 1e-6;
// That sum (row by row), kept minus new.
template <class T>
LAMBDATWIST_INLINE T rotation_distance(const M3<T>& kept, const M3<T>& R) {
    T d{};
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) d += fabs(kept(row, col) - R(row, col));
    return d;
}

// Near-boundary solutions (a point almost at the camera centre) and scenes far from the origin
// relative to their size leave depths at the rounding level of R x + t: there the depths are
// checked on the pose as returned (depths_clear). Rare on real data.
template <class T>
LAMBDATWIST_INLINE MaskOf<T> needs_depth_check(const V3<T>& L, T xmax2, T amax) {
    const T lmin = min2(min2(L[0], L[1]), L[2]);  // L finite and positive here
    return (lmin < 1e-3 * (L[0] + L[1] + L[2])) | (xmax2 > 1e8 * amax);
}
// Kept out of line: rare, and the same code for the scalar solver and each lane.
LAMBDATWIST_NOINLINE inline bool depths_clear(const Mat3& R, const Vec3& t, const Vec3 x[3], const Vec3 y[3],
                                              double xmax2) {
    for (int i = 0; i < 3; ++i) {
        const Vec3 c = R * x[i] + t;
        if (!(dot(c, y[i]) > 1e-9 * (std::sqrt(xmax2) + std::sqrt(norm2(t))))) return false;
    }
    return true;
}
// For rescaled input (coordinates near the ends of the double range) t may have under- or
// overflowed on the way back (t_out = t * scale), so the depths are checked on the caller's
// points.
LAMBDATWIST_NOINLINE inline bool in_front_of_input(const Mat3& R, const Vec3& t_out, const Vec3 points[3],
                                                   const Vec3 y[3]) {
    if (!std::isfinite(t_out[0] + t_out[1] + t_out[2])) return false;
    for (int i = 0; i < 3; ++i)
        if (!(dot(R * points[i] + t_out, y[i]) > 0)) return false;
    return true;
}

}  // namespace lambdatwist::detail
