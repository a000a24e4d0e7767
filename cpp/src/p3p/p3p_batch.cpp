// The batch solver: several problems per vector of float64 (F2 or F4, lanes.hpp).
//
// Every lane performs exactly the operations of the scalar solver (p3p.cpp) in the same order,
// with branches turned into per-lane selects, so it returns the same poses bit for bit: every
// step is a template the scalar code instantiates too (solve_steps.hpp, p3p_steps.hpp,
// cubic.hpp, lambda_refine.hpp, candidate_lanes.hpp, vec3.hpp). Problems the fast path does not take (bad input, or input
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
#include "p3p/solve_steps.hpp"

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
//
// It takes the outputs as three pointers, not as an Out: its callers build their Out with three
// 32-bit stores in wasm, and the copy of an Out it would make is one 64-bit load of two of them,
// which the store buffer cannot forward; so it waits until the stores before it (the last
// problem's poses) are written.
#if LAMBDATWIST_P3P_VIA_LANES
void solve_one(const double* y9, const double* x9, double* poses_out, std::uint8_t* count_out,
               std::uint8_t* status_out);
#else
void solve_one(const double* y9, const double* x9, double* poses_out, std::uint8_t* count_out,
               std::uint8_t* status_out) {
    const Out out = {poses_out, count_out, status_out};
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

// Candidate Lambdas (scaled onto Eq. 4, not yet refined) of one problem, in the scalar order.
struct Candidates {
    int n = 0;
    // Every lane writes each of its (at most four: two planes, two roots) roots at L[n] and
    // counts only the valid ones, so the k-th write lands at n <= k <= 3.
    Vec3 L[4];
};

// The tau quadratic of one plane for every lane (solve_steps.hpp); appends each lane's candidates.
template <class F, class Mk>
LAMBDATWIST_WASM_OUTLINE void plane_candidates(const V3<F>& n, const M3<F>& D, Mk active, const F pb[3], F a_sum,
                                               F loose_num, F loose_den, const F s[3], const Choice3<Mk>& shortest,
                                               Candidates cand[]) {
    const PlaneQuadratic<F> q = plane_quadratic(n, D);
    active &= q.solvable;
    if (!any(active)) return;
    F taus[2];
    Mk has[2];
    quadratic_roots(q.A, q.B, q.C, discriminant(q.A, q.B, q.C), loose_num, loose_den, active, taus, has);
    for (int r = 0; r < 2; ++r) {
        Mk ok = has[r];  // tested once, with the point's own tests: one branch on the data per root
        const V3<F> mu = plane_point(q, taus[r], ok);
        if (!any(ok)) continue;
        const V3<F> L = candidate_lambda(mu, s, pb, a_sum, shortest);
        for (int l = 0; l < LaneTraits<F>::N; ++l) {  // no branch: whether a lane has a root is data
            cand[l].L[cand[l].n] = lane(L, l);
            cand[l].n += get(ok, l);
        }
    }
}

// One problem in both lanes of F2 (every value the same in both): both planes' tau quadratics in
// one pass, the first plane in lane 0 and the second in lane 1 (where there is one), and their
// candidates in the scalar order, the first plane's before the second's, in cand[0].
template <class F, class Mk>
LAMBDATWIST_INLINE void single_problem_candidates(const V3<F> normals[2], const M3<F>& D, Mk live, Mk two_planes,
                                                  const F pb[3], F a_sum, F loose_num, F loose_den, const F s[3],
                                                  const Choice3<Mk>& shortest, Candidates cand[]) {
    if constexpr (LaneTraits<F>::N == 2) {
        V3<F> n;
        for (int c = 0; c < 3; ++c) n[c] = __builtin_shufflevector(normals[0][c], normals[1][c], 0, 3);
        const Mk active = __builtin_shufflevector(live, live & two_planes, 0, 3);
        plane_candidates(n, D, active, pb, a_sum, loose_num, loose_den, s, shortest, cand);
        for (int k = 0; k < cand[1].n; ++k) cand[0].L[cand[0].n + k] = cand[1].L[k];
        cand[0].n += cand[1].n;
    }
}

// The problem data the per-solution stage needs, every lane.
template <class F>
struct Frame : LaneProblem<F>, WorldFrame<F> {
    using Mk = typename LaneTraits<F>::Mask;
    Choice3<Mk> shortest;  // the shortest edge (the pencil's a12)
    F a_sum, xmax2, amax;
    V3<F> x_sum;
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
    const V3<F> zp = element(f.primary, res.z), zs = element(f.secondary, res.z);
    const F rp = element(f.primary, res.r);
    M3<F>& R = kept.R[round];
    V3<F> t, f1, f3;
    active &= candidate_pose(zp, zs, rp, f.inv_len_p, f.inv_a_p, f.inv_len_n, f.G, f.y, L, f.x_sum, R, t, f1, f3);
    active &= isfinite(t[0] + t[1] + t[2]);  // finite t means finite R (p3p.cpp)
    // Duplicates of a pose the lane kept in an earlier round (the scalar check, both lanes at once);
    // one problem in both lanes: of a pose either lane kept (|a - b| = |b - a|, so the lanes
    // swapped give the same sums).
    for (int k = 0; k < round; ++k) {
        if (!any(kept.kept[k] & active) && !single) continue;
        active &= ~(kept.kept[k] & (rotation_distance(kept.R[k], R) <= kDuplicateRotation));
        if constexpr (N == 2) {
            if (!single) continue;
            M3<F> swapped;
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) swapped(row, col) = swap_lanes(kept.R[k](row, col));
            active &= ~(swap_lanes(kept.kept[k]) & (rotation_distance(swapped, R) <= kDuplicateRotation));
        }
    }
    if (!any(active)) return;
    // The depth checks of p3p.cpp, per lane (rare): on the pose as returned where
    // needs_depth_check says so, and for rescaled input on the caller's points.
    const Mk recheck = active & needs_depth_check(L, f.xmax2, f.amax);
    const bool rescaled = f.points && f.scale != 1;
    if (any(recheck) || rescaled) {
        for (int l = 0; l < N; ++l) {
            if (!get(active, l)) continue;
            const Mat3 Rl = lane(R, l);
            const Vec3 tl = lane(t, l);
            const Vec3 yl[3] = {lane(f.y[0], l), lane(f.y[1], l), lane(f.y[2], l)};
            bool keep = true;
            if (get(recheck, l)) {
                const Vec3 xl[3] = {lane(f.x[0], l), lane(f.x[1], l), lane(f.x[2], l)};
                keep = depths_clear(Rl, tl, xl, yl, get(f.xmax2, l));
            }
            if (keep && rescaled) {
                const double* p = f.points;
                const Vec3 input[3] = {{{p[0], p[1], p[2]}}, {{p[3], p[4], p[5]}}, {{p[6], p[7], p[8]}}};
                keep = in_front_of_input(Rl, tl * f.scale, input, yl);  // t_out: the product t * scale below
            }
            if (!keep) clear_lane(active, l);
        }
    }
    t = t * f.scale;  // t_out of p3p.cpp (times 1, exact, where the input was not rescaled)
    if constexpr (N == 2) {
        // One problem: candidate 2r + 1 against 2r, kept in this round (the scalar check's sum).
        if (single && get(active, 0) && get(active, 1) &&
            rotation_distance(lane(R, 0), lane(R, 1)) <= kDuplicateRotation)
            clear_lane(active, 1);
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
        fast &= bearing_in_range(n2);
        f.y[i] = job.scale ? b : b * inv_sqrt_near_one(n2);  // prepared bearings are unit already
        f.x[i] = load3<F>(x, 3 * i);
    }
    V3<F> e[3];
    F* a = f.a;
    triangle_edges(f.x, e, a);
    fast &= points_in_range(a);
    F* b = f.b;
    bearing_cosines(f.y, b);
    fast &= ~parallel_bearings(b);
    const Extent<F> extent = triangle_extent(a, f.x);
    fast &= separated_points(extent);
    f.amax = extent.amax, f.xmax2 = extent.xmax2;
    f.wide = wide_spread(extent.amax, extent.amin);
    fast &= non_collinear(e, a);
    // relabel() of p3p.cpp: the pencil's a and b with the shortest edge first; the points keep
    // their order.
    f.shortest = choice_of_first_max3(-a[0], -a[1], -a[2]);
    for (int k = 0; k < 3; ++k) f.ia[k] = 1 / a[k];
    const Choice3<Mk>& sh = f.shortest;
    F pa[3], pbv[3];
    pencil_labels(a, b, sh, pa, pbv);

    M3<F> D1, D2;
    conic_matrices(pa, pbv, D1, D2);
    F c[4];
    cubic_coefficients(pa, pbv, c);
    if (single && !get(fast, 0)) return false;
    for (int l = 0; l < N; ++l)
        if (!get(fast, l)) solve_one(y[l], x[l], out[l].poses, out[l].count, out[l].status);
    if (!any(fast)) return true;

    F monic[3];
    const Mk forward = monic_pencil_cubic(c, monic);
    const F root = cubic_root_closed_form(monic[0], monic[1], monic[2], fast);
    const PencilMember<F> member = pencil_member(c, forward, root);
    F s[3];
    const Mk balanced = balance_scales(pa, s);
    M3<F> D0, D_buffer;
    pencil_member_conic(D1, D2, member, s, balanced, D0);
    const M3<F>& D = tau_conic(D1, D2, member, s, balanced, D_buffer);
    V3<F> normals[2];
    Mk two_planes, no_planes;
    split_conic(D0, normals, two_planes, no_planes);
    world_frame(e, a, sh, f);
    f.x_sum = f.x[0] + f.x[1] + f.x[2];
    f.a_sum = a[0] + a[1] + a[2];

    // The looseness of p3p.cpp's tau quadratics.
    F loose_num, loose_den;
    looseness(normals, two_planes, pa[0], f.amax, loose_num, loose_den);
    Candidates cand[N];
    const Mk live = fast & ~no_planes;
    if (single) {
        single_problem_candidates(normals, D, live, two_planes, pbv, f.a_sum, loose_num, loose_den, s, sh, cand);
    } else {
        plane_candidates(normals[0], D, live, pbv, f.a_sum, loose_num, loose_den, s, sh, cand);
        plane_candidates(normals[1], D, live & two_planes, pbv, f.a_sum, loose_num, loose_den, s, sh, cand);
    }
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
void solve_one(const double* y9, const double* x9, double* poses_out, std::uint8_t* count_out,
               std::uint8_t* status_out) {
    const double* y[2] = {y9, y9};
    const double* x[2] = {x9, x9};
    const Out out = {poses_out, count_out, status_out};
    const Out both[2] = {out, out};
    LaneJob job;
    job.single = true;
    if (solve_lanes<F2>(y, x, both, job)) return;
    // Input the quick checks turned away: its status, or the problem prepared as p3p() would.
    double yp[9], xp[9], scale = 1;
    const P3PStatus input = prepare_flat(y9, x9, yp, xp, &scale);
    *count_out = 0;
    if (status_out) *status_out = static_cast<std::uint8_t>(input);
    if (input != P3PStatus::ok) return;
    const double* const ypp[2] = {yp, yp};
    const double* const xpp[2] = {xp, xp};
    job.scale = &scale;
    job.points = x9;
    // Prepared input passes every quick check (unit bearings, points in range, and the checks
    // prepare made on the same values): no second fallback.
    if (!solve_lanes<F2>(ypp, xpp, both, job) && status_out)
        *status_out = static_cast<std::uint8_t>(P3PStatus::no_solution);
}
#endif

// Problems [begin, end) one at a time through the scalar solver.
void solve_scalar_range(const double* bearings, const double* points, int begin, int end, double* poses,
                        std::uint8_t* counts, std::uint8_t* statuses) {
    for (int i = begin; i < end; ++i)
        solve_one(bearings + 9 * i, points + 9 * i, poses + 4 * kPoseDoubles * i, counts + i,
                  statuses ? statuses + i : nullptr);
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
    solve_one(y9, x9, flat, &count, &st);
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
    solve_one(y9, x9, flat, &count, nullptr);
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
