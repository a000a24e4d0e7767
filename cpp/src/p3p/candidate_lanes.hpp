// The per-candidate work of a solve in two (or four) float64 lanes, shared by the batch solver
// (p3p_batch.cpp: lane l holds problem l's r-th candidate root) and the scalar p3p() (p3p.cpp:
// the two lanes hold two candidate roots of one problem). Each lane performs exactly the scalar
// refine_lambda's and pose's operations in the same order, branches turned into per-lane
// selects, so both callers return the scalar solver's poses bit for bit.
#pragma once

#include "math/lanes.hpp"
#include "p3p/p3p_common.hpp"
#include "math/vec3.hpp"
#include "p3p/lambda_refine.hpp"
#include "math/quaternion.hpp"

namespace lambdatwist::detail {

template <class F>
LAMBDATWIST_INLINE Vec3 lane(const V3<F>& v, int l) {
    return {{get(v[0], l), get(v[1], l), get(v[2], l)}};
}
template <class F>
LAMBDATWIST_INLINE Mat3 lane(const M3<F>& m, int l) {
    Mat3 r;
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) r(row, col) = get(m(row, col), l);
    return r;
}
template <class F>
LAMBDATWIST_INLINE void set_lane(V3<F>& v, int l, const Vec3& s) {
    for (int c = 0; c < 3; ++c) put(v[c], l, s[c]);
}

// The problem data refinement reads, every lane (a problem per lane, or one problem broadcast).
template <class F>
struct LaneProblem {
    using Mk = typename LaneTraits<F>::Mask;
    V3<F> y[3], x[3];
    F a[3], ia[3], b[3];
    Mk wide;  // wide_spread (lambda_refine.hpp), per lane
};

// refine_lambda_slow for lane l (the rare double-double path: J nearly singular, the residual
// not yet at rounding level, or a far point).
template <class F>
LAMBDATWIST_WASM_OUTLINE void refine_lane_slow(const LaneProblem<F>& f, int l, V3<F>& L, LambdaResidualT<F>& cur) {
    const Vec3 y[3] = {lane(f.y[0], l), lane(f.y[1], l), lane(f.y[2], l)};
    const Vec3 x[3] = {lane(f.x[0], l), lane(f.x[1], l), lane(f.x[2], l)};
    const double a[3] = {get(f.a[0], l), get(f.a[1], l), get(f.a[2], l)};
    const double ia[3] = {get(f.ia[0], l), get(f.ia[1], l), get(f.ia[2], l)};
    Vec3 Ll = lane(L, l);
    LambdaResidual c;
    refine_lambda_slow(y, x, a, ia, Ll, c);
    set_lane(L, l, Ll);
    for (int k = 0; k < 3; ++k) {
        set_lane(cur.z[k], l, c.z[k]);
        put(cur.r[k], l, c.r[k]);
    }
    put(cur.norm2, l, c.norm2);
}

// refine_lambda (lambda_refine.hpp, default max_steps 5) for every lane in lockstep, its slow
// path lane by lane.
template <class F, class Mk>
LAMBDATWIST_INLINE void refine_lanes(const LaneProblem<F>& f, Mk active, V3<F>& L, LambdaResidualT<F>& cur) {
    const Mk slow = refine_newton(f.y, f.a, f.ia, f.b, f.wide, 5, active, L, cur);
    if (!any(slow)) return;
    for (int l = 0; l < LaneTraits<F>::N; ++l)
        if (get(slow, l)) refine_lane_slow(f, l, L, cur);
}

// Whether a refined root is a solution (T = double, or per lane): Newton brought it onto Eq. (4),
// and no point is at the camera centre (lambda ~ 0: an exact boundary solution of Eq. 4 when a
// right angle at x_i meets perpendicular bearings).
template <class T>
LAMBDATWIST_INLINE auto is_solution_root(const V3<T>& L, T norm2) {
    const T lambda_min = 1e-10 * (L[0] + L[1] + L[2]);
    return (L[0] > lambda_min) & (L[1] > lambda_min) & (L[2] > lambda_min) & (norm2 <= kSolutionNorm2);
}

// The pose of a refined root (T = double, or per lane). F: f1 = z_p / |e_p|, f3 = (z_p x z_s) /
// |e_p x e_s|, each corrected to unit length by one Newton step (|z_p|^2 = a_p + r_p is known
// from the residual); one Gram-Schmidt step keeps F orthonormal to rounding for a thin triangle,
// where the computed cross product is off-normal by ~eps / sin(angle). R = F G^T (G the world
// frame, columns G[0..2]); t from all three points, t = mean(lambda_i y_i - R x_i). Returns
// (per lane) whether the camera-side triangle has the world one's area: |z_p x z_s| = |e_p x
// e_s| for a true solution, and far from it the "solution" is noise.
template <class T>
LAMBDATWIST_INLINE auto candidate_pose(const V3<T>& zp, const V3<T>& zs, T rp, T inv_len_p, T inv_a_p, T inv_len_n,
                                       const V3<T> G[3], const V3<T> y[3], const V3<T>& L, const V3<T>& x_sum, M3<T>& R,
                                       V3<T>& t, V3<T>& f1, V3<T>& f3) {
    f1 = zp * (inv_len_p * inv_sqrt_near_one(1 + rp * inv_a_p));
    f3 = cross(zp, zs) * inv_len_n;
    f3 = f3 - f1 * dot(f3, f1);
    const T n3 = norm2(f3);
    const auto area_ok = fabs(n3 - 1) < 1e-3;
    f3 = f3 * inv_sqrt_near_one(n3);
    const V3<T> f2 = cross(f3, f1);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) R(row, col) = f1[row] * G[0][col] + f2[row] * G[1][col] + f3[row] * G[2][col];
    t = (y[0] * L[0] + y[1] * L[1] + y[2] * L[2] - R * x_sum) * (1.0 / 3.0);
    return area_ok;
}

#if LAMBDATWIST_CANDIDATE_LANES
// p3p()'s n candidates refined and made poses two at a time, one problem broadcast to both lanes
// (F2; the arguments are p3p.cpp's problem and world frame); an odd last one in lane 0, lane 1
// idle beside it, so that no scalar refinement or pose code is hot. Writes the refined roots back
// to L, and R, t and whether each is a candidate pose so far (Newton brought it onto Eq. 4, no
// lambda ~ 0, the camera triangle's area right), as p3p()'s scalar loop would. Returns n.
LAMBDATWIST_INLINE int candidate_pairs(const Vec3 y[3], const Vec3 x[3], const double a[3], const double ia[3],
                                       const double b[3], bool wide, int primary, int secondary, double inv_len_p,
                                       double inv_a_p, double inv_len_n, const Vec3 G[3], const Vec3& x_sum, Vec3 L[4],
                                       int n, Mat3 R[4], Vec3 t[4], bool candidate[4]) {
    auto splat3 = [](const Vec3& v) { return V3<F2>{{splat(v[0]), splat(v[1]), splat(v[2])}}; };
    LaneProblem<F2> lp;
    for (int i = 0; i < 3; ++i) {
        lp.y[i] = splat3(y[i]), lp.x[i] = splat3(x[i]);
        lp.a[i] = splat(a[i]), lp.ia[i] = splat(ia[i]), lp.b[i] = splat(b[i]);
    }
    lp.wide = wide ? ~M2{} : M2{};
    const V3<F2> G2[3] = {splat3(G[0]), splat3(G[1]), splat3(G[2])};
    const V3<F2> x_sum2 = splat3(x_sum);
    int c = 0;
    for (; c < n; c += 2) {
        const int c1 = c + 1 < n ? c + 1 : c;  // an odd last candidate: lane 1 repeats it, idle
        V3<F2> L2 = {{F2{L[c][0], L[c1][0]}, F2{L[c][1], L[c1][1]}, F2{L[c][2], L[c1][2]}}};
        LambdaResidualT<F2> res;
        refine_lanes(lp, M2{-1, c1 != c ? -1 : 0}, L2, res);
        M2 ok = is_solution_root(L2, res.norm2);
        M3<F2> R2;
        V3<F2> t2, f1, f3;
        ok &= candidate_pose(res.z[primary], res.z[secondary], res.r[primary], splat(inv_len_p), splat(inv_a_p),
                             splat(inv_len_n), G2, lp.y, L2, x_sum2, R2, t2, f1, f3);
        for (int l = 0; l < 1 + (c1 != c); ++l) {
            L[c + l] = lane(L2, l);
            candidate[c + l] = get(ok, l);
            t[c + l] = lane(t2, l);
            R[c + l] = lane(R2, l);
        }
    }
    return c;
}

// quaternion_from_rotation (math/quaternion.hpp) of two rotations at once.
LAMBDATWIST_INLINE void quaternion_pair(const Mat3& Ra, const Mat3& Rb, Eigen::Vector4d& qa, Eigen::Vector4d& qb) {
    M3<F2> R;
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) R(row, col) = F2{Ra(row, col), Rb(row, col)};
    const Q4<F2> q = quaternion_from_rotation(R);
    qa = Eigen::Vector4d(q.v[0][0], q.v[1][0], q.v[2][0], q.v[3][0]);
    qb = Eigen::Vector4d(q.v[0][1], q.v[1][1], q.v[2][1], q.v[3][1]);
}
#endif

}  // namespace lambdatwist::detail
