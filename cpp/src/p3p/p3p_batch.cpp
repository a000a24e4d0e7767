// The batch solver: several problems per vector of float64 (F2 or F4, lanes.hpp).
//
// Every lane performs exactly the operations of the scalar solver (p3p.cpp) in the same order,
// with branches turned into per-lane selects, so it returns the same poses bit for bit; the
// formulas themselves are the templates shared with the scalar code (vec3.hpp, cubic.hpp,
// p3p_steps.hpp, lambda_refine.hpp). Problems the fast path does not take (bad input, or input
// so tiny or huge that it is rescaled) go through solve_one whole, and the rare per-solution slow
// paths (the double-double refinement, the depth re-check) run per lane.
//
// The per-solution work runs in rounds: round r refines lane 0's r-th candidate root and lane
// 1's r-th together, so no problem waits for a whole pass over the other's roots.
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "p3p/candidate_lanes.hpp"
#include "p3p/lambda_refine.hpp"
#include "lambdatwist/p3p.hpp"
#include "p3p/p3p_common.hpp"
#include "p3p/p3p_steps.hpp"
#include "p3p/cubic.hpp"

namespace lambdatwist {

namespace {

using namespace detail;
using detail::select;  // overloaded below for Q4

// Everything below is written for any lane type F (F2: two problems per 128-bit vector; F4: four
// per 256-bit vector), with Mk its mask type and N its number of lanes.
#define LAMBDATWIST_LANES(F)                 \
    using Mk = typename LaneTraits<F>::Mask; \
    constexpr int N = LaneTraits<F>::N;      \
    (void)N

// A per-lane index 0, 1 or 2 as two exclusive masks (index 2 where neither is set).
template <class Mk>
struct Choice3 {
    Mk is0, is1;
};
// index_of_max3 and index_of_first_max3 (vec3.hpp) per lane: the same comparisons, so the same
// index in every lane (NaN included).
template <class F, class Mk = typename LaneTraits<F>::Mask>
LAMBDATWIST_INLINE Choice3<Mk> choice_of_max3(F v0, F v1, F v2) {
    const Mk ge01 = v0 >= v1;
    return {ge01 & (v0 >= v2), ~ge01 & (v1 >= v2)};
}
template <class F, class Mk = typename LaneTraits<F>::Mask>
LAMBDATWIST_INLINE Choice3<Mk> choice_of_first_max3(F v0, F v1, F v2) {
    const Mk first = (v0 >= v1) & (v0 >= v2);
    return {first, ~first & (v1 >= v2)};
}
// Lane-wise v0, v1 or v2 as `c` says.
template <class F, class Mk>
LAMBDATWIST_INLINE F select3(const Choice3<Mk>& c, F v0, F v1, F v2) {
    return select(c.is0, v0, select(c.is1, v1, v2));
}
template <class F, class Mk>
LAMBDATWIST_INLINE V3<F> select3(const Choice3<Mk>& c, const V3<F>& v0, const V3<F>& v1, const V3<F>& v2) {
    return select(c.is0, v0, select(c.is1, v1, v2));
}

// The two lanes exchanged.
LAMBDATWIST_INLINE F2 swap_lanes(F2 v) { return __builtin_shufflevector(v, v, 1, 0); }
LAMBDATWIST_INLINE M2 swap_lanes(M2 v) { return __builtin_shufflevector(v, v, 1, 0); }

// Component c of each lane's 3-vector, the lanes' vectors at p[l].
template <class F>
LAMBDATWIST_INLINE V3<F> load3(const double* const p[], int offset) {
    constexpr int N = LaneTraits<F>::N;
    V3<F> v;
    for (int c = 0; c < 3; ++c) {
        double t[N];
        for (int l = 0; l < N; ++l) t[l] = p[l][offset + c];
        v[c] = LaneTraits<F>::make(t);
    }
    return v;
}

// Outputs of one problem.
struct Out {
    double* poses;
    std::uint8_t* count;
    std::uint8_t* status;
};

// One problem, whole: p3p() (the scalar solver), or where p3p() runs on the lanes (the SIMD wasm
// module, lanes.hpp) the lanes' one-problem mode, defined after solve_lanes.
#if LAMBDATWIST_P3P_VIA_LANES
void solve_one(const double* y9, const double* x9, const Out& out);
#else
void solve_one(const double* y9, const double* x9, const Out& out) {
    Eigen::Vector3d y[3], x[3];
    for (int i = 0; i < 3; ++i) {
        y[i] = Eigen::Vector3d(y9[3 * i], y9[3 * i + 1], y9[3 * i + 2]);
        x[i] = Eigen::Vector3d(x9[3 * i], x9[3 * i + 1], x9[3 * i + 2]);
    }
    CameraPose poses[4];
    P3PStatus status;
    const int n = p3p(y, x, poses, &status);
    for (int k = 0; k < n; ++k) encode_pose(poses[k], out.poses + k * kPoseDoubles);
    *out.count = static_cast<std::uint8_t>(n);
    if (out.status) *out.status = static_cast<std::uint8_t>(status);
}
#endif

// The lanes of the scalar split_degenerate_conic (p3p_steps.hpp): the same expressions, its
// index choices as selects. planes = 0, 1 or 2 per lane.
template <class F, class Mk>
LAMBDATWIST_INLINE void split_conic_lanes(const M3<F>& D0, V3<F> normals[2], Mk& two_planes, Mk& no_planes) {
    const F m00 = D0(0, 0), m01 = D0(0, 1), m02 = D0(0, 2), m11 = D0(1, 1), m12 = D0(1, 2), m22 = D0(2, 2);
    const F B00 = m11 * m22 - m12 * m12, B11 = m00 * m22 - m02 * m02, B22 = m00 * m11 - m01 * m01;
    const F trace = m00 + m11 + m22;
    const F minors = B00 + B11 + B22;
    no_planes = minors > 1e-12 * trace * trace;
    const Choice3<Mk> i = choice_of_max3(-B00, -B11, -B22);  // the smallest B_ii (negation is exact)
    const F Bii = select3(i, B00, B11, B22);
    const Mk rank_one = ~(-Bii > 1e-15 * trace * trace);
    const F f = 1 / sqrt(-Bii);
    const F B01 = m02 * m12 - m01 * m22, B02 = m01 * m12 - m02 * m11, B12 = m01 * m02 - m00 * m12;
    const V3<F> col = select3(i, V3<F>{{B00, B01, B02}}, V3<F>{{B01, B11, B12}}, V3<F>{{B02, B12, B22}});
    const V3<F> p = select(rank_one, V3<F>{{F{}, F{}, F{}}}, col * f);
    const V3<F> rows[3] = {
        {{m00, m01 - p[2], m02 + p[1]}}, {{m01 + p[2], m11, m12 - p[0]}}, {{m02 - p[1], m12 + p[0], m22}}};
    const F n0 = norm2(rows[0]), n1 = norm2(rows[1]), n2 = norm2(rows[2]);
    const V3<F> g = select3(choice_of_max3(n0, n1, n2), rows[0], rows[1], rows[2]);
    normals[0] = g;
    const F a0 = fabs(g[0]), a1 = fabs(g[1]), a2 = fabs(g[2]);
    const Choice3<Mk> c = choice_of_max3(a0, a1, a2);
    normals[1] = {{select3(c, rows[0][0], rows[0][1], rows[0][2]), select3(c, rows[1][0], rows[1][1], rows[1][2]),
                   select3(c, rows[2][0], rows[2][1], rows[2][2])}};
    two_planes = ~no_planes & ~rank_one;
}

// Candidate Lambdas (scaled onto Eq. 4, not yet refined) of one problem, in the scalar order.
struct Candidates {
    int n = 0;
    // Every lane writes each of its (at most four: two planes, two roots) roots at L[n] and
    // counts only the valid ones, so the k-th write lands at n <= k <= 3.
    Vec3 L[4];
};

// The tau quadratic of one plane for both lanes; appends each lane's valid roots.
template <class F, class Mk>
LAMBDATWIST_WASM_OUTLINE void plane_candidates(const V3<F>& n, const M3<F>& D, Mk active, const F b[3], F a_sum,
                                               F loose_num, F loose_den, const F s[3], const Choice3<Mk>& sh,
                                               Candidates cand[]) {
    const F a0 = fabs(n[0]), a1 = fabs(n[1]), a2 = fabs(n[2]);
    const Choice3<Mk> k = choice_of_first_max3(a0, a1, a2);  // argmax_abs of p3p.cpp
    const Mk k0 = k.is0, k1 = k.is1, k2 = ~k0 & ~k1;
    const F nk = select3(k, n[0], n[1], n[2]);
    active &= nk != 0;
    if (!any(active)) return;
    // (i, j, k) = (1, 2, 0), (0, 2, 1) or (0, 1, 2).
    const F inv_nk = -1 / nk;
    const F alpha = select(k0, n[1], n[0]) * inv_nk, beta = select(k2, n[1], n[2]) * inv_nk;
    const F Djj = select(k2, D(1, 1), D(2, 2)), Dkk = select3(k, D(0, 0), D(1, 1), D(2, 2));
    const F Djk = select3(k, D(2, 0), D(2, 1), D(1, 2)), Dkj = select3(k, D(0, 2), D(1, 2), D(2, 1));
    const F Dij = select3(k, D(1, 2), D(0, 2), D(0, 1)), Dik = select3(k, D(1, 0), D(0, 1), D(0, 2));
    const F Dii = select(k0, D(1, 1), D(0, 0));
    const F A = Djj + beta * (2 * Djk + beta * Dkk);
    const F B = Dij + alpha * Dkj + beta * (Dik + alpha * Dkk);
    const F C = Dii + alpha * (2 * Dik + alpha * Dkk);
    // real_quadratic_roots (p3p_steps.hpp), all three cases.
    const F disc = B * B - A * C;
    const Mk negative = disc < 0, zero = disc == 0;
    const F terms = B * B + fabs(A * C);
    const Mk none = negative & (strongly_complex(disc, terms) | (disc * loose_num < -1e-12 * terms * loose_den));
    if (!any(active & ~none)) return;  // common: this plane's roots are complex in every lane
    const F q = -(B + copysign(sqrt(disc), B));
    F roots[2] = {q / A, C / q};
    if (any(active & ((negative & ~none) | zero))) {  // rare: computed only when a lane needs them
        const F t = -B / A, h = sqrt(-disc) / A;
        roots[0] = select(negative, t - h, select(zero, t, roots[0]));
        roots[1] = select(negative, t + h, roots[1]);
    }
    const Mk has[2] = {active & ~none, active & ~none & ~zero};
    for (int r = 0; r < 2; ++r) {
        const F tau = roots[r];
        const F Lk = alpha + beta * tau;
        const Mk ok = has[r] & (tau > 0) & (tau < DBL_MAX) & (Lk > 0);
        if (!any(ok)) continue;
        const F one = broadcast<F>(1.0);
        V3<F> Lp = {{select(k0, Lk, one), select(k0, one, select(k1, Lk, tau)), select(k2, Lk, tau)}};  // mu
        Lp = {{Lp[0] * s[0], Lp[1] * s[1], Lp[2] * s[2]}};  // Lambda = S mu, pencil labels
        const F q_sum = 2 * (Lp[0] * Lp[0] + Lp[1] * Lp[1] + Lp[2] * Lp[2]) -
                        2 * (b[0] * Lp[0] * Lp[1] + b[1] * Lp[0] * Lp[2] + b[2] * Lp[1] * Lp[2]);
        const F scale = sqrt(a_sum / q_sum);
        Lp = {{Lp[0] * scale, Lp[1] * scale, Lp[2] * scale}};
        // Back to the caller's labels: pencil label k is point (0 1 2), (0 2 1) or (1 2 0)[k].
        const Mk sh2 = ~sh.is0 & ~sh.is1;
        const V3<F> L = {{select(sh2, Lp[2], Lp[0]), select3(sh, Lp[1], Lp[2], Lp[0]), select(sh.is0, Lp[2], Lp[1])}};
        for (int l = 0; l < LaneTraits<F>::N; ++l) {  // no branch: whether a lane has a root is data
            cand[l].L[cand[l].n] = lane(L, l);
            cand[l].n += get(ok, l);
        }
    }
}

// The problem data the per-solution stage needs, every lane.
template <class F>
struct Frame : LaneProblem<F> {
    using Mk = typename LaneTraits<F>::Mask;
    Choice3<Mk> primary;    // the primary edge (0, 1 or 2)
    Choice3<Mk> secondary;  // the secondary edge
    Choice3<Mk> shortest;   // the shortest edge (the pencil's a12)
    F inv_len_p, inv_a_p, inv_len_n, a_sum, xmax2, amax;
    V3<F> G[3], x_sum;
    // Input that prepare_flat rescaled (one problem in both lanes): x = points / scale, and
    // `points` the caller's, for the depth check on the pose as returned. Else scale 1, no points.
    double scale = 1;
    const double* points = nullptr;
};

// Lane l's pose (its 19 values at v[k][l]) appended to its output: two values per store.
template <int l>
LAMBDATWIST_INLINE void store_pose_lane(const F2 v[kPoseDoubles], const Out& o) {
    double* p = o.poses + *o.count * kPoseDoubles;
    for (int k = 0; k + 1 < kPoseDoubles; k += 2) {
        const F2 w = __builtin_shufflevector(v[k], v[k + 1], l, 2 + l);
        std::memcpy(p + k, &w, sizeof w);
    }
    p[kPoseDoubles - 1] = v[kPoseDoubles - 1][l];
    ++*o.count;
}

// The poses a pair of problems has kept so far, lane by lane (round r's R at lane l is
// problem l's r-th candidate's).
template <class F>
struct Kept {
    using Mk = typename LaneTraits<F>::Mask;
    M3<F> R[4];
    Mk kept[4];
    int rounds = 0;
};

// One round of candidates (one per lane where `active`): refine, build the pose, and append it
// to the lane's output unless it is a duplicate or fails a check. `single`: both lanes hold one
// problem (N = 2), lane 0 its candidate 2r and lane 1 its candidate 2r + 1, both poses to out[0].
template <class F, class Mk>
LAMBDATWIST_INLINE void finish_round(const Frame<F>& f, Mk active, V3<F> L, const Out out[], Kept<F>& kept,
                                     bool single) {
    constexpr int N = LaneTraits<F>::N;
    LambdaResidualT<F> res;
    refine_lanes(f, active, L, res);
    active &= is_solution_root(L, res.norm2);
    const int round = kept.rounds++;
    kept.kept[round] = Mk{};
    if (!any(active)) return;
    const V3<F> zp = select3(f.primary, res.z[0], res.z[1], res.z[2]);
    const V3<F> zs = select3(f.secondary, res.z[0], res.z[1], res.z[2]);
    const F rp = select3(f.primary, res.r[0], res.r[1], res.r[2]);
    M3<F>& R = kept.R[round];
    V3<F> t, f1, f3;
    active &= candidate_pose(zp, zs, rp, f.inv_len_p, f.inv_a_p, f.inv_len_n, f.G, f.y, L, f.x_sum, R, t, f1, f3);
    active &= isfinite(t[0] + t[1] + t[2]);  // finite t means finite R (p3p.cpp)
    // Duplicates of a pose the lane kept in an earlier round (the scalar check, both lanes at once);
    // one problem in both lanes: of a pose either lane kept (|a - b| = |b - a|, so the lanes
    // swapped give the same sums).
    for (int k = 0; k < round; ++k) {
        if (!any(kept.kept[k] & active) && !single) continue;
        F d{};
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col) d += fabs(kept.R[k](row, col) - R(row, col));
        active &= ~(kept.kept[k] & (d <= 1e-6));
        if constexpr (N == 2) {
            if (!single) continue;
            F dx{};
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) dx += fabs(swap_lanes(kept.R[k](row, col)) - R(row, col));
            active &= ~(swap_lanes(kept.kept[k]) & (dx <= 1e-6));
        }
    }
    if (!any(active)) return;
    const F lmin = min2(min2(L[0], L[1]), L[2]);  // as p3p.cpp (L finite and positive in active lanes)
    const Mk recheck = active & ((lmin < 1e-3 * (L[0] + L[1] + L[2])) | (f.xmax2 > 1e8 * f.amax));
    // Near-boundary solutions and scenes far from the origin: the depth re-check of p3p.cpp, per
    // lane (rare); and for rescaled input (p3p.cpp: t may have under- or overflowed on the way
    // back) the depths on the caller's data, with t_out = t * scale. (Written out here, in one
    // loop: with either check as a function of its own, or R's lane taken by one, inlined, clang 14
    // at -O1 with UBSan computes a NaN depth in the AVX2 loop on an input of the batch fuzzer's
    // corpus, where gcc, clang without UBSan, and this form are right. The cause is not known.)
    const bool rescaled = f.points && f.scale != 1;
    if (any(recheck) || rescaled) {
        for (int l = 0; l < N; ++l) {
            if (!get(active, l)) continue;
            Mat3 Rl;
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) Rl(row, col) = get(R(row, col), l);
            const Vec3 tl = lane(t, l);
            bool keep = true;
            if (get(recheck, l)) {
                const double xmax2 = get(f.xmax2, l);
                for (int i = 0; i < 3 && keep; ++i) {
                    const Vec3 ci = Rl * lane(f.x[i], l) + tl;
                    keep = dot(ci, lane(f.y[i], l)) > 1e-9 * (std::sqrt(xmax2) + std::sqrt(norm2(tl)));
                }
            }
            if (keep && rescaled) {
                const Vec3 t_out = tl * f.scale;  // the same product as t * scale below, per lane
                keep = std::isfinite(t_out[0] + t_out[1] + t_out[2]);
                for (int i = 0; i < 3 && keep; ++i) {
                    const Vec3 xi = {{f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]}};
                    keep = dot(Rl * xi + t_out, lane(f.y[i], l)) > 0;
                }
            }
            if (!keep) clear_lane(active, l);
        }
    }
    t = t * f.scale;  // t_out of p3p.cpp (times 1, exact, where the input was not rescaled)
    if constexpr (N == 2) {
        // One problem: candidate 2r + 1 against 2r, kept in this round (the scalar check's sum).
        if (single && get(active, 0) && get(active, 1)) {
            double d = 0;
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) d += std::fabs(get(R(row, col), 0) - get(R(row, col), 1));
            if (d <= 1e-6) clear_lane(active, 1);
        }
    }
    kept.kept[round] = active;
    if (!any(active)) return;
    const Q4<F> q = quaternion_from_rotation<F>(R);
    // The camera centre -R^T t, summed as encode_pose (Eigen) sums it.
    V3<F> c;
    for (int i = 0; i < 3; ++i) c[i] = -R(0, i) * t[0] + (-R(1, i) * t[1] + -R(2, i) * t[2]);
    if constexpr (N == 2) {
        // The 19 values in encode_pose's order; each lane's neighbours stored as one vector.
        const F2 v[kPoseDoubles] = {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                    R(2, 1), R(2, 2), t[0],    t[1],    t[2],    q.v[0],  q.v[1],
                                    q.v[2],  q.v[3],  c[0],    c[1],    c[2]};
        if (get(active, 0)) store_pose_lane<0>(v, out[0]);
        if (get(active, 1)) store_pose_lane<1>(v, out[single ? 0 : 1]);
    } else {
        for (int l = 0; l < N; ++l) {
            if (!get(active, l)) continue;
            const Out& o = out[l];
            double* p = o.poses + *o.count * kPoseDoubles;
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) p[3 * row + col] = get(R(row, col), l);
            for (int k = 0; k < 3; ++k) p[9 + k] = get(t[k], l), p[16 + k] = get(c[k], l);
            for (int k = 0; k < 4; ++k) p[12 + k] = get(q.v[k], l);
            ++*o.count;
        }
    }
}

// How solve_lanes takes its problems. Batch: N problems, lane l's. Single: one problem in both
// lanes of F2, its candidate roots two per round (lane 0 the even ones), every pose to out[0];
// with `scale`, the problem as prepare_flat left it (unit bearings, points divided by *scale) and
// `points` the caller's.
struct LaneJob {
    bool single = false;
    const double* scale = nullptr;
    const double* points = nullptr;
};

// N problems, lane l's bearings at y[l] and points at x[l]. Returns false, writing nothing, where
// a single problem is one the lanes do not take (bad, tiny or huge input: solve_one then prepares
// it); in a batch such lanes go through solve_one here.
template <class F>
LAMBDATWIST_WASM_OUTLINE bool solve_lanes(const double* const y[], const double* const x[], const Out out[],
                                          const LaneJob& job) {
    LAMBDATWIST_LANES(F);
    Frame<F> f;
    const bool single = N == 2 && job.single;
    if (job.scale) f.scale = *job.scale, f.points = job.points;
    // prepare() of p3p.cpp, its common case only: every test below that fails sends the lane to
    // the scalar solver, which then returns the exact status.
    Mk fast = ~Mk{};
    for (int i = 0; i < 3; ++i) {
        const V3<F> b = load3<F>(y, 3 * i);
        const F n2 = norm2(b);
        fast &= (n2 > DBL_MIN) & (n2 < DBL_MAX);
        f.y[i] = job.scale ? b : b * inv_sqrt_near_one(n2);  // prepared bearings are unit already
        f.x[i] = load3<F>(x, 3 * i);
    }
    V3<F> e[3] = {f.x[0] - f.x[1], f.x[0] - f.x[2], f.x[1] - f.x[2]};
    F* a = f.a;
    for (int k = 0; k < 3; ++k) a[k] = norm2(e[k]);
    fast &= (a[0] < 1e150) & (a[1] < 1e150) & (a[2] < 1e150) & (a[0] + a[1] + a[2] > 1e-150);
    F* b = f.b;
    b[0] = dot(f.y[0], f.y[1]), b[1] = dot(f.y[0], f.y[2]), b[2] = dot(f.y[1], f.y[2]);
    fast &= ~(b[0] > kParallelCosine) & ~(b[1] > kParallelCosine) & ~(b[2] > kParallelCosine);
    // As p3p.cpp: the same values as any order of comparisons where the lane is on the fast path.
    f.amax = max2(max2(a[0], a[1]), a[2]);
    const F amin = min2(min2(a[0], a[1]), a[2]);
    fast &= amin > kDegenerate * kDegenerate * f.amax;
    f.wide = wide_spread(f.amax, amin);
    const F n0 = norm2(f.x[0]), n1 = norm2(f.x[1]), n2 = norm2(f.x[2]);
    f.xmax2 = max2(max2(n0, n1), n2);
    fast &= amin > 1e-18 * f.xmax2;
    fast &= norm2(cross(e[0], e[1])) > kDegenerate * kDegenerate * a[0] * a[1];
    // relabel() of p3p.cpp: the pencil's a and b with the shortest edge first (edges (0 1 2),
    // (1 0 2) or (2 0 1)); the points keep their order.
    f.shortest = choice_of_first_max3(-a[0], -a[1], -a[2]);
    for (int k = 0; k < 3; ++k) f.ia[k] = 1 / a[k];
    const Choice3<Mk>& sh = f.shortest;
    const F pa[3] = {select3(sh, a[0], a[1], a[2]), select(sh.is0, a[1], a[0]),
                     select(sh.is0, a[2], select(sh.is1, a[2], a[1]))};
    const F pbv[3] = {select3(sh, b[0], b[1], b[2]), select(sh.is0, b[1], b[0]),
                      select(sh.is0, b[2], select(sh.is1, b[2], b[1]))};

    M3<F> D1, D2;
    conic_matrices(pa, pbv, D1, D2);
    F c[4];
    cubic_coefficients(pa, pbv, c);
    if (single && !get(fast, 0)) return false;
    for (int l = 0; l < N; ++l)
        if (!get(fast, l)) solve_one(y[l], x[l], out[l]);
    if (!any(fast)) return true;

    // The better conditioned of the cubic in gamma and the reversed one in mu = 1/gamma.
    const Mk forward = fabs(c[3]) >= fabs(c[0]);
    const F inv = 1 / select(forward, c[3], c[0]);
    const F ca = select(forward, c[2], c[1]) * inv, cb = select(forward, c[1], c[2]) * inv,
            cc = select(forward, c[0], c[3]) * inv;
    // cubic_root_closed_form, both of its cases.
    const DepressedCubicT<F> dc = depress_cubic(ca, cb, cc);
    const F p3 = dc.p * (1.0 / 3), half_Q = 0.5 * dc.Q;  // as cubic_root_closed_form
    const F disc = half_Q * half_Q + p3 * p3 * p3;
    const Mk one_real = disc > 0;
    // Each case computed only where a lane needs it, and each written once (a lane takes its
    // own case's value, so the same values as computing both).
    F u1{}, u3{};
    if (any(one_real & fast)) u1 = depressed_root_one_real(half_Q, p3, disc);
    if (any(~one_real & fast)) u3 = depressed_root_three_real(dc.p, dc.Q, p3);
    const F u = select(one_real, u1, u3);
    const F root = polish_cubic_root(dc.xi + dc.sign * u, ca, cb, cc);
    const F one = broadcast<F>(1.0);  // NOLINT
    // An exactly vanishing end coefficient, as p3p.cpp: c3 = 0 gives D0 = D2 (0 D1 + D2: the
    // same sum) and the tau quadratic on D1; else c0 = 0 gives D0 = D1, the quadratic on D2.
    const Mk c3_zero = c[3] == 0, c0_zero = ~c3_zero & (c[0] == 0);
    const F w1 = select(c3_zero, F{}, select(c0_zero, one, select(forward, one, root)));
    const F w2 = select(c3_zero, one, select(c0_zero, F{}, select(forward, root, one)));
    const Mk quadratic_on_d1 = c3_zero | (~c0_zero & select(forward, Mk(fabs(w2) > 1), Mk(fabs(w1) <= 1)));
    // The balance of p3p.cpp (s = 1 where the lane's spread is below 1e4: x * 1 is exact, so the
    // same values as the scalar solver's skipped scaling).
    const F bal[3] = {min2(pa[0], pa[1]), min2(pa[0], pa[2]), min2(pa[1], pa[2])};
    const F bmax = max2(max2(bal[0], bal[1]), bal[2]);
    const Mk balanced = bmax > 1e4 * min2(min2(bal[0], bal[1]), bal[2]);
    F s[3];
    for (int k = 0; k < 3; ++k) s[k] = select(balanced, sqrt(bal[k] / bmax), broadcast<F>(1.0));
    M3<F> D0, D;
    for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) {
            const F src = s[r] * s[col];
            D0(r, col) = (w1 * D1(r, col) + w2 * D2(r, col)) * src;
            D(r, col) = select(quadratic_on_d1, D1(r, col), D2(r, col)) * src;
        }
    V3<F> normals[2];
    Mk two_planes, no_planes;
    split_conic_lanes(D0, normals, two_planes, no_planes);

    // The frames (p3p.cpp): primary = longest edge, secondary = the first other one.
    f.primary = choice_of_first_max3(a[0], a[1], a[2]);
    {  // the shortest edge, or where it is the primary one (all equal) the first other one
        const Choice3<Mk>& p = f.primary;
        const Mk same = (sh.is0 & p.is0) | (sh.is1 & p.is1) | (~sh.is0 & ~sh.is1 & ~p.is0 & ~p.is1);
        f.secondary = {(same & ~p.is0) | (~same & sh.is0), (same & p.is0) | (~same & sh.is1)};
    }
    const V3<F> ep = select3(f.primary, e[0], e[1], e[2]), es = select3(f.secondary, e[0], e[1], e[2]);
    const V3<F> g3 = cross(ep, es);
    const F area2 = norm2(g3);
    const F ap = select3(f.primary, a[0], a[1], a[2]);
    f.inv_len_p = 1 / sqrt(ap);
    f.inv_a_p = f.inv_len_p * f.inv_len_p;
    f.inv_len_n = 1 / sqrt(area2);
    f.G[0] = ep * f.inv_len_p;
    f.G[2] = g3 * f.inv_len_n;
    f.G[2] = normalized(f.G[2] - f.G[0] * dot(f.G[2], f.G[0]));
    f.G[1] = cross(f.G[2], f.G[0]);
    f.x_sum = f.x[0] + f.x[1] + f.x[2];
    f.a_sum = a[0] + a[1] + a[2];

    // The looseness of p3p.cpp's tau quadratics.
    const F loose_num = select(two_planes, norm2(cross(normals[0], normals[1])) * pa[0], F{});
    const F loose_den = select(two_planes, norm2(normals[0]) * norm2(normals[1]) * f.amax, broadcast<F>(1.0));
    Candidates cand[N];
    const Mk live = fast & ~no_planes;
    plane_candidates(normals[0], D, live, pbv, f.a_sum, loose_num, loose_den, s, sh, cand);
    plane_candidates(normals[1], D, live & two_planes, pbv, f.a_sum, loose_num, loose_den, s, sh, cand);
    int rounds = 0;
    for (int l = 0; l < N; ++l) {
        if (get(fast, l)) *out[l].count = 0;
        rounds = cand[l].n > rounds ? cand[l].n : rounds;
    }
    if (single) rounds = (cand[0].n + 1) / 2;
    Kept<F> kept;
    for (int r = 0; r < rounds; ++r) {
        bool present[N];
        double Lc[3][N];
        for (int l = 0; l < N; ++l) {
            const Candidates& cl = cand[single ? 0 : l];
            const int k = single ? 2 * r + l : r;
            present[l] = cl.n > k;
            const Vec3& Ll = cl.L[present[l] ? k : 0];  // an absent lane repeats a value: harmless
            for (int c = 0; c < 3; ++c) Lc[c][l] = Ll[c];
        }
        const V3<F> L = {{LaneTraits<F>::make(Lc[0]), LaneTraits<F>::make(Lc[1]), LaneTraits<F>::make(Lc[2])}};
        finish_round(f, LaneTraits<F>::mask(present), L, out, kept, single);
    }
    for (int l = 0; l < N; ++l)
        if (get(fast, l) && out[l].status)
            *out[l].status = static_cast<std::uint8_t>(*out[l].count > 0 ? P3PStatus::ok : P3PStatus::no_solution);
    return true;
}

#if LAMBDATWIST_P3P_VIA_LANES
void solve_one(const double* y9, const double* x9, const Out& out) {
    const double* y[2] = {y9, y9};
    const double* x[2] = {x9, x9};
    const Out both[2] = {out, out};
    LaneJob job;
    job.single = true;
    if (solve_lanes<F2>(y, x, both, job)) return;
    // Input the quick checks turned away: its status, or the problem prepared as p3p() would.
    double yp[9], xp[9], scale = 1;
    const P3PStatus status = prepare_flat(y9, x9, yp, xp, &scale);
    *out.count = 0;
    if (out.status) *out.status = static_cast<std::uint8_t>(status);
    if (status != P3PStatus::ok) return;
    const double* const ypp[2] = {yp, yp};
    const double* const xpp[2] = {xp, xp};
    job.scale = &scale;
    job.points = x9;
    // Prepared input passes every quick check (unit bearings, points in range, and the checks
    // prepare made on the same values): no second fallback.
    if (!solve_lanes<F2>(ypp, xpp, both, job) && out.status)
        *out.status = static_cast<std::uint8_t>(P3PStatus::no_solution);
}
#endif

// Problems [begin, end) one at a time through the scalar solver.
void solve_scalar_range(const double* bearings, const double* points, int begin, int end, double* poses,
                        std::uint8_t* counts, std::uint8_t* statuses) {
    for (int i = begin; i < end; ++i)
        solve_one(bearings + 9 * i, points + 9 * i,
                  {poses + 4 * kPoseDoubles * i, counts + i, statuses ? statuses + i : nullptr});
}

int total_poses(const std::uint8_t* counts, int n) {
    int total = 0;
    for (int k = 0; k < n; ++k) total += counts[k];
    return total;
}

// Groups of N problems; the last n mod N go through the scalar solver.
template <class F>
LAMBDATWIST_INLINE void batch_lanes(const double* bearings, const double* points, int n, double* poses,
                                    std::uint8_t* counts, std::uint8_t* statuses) {
    constexpr int N = LaneTraits<F>::N;
    int i = 0;
    for (; i + N <= n; i += N) {
        const double* y[N];
        const double* x[N];
        Out out[N];
        for (int l = 0; l < N; ++l) {
            y[l] = bearings + 9 * (i + l), x[l] = points + 9 * (i + l);
            out[l] = {poses + 4 * kPoseDoubles * (i + l), counts + i + l, statuses ? statuses + i + l : nullptr};
        }
        solve_lanes<F>(y, x, out, LaneJob{});
    }
    solve_scalar_range(bearings, points, i, n, poses, counts, statuses);
}

// The loop, compiled once per instruction set: everything it calls on the hot path is inlined
// into it, so each copy is the whole solver in that ISA. Results are identical (no FMA).
#define LAMBDATWIST_BATCH_LOOP(name, attributes, F)                                                                \
    attributes void name(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts, \
                         std::uint8_t* statuses) {                                                                 \
        batch_lanes<F>(bearings, points, n, poses, counts, statuses);                                              \
    }

#if defined(__SSE2__) || defined(__wasm_simd128__) || defined(__ARM_NEON)
LAMBDATWIST_BATCH_LOOP(batch_loop_baseline, , F2)
#else
// No vector unit (the baseline wasm module): two lanes would be two scalar streams with the
// selects' extra work, slower than the scalar loop. Same results either way.
void batch_loop_baseline(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts,
                         std::uint8_t* statuses) {
    solve_scalar_range(bearings, points, 0, n, poses, counts, statuses);
}
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(__AVX2__) && \
    !defined(LAMBDATWIST_NO_AVX2)
// x86-64: SSE2 always; AVX2 (three-operand forms, one-instruction blends) where the CPU has it.
#define LAMBDATWIST_HAVE_AVX2_LOOP 1
LAMBDATWIST_BATCH_LOOP(batch_loop_avx2, __attribute__((target("avx2"))), F4)
#endif

}  // namespace

#ifdef LAMBDATWIST_HAVE_AVX2_LOOP
namespace {
// AVX2 where the CPU has it, unless the environment says LAMBDATWIST_FORCE_SSE2=1: then the
// SSE2 loop, so that tests (and measurements) can run it on an AVX2 host. Read once, at the
// first call of p3p_batch or p3p_batch_isa, and fixed for the process from then on.
bool use_avx2() {
    static const bool avx2 = [] {
        const char* force = std::getenv("LAMBDATWIST_FORCE_SSE2");
        return __builtin_cpu_supports("avx2") && !(force && std::strcmp(force, "1") == 0);
    }();
    return avx2;
}
}  // namespace
#endif

const char* p3p_batch_isa() {
#ifdef LAMBDATWIST_HAVE_AVX2_LOOP
    return use_avx2() ? "avx2" : "sse2";
#elif defined(__wasm_simd128__)
    return "wasm-simd128";
#elif defined(__AVX2__)
    return "avx2";
#elif defined(__SSE2__)
    return "sse2";
#else
    return "scalar";
#endif
}

int p3p_batch(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts,
              std::uint8_t* statuses) {
#ifdef LAMBDATWIST_HAVE_AVX2_LOOP
    (use_avx2() ? batch_loop_avx2 : batch_loop_baseline)(bearings, points, n, poses, counts, statuses);
#else
    batch_loop_baseline(bearings, points, n, poses, counts, statuses);
#endif
    return total_poses(counts, n);
}

#if LAMBDATWIST_P3P_VIA_LANES
int detail::p3p_via_lanes(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3], CameraPose poses[4],
                          P3PStatus* status) {
    double y9[9], x9[9], flat[4 * kPoseDoubles];
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) y9[3 * i + c] = bearings[i][c], x9[3 * i + c] = points[i][c];
    std::uint8_t count, st;
    solve_one(y9, x9, {flat, &count, &st});
    for (int k = 0; k < count; ++k) {
        const double* p = flat + k * kPoseDoubles;
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col) poses[k].R(row, col) = p[3 * row + col];
        poses[k].t = Eigen::Vector3d(p[9], p[10], p[11]);
        poses[k].q = Eigen::Vector4d(p[12], p[13], p[14], p[15]);
    }
    if (status) *status = static_cast<P3PStatus>(st);
    return count;
}
#endif

int detail::p3p_rt(const double y9[9], const double x9[9], PoseRt poses[4]) {
#if LAMBDATWIST_P3P_VIA_LANES
    double flat[4 * kPoseDoubles];
    std::uint8_t count;
    solve_one(y9, x9, {flat, &count, nullptr});
    for (int k = 0; k < count; ++k) {
        const double* p = flat + k * kPoseDoubles;
        for (int j = 0; j < 9; ++j) poses[k].R[j] = p[j];
        for (int j = 0; j < 3; ++j) poses[k].t[j] = p[9 + j];
    }
    return count;
#else
    Eigen::Vector3d y[3], x[3];
    for (int i = 0; i < 3; ++i) {
        y[i] = Eigen::Vector3d(y9[3 * i], y9[3 * i + 1], y9[3 * i + 2]);
        x[i] = Eigen::Vector3d(x9[3 * i], x9[3 * i + 1], x9[3 * i + 2]);
    }
    CameraPose found[4];
    const int count = p3p(y, x, found);
    for (int k = 0; k < count; ++k)
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) poses[k].R[3 * r + c] = found[k].R(r, c);
            poses[k].t[r] = found[k].t(r);
        }
    return count;
#endif
}

void detail::p3p_rt_pair(const double y9[2][9], const double x9[2][9], PoseRt poses[2][4], int counts[2]) {
#if defined(__SSE2__) || defined(__wasm_simd128__) || defined(__ARM_NEON)
    double flat[2][4 * kPoseDoubles];
    std::uint8_t count[2];
    const double* const y[2] = {y9[0], y9[1]};
    const double* const x[2] = {x9[0], x9[1]};
    const Out out[2] = {{flat[0], &count[0], nullptr}, {flat[1], &count[1], nullptr}};
    solve_lanes<F2>(y, x, out, LaneJob{});
    for (int k = 0; k < 2; ++k) {
        counts[k] = count[k];
        for (int c = 0; c < count[k]; ++c) {
            const double* p = flat[k] + c * kPoseDoubles;
            for (int j = 0; j < 9; ++j) poses[k][c].R[j] = p[j];
            for (int j = 0; j < 3; ++j) poses[k][c].t[j] = p[9 + j];
        }
    }
#else
    for (int k = 0; k < 2; ++k) counts[k] = p3p_rt(y9[k], x9[k], poses[k]);
#endif
}

int p3p_batch_scalar(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts,
                     std::uint8_t* statuses) {
    solve_scalar_range(bearings, points, 0, n, poses, counts, statuses);
    return total_poses(counts, n);
}

}  // namespace lambdatwist
