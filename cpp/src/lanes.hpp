// Two float64 lanes: the vector type of the batch solver. GCC/Clang vector extensions give the
// arithmetic; a few intrinsics fill what they lack (sqrt). Compiles to SSE2 on x86-64,
// wasm_simd128 with -msimd128, and to plain scalar code anywhere else (the baseline wasm).
// Each lane rounds exactly like the scalar double code (IEEE +, -, *, /, sqrt; no FMA, since
// every build here is compiled with -ffp-contract=off), so a lane reproduces the scalar solver
// bit for bit when it performs the same operations.
#pragma once

#include <cmath>
#include <cstdint>

#include "portable_math.hpp"

#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace lambdatwist::detail {

typedef double F2 __attribute__((vector_size(16)));
typedef std::int64_t M2 __attribute__((vector_size(16)));  // lane masks: all ones or zero

inline F2 splat(double a) { return F2{a, a}; }
inline F2 lanes(double a, double b) { return F2{a, b}; }

inline F2 sqrt(F2 a) {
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
inline F2 select(M2 m, F2 a, F2 b) {
#if defined(__wasm_simd128__)
    return (F2)wasm_v128_bitselect((v128_t)a, (v128_t)b, (v128_t)m);
#else
    return m ? a : b;
#endif
}
inline M2 select(M2 m, M2 a, M2 b) {
#if defined(__wasm_simd128__)
    return (M2)wasm_v128_bitselect((v128_t)a, (v128_t)b, (v128_t)m);
#else
    return m ? a : b;
#endif
}
inline F2 fabs(F2 a) {
#if defined(__wasm_simd128__)
    return (F2)wasm_f64x2_abs((v128_t)a);
#else
    return (F2)((M2)a & M2{INT64_MAX, INT64_MAX});
#endif
}
inline F2 copysign(F2 magnitude, F2 sign) {
    const M2 s = (M2)sign & M2{INT64_MIN, INT64_MIN};
    return (F2)(((M2)magnitude & M2{INT64_MAX, INT64_MAX}) | s);
}
inline F2 rough_cbrt(F2 a) { return F2{portable_cbrt(a[0], 1), portable_cbrt(a[1], 1)}; }
inline bool any(M2 m) {
#if defined(__wasm_simd128__)
    return wasm_v128_any_true((v128_t)m);
#elif defined(__SSE2__)
    return _mm_movemask_pd((__m128d)m) != 0;
#else
    return (m[0] | m[1]) != 0;
#endif
}
inline bool all(M2 m) {
#if defined(__wasm_simd128__)
    return wasm_i64x2_all_true((v128_t)m);
#elif defined(__SSE2__)
    return _mm_movemask_pd((__m128d)m) == 3;
#else
    return (m[0] & m[1]) != 0;
#endif
}
// 1/sqrt(s), s near 1: the scalar inv_sqrt_near_one of p3p_common.hpp, per lane.
// The root and division only when a lane needs them (rare: unit-length input is the rule).
inline F2 inv_sqrt_near_one(F2 s) {
    const F2 d = s - 1;
    const M2 near = fabs(d) < 1e-6;
    const F2 series = 1 - 0.5 * d * (1 - 0.75 * d);
    if (all(near)) return series;
    return select(near, series, 1 / sqrt(s));
}
// Per lane: finite (neither NaN nor an infinity).
inline M2 isfinite(F2 a) { return fabs(a) < splat(INFINITY); }

}  // namespace lambdatwist::detail
