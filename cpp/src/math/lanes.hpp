// Two float64 lanes: the vector type of the batch solver. GCC/Clang vector extensions give the
// arithmetic; a few intrinsics fill what they lack (sqrt). Compiles to SSE2 on x86-64,
// wasm_simd128 with -msimd128, and to plain scalar code anywhere else (the baseline wasm).
// Each lane rounds exactly like the scalar double code (IEEE +, -, *, /, sqrt; no FMA, since
// every build here is compiled with -ffp-contract=off), so a lane reproduces the scalar solver
// bit for bit when it performs the same operations.
#pragma once

#include <cmath>
#include <cstdint>

#include "math/portable_math.hpp"

#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif
// Whether p3p() refines and builds its candidate poses, and makes its quaternions, two at a time
// in F2 lanes (candidate_lanes.hpp): on x86-64 (SSE2), where that makes p3p() faster natively.
// Not in wasm, where the lanes' code makes the SIMD module larger for no time difference
// measurable from JS; nor where F2 is plain scalar code (the baseline). The figures:
// docs/benchmarks.md, "P3P solver: speed".
#if defined(__SSE2__) && !defined(__wasm__)
#define LAMBDATWIST_CANDIDATE_LANES 1
#else
#define LAMBDATWIST_CANDIDATE_LANES 0
#endif

// Whether p3p() itself runs on the batch solver's lanes (p3p_batch.cpp: one problem in both
// lanes of F2, its candidate roots two per round): in the SIMD wasm module, where the scalar
// solver would otherwise be a second copy of the whole solver beside the batch's (docs/design.md,
// "Module size"). The same poses bit for bit either way (tests/node/native-equivalence,
// tests/node/hostile-equivalence). Natively p3p() stays the scalar code: on the lanes it is no
// faster there.
#if defined(__wasm_simd128__)
#define LAMBDATWIST_P3P_VIA_LANES 1
#else
#define LAMBDATWIST_P3P_VIA_LANES 0
#endif

// Pieces of the lanes' solver that are called more than once (or per lane, which the compiler
// unrolls into one copy per lane): out of line in the SIMD wasm module, for its size (the one
// copy of the solver there). Natively always inlined: an F4 function out of line has no
// target("avx2") of its own, and its 256-bit arguments would travel by another ABI than its
// AVX2 caller passes them (gcc's -Wpsabi).
#if LAMBDATWIST_P3P_VIA_LANES
#define LAMBDATWIST_WASM_OUTLINE __attribute__((noinline))
#elif defined(__GNUC__) || defined(__clang__)
#define LAMBDATWIST_WASM_OUTLINE inline __attribute__((always_inline))
#else
#define LAMBDATWIST_WASM_OUTLINE inline
#endif

#if defined(__GNUC__) || defined(__clang__)
#define LAMBDATWIST_LANE_INLINE inline __attribute__((always_inline))
#else
#define LAMBDATWIST_LANE_INLINE inline
#endif

namespace lambdatwist::detail {

typedef double F2 __attribute__((vector_size(16)));
typedef std::int64_t M2 __attribute__((vector_size(16)));  // lane masks: all ones or zero

LAMBDATWIST_LANE_INLINE F2 splat(double a) { return F2{a, a}; }

LAMBDATWIST_LANE_INLINE F2 sqrt(F2 a) {
#if defined(__wasm_simd128__)
    return (F2)wasm_f64x2_sqrt((v128_t)a);
#elif defined(__SSE2__)
    return (F2)_mm_sqrt_pd((__m128d)a);
#else
    return F2{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}

// m ? a : b, per lane: one instruction where the target has one (wasm bitselect; the vector
// ternary lets GCC/Clang emit blendv in the AVX2 copy of the batch loop).
LAMBDATWIST_LANE_INLINE F2 select(M2 m, F2 a, F2 b) {
#if defined(__wasm_simd128__)
    return (F2)wasm_v128_bitselect((v128_t)a, (v128_t)b, (v128_t)m);
#else
    return m ? a : b;
#endif
}
// Masks through the same code (a bit pattern either way). Not the other way round: GCC's SSE2
// lowering of the int64 ternary costs the batch many more instructions per problem.
LAMBDATWIST_LANE_INLINE M2 select(M2 m, M2 a, M2 b) { return (M2)select(m, (F2)a, (F2)b); }
// a < b ? a : b and a > b ? a : b, per lane: wasm's pmin/pmax compute exactly these (one
// instruction each, against a compare and a bitselect).
LAMBDATWIST_LANE_INLINE F2 min2(F2 a, F2 b) {
#if defined(__wasm_simd128__)
    return (F2)wasm_f64x2_pmin((v128_t)b, (v128_t)a);
#else
    return select(a < b, a, b);
#endif
}
LAMBDATWIST_LANE_INLINE F2 max2(F2 a, F2 b) {
#if defined(__wasm_simd128__)
    return (F2)wasm_f64x2_pmax((v128_t)b, (v128_t)a);
#else
    return select(a > b, a, b);
#endif
}
LAMBDATWIST_LANE_INLINE F2 fabs(F2 a) {
#if defined(__wasm_simd128__)
    return (F2)wasm_f64x2_abs((v128_t)a);
#else
    return (F2)((M2)a & M2{INT64_MAX, INT64_MAX});
#endif
}
LAMBDATWIST_LANE_INLINE F2 copysign(F2 magnitude, F2 sign) {
    const M2 s = (M2)sign & M2{INT64_MIN, INT64_MIN};
    return (F2)(((M2)magnitude & M2{INT64_MAX, INT64_MAX}) | s);
}
LAMBDATWIST_LANE_INLINE bool any(M2 m) {
#if defined(__wasm_simd128__)
    return wasm_v128_any_true((v128_t)m);
#elif defined(__SSE2__)
    return _mm_movemask_pd((__m128d)m) != 0;
#else
    return (m[0] | m[1]) != 0;
#endif
}
LAMBDATWIST_LANE_INLINE bool all(M2 m) {
#if defined(__wasm_simd128__)
    return wasm_i64x2_all_true((v128_t)m);
#elif defined(__SSE2__)
    return _mm_movemask_pd((__m128d)m) == 3;
#else
    return (m[0] & m[1]) != 0;
#endif
}
// Per lane: finite (neither NaN nor an infinity).
LAMBDATWIST_LANE_INLINE M2 isfinite(F2 a) { return fabs(a) < splat(INFINITY); }
LAMBDATWIST_LANE_INLINE M2 lnot(M2 m) { return ~m; }

// Four lanes in one 256-bit vector, for the AVX2 copy of the batch loop on x86-64 only (its
// helpers are plain vector code, inlined into a target("avx2") function and compiled there; they
// are never called out of line, so GCC's -Wpsabi note about 256-bit arguments does not apply:
// the build passes -Wno-psabi).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LAMBDATWIST_HAVE_F4 1
typedef double F4 __attribute__((vector_size(32)));
typedef std::int64_t M4 __attribute__((vector_size(32)));
LAMBDATWIST_LANE_INLINE F4 select(M4 m, F4 a, F4 b) { return m ? a : b; }
LAMBDATWIST_LANE_INLINE M4 select(M4 m, M4 a, M4 b) { return m ? a : b; }
LAMBDATWIST_LANE_INLINE F4 min2(F4 a, F4 b) { return select(a < b, a, b); }
LAMBDATWIST_LANE_INLINE F4 max2(F4 a, F4 b) { return select(a > b, a, b); }
LAMBDATWIST_LANE_INLINE F4 sqrt(F4 a) { return F4{std::sqrt(a[0]), std::sqrt(a[1]), std::sqrt(a[2]), std::sqrt(a[3])}; }
LAMBDATWIST_LANE_INLINE F4 fabs(F4 a) { return (F4)((M4)a & M4{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX}); }
LAMBDATWIST_LANE_INLINE F4 copysign(F4 magnitude, F4 sign) {
    const M4 s = (M4)sign & M4{INT64_MIN, INT64_MIN, INT64_MIN, INT64_MIN};
    return (F4)(((M4)magnitude & M4{INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX}) | s);
}
LAMBDATWIST_LANE_INLINE M4 isfinite(F4 a) { return fabs(a) < INFINITY; }
LAMBDATWIST_LANE_INLINE bool any(M4 m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
LAMBDATWIST_LANE_INLINE bool all(M4 m) { return (m[0] & m[1] & m[2] & m[3]) != 0; }
LAMBDATWIST_LANE_INLINE M4 lnot(M4 m) { return ~m; }
#endif

// portable_cbrt(x, 1) of every lane at once, for normal positive x (the case of the cubic's
// one-real-root branch; anything else goes lane by lane through portable_cbrt). The same
// operations: x = m 2^e with m in [1, 2), r = e mod 3 (= E mod 3 for the biased exponent E,
// since 1023 = 3 * 341), the quartic times cbrt(2^r), one Halley step, times 2^((e - r) / 3).
// floor(E / 3) = (E * 0xAAAB) >> 17, exact for E < 2^16.
template <class F, class M>
LAMBDATWIST_LANE_INLINE F rough_cbrt_normal(F x) {
    const M bits = (M)x;
    const M E = bits >> 52;
    const M q = (E * 0xAAAB) >> 17;
    const M r = E - 3 * q;
    const F m = (F)((bits & 0x000fffffffffffffll) | (1023ll << 52));
    const M r0 = r == 0, r1 = r == 1;
    const F one = m - m + 1;  // 1 in every lane
    const F cbrt2r = select(r0, one, select(r1, one * 1.2599210498948731648, one * 1.5874010519681994748));
    const F pow2r = select(r0, one, select(r1, one * 2, one * 4));
    F y = (0.5087615970476 + m * (0.7135247780406455 +
                                  m * (-0.2962150272963619 + m * (0.08428153909241541 - 0.010331381302387555 * m)))) *
          cbrt2r;
    const F mr = m * pow2r;
    const F y3 = y * y * y;
    y = y * (y3 + 2.0 * mr) / (2.0 * y3 + mr);
    return y * (F)((682 + q) << 52);
}

// Lane access, the same for every width.
LAMBDATWIST_LANE_INLINE double get(F2 v, int l) { return v[l]; }

LAMBDATWIST_LANE_INLINE bool get(M2 m, int l) { return m[l] != 0; }

LAMBDATWIST_LANE_INLINE void put(F2& v, int l, double x) { v[l] = x; }

LAMBDATWIST_LANE_INLINE void clear_lane(M2& m, int l) { m[l] = 0; }

template <class F>
struct LaneTraits;
// One lane: the scalar solver's type, for the steps written once for every lane type.
template <>
struct LaneTraits<double> {
    static constexpr int N = 1;
    using Mask = bool;
};
template <>
struct LaneTraits<F2> {
    static constexpr int N = 2;
    using Mask = M2;
    LAMBDATWIST_LANE_INLINE static F2 make(const double* v) { return F2{v[0], v[1]}; }
    LAMBDATWIST_LANE_INLINE static M2 mask(const bool* b) { return M2{b[0] ? -1 : 0, b[1] ? -1 : 0}; }
};
#ifdef LAMBDATWIST_HAVE_F4
LAMBDATWIST_LANE_INLINE double get(F4 v, int l) { return v[l]; }
LAMBDATWIST_LANE_INLINE bool get(M4 m, int l) { return m[l] != 0; }
LAMBDATWIST_LANE_INLINE void put(F4& v, int l, double x) { v[l] = x; }
LAMBDATWIST_LANE_INLINE void clear_lane(M4& m, int l) { m[l] = 0; }
template <>
struct LaneTraits<F4> {
    static constexpr int N = 4;
    using Mask = M4;
    LAMBDATWIST_LANE_INLINE static F4 make(const double* v) { return F4{v[0], v[1], v[2], v[3]}; }
    LAMBDATWIST_LANE_INLINE static M4 mask(const bool* b) {
        return M4{b[0] ? -1 : 0, b[1] ? -1 : 0, b[2] ? -1 : 0, b[3] ? -1 : 0};
    }
};
#endif

// The same for every lane type (F2, F4); double has its scalar versions (p3p_common.hpp,
// cubic.hpp), which overload resolution prefers.
// 1/sqrt(s), s near 1: the scalar inv_sqrt_near_one per lane, its root and division only when a
// lane needs them (rare: unit-length input is the rule).
template <class F, class M = typename LaneTraits<F>::Mask>
LAMBDATWIST_LANE_INLINE F inv_sqrt_near_one(F s) {
    const F d = s - 1;
    const M near = fabs(d) < 1e-6;
    const F series = 1 - 0.5 * d * (1 - 0.75 * d);
    if (all(near)) return series;
    return select(near, series, 1 / sqrt(s));
}
// portable_cbrt(x, 1) per lane: all lanes at once when every one is normal and positive.
template <class F, class M = typename LaneTraits<F>::Mask>
LAMBDATWIST_LANE_INLINE F rough_cbrt(F a) {
    if (all((a >= 2.2250738585072014e-308) & (a < INFINITY))) return rough_cbrt_normal<F, M>(a);
    F r = a;
    for (int l = 0; l < LaneTraits<F>::N; ++l) put(r, l, portable_cbrt(get(a, l), 1));
    return r;
}

}  // namespace lambdatwist::detail
