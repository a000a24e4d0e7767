// The C ABI of the production wasm module (what init() loads), its P3P part: thin wrappers over
// the solver and the batch solver (the robust estimator's are in robust_wasm.cpp, the
// evaluation code's in lambdatwist_eval_wasm.cpp).
//
// Every array crosses as a pointer into the module's memory, allocated once by the JS side
// with lt_alloc and reused (wasm_memory.cpp). Layouts:
//   problem: 18 float64 = bearings y1 y2 y3 (9), then points x1 x2 x3 (9)
//   pose:    19 float64 = R (9, row-major), t (3), q (4, w first), camera centre (3)
#include <cstdint>

#include "lambdatwist/p3p.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

// One problem at `problem` (18 doubles); up to 4 poses written to `poses_out` (76 doubles).
LT_EXPORT std::int32_t lt_p3p(const double* problem, double* poses_out) {
    // Through the batch's one-at-a-time path: the same poses as p3p(), and one copy of the
    // argument loading and pose encoding in the module.
    std::uint8_t count, status;
    p3p_batch_scalar(problem, problem + 9, 1, poses_out, &count, &status);
    return count | (status << 4);
}

// n problems: bearings (9 n), points (9 n); poses_out (76 n, problem i's pose k at
// (4 i + k) 19); counts (n bytes), statuses (n bytes). Returns the total number of poses.
// lt_p3p_batch runs two problems per SIMD vector (p3p_batch); lt_p3p_batch_scalar one at a time
// (p3p_batch_scalar): the same output bit for bit, kept for the benchmark's comparison.
LT_EXPORT std::int32_t lt_p3p_batch(const double* bearings, const double* points, std::int32_t n, double* poses_out,
                                    std::uint8_t* counts, std::uint8_t* statuses) {
    return p3p_batch(bearings, points, n, poses_out, counts, statuses);
}
LT_EXPORT std::int32_t lt_p3p_batch_scalar(const double* bearings, const double* points, std::int32_t n,
                                           double* poses_out, std::uint8_t* counts, std::uint8_t* statuses) {
    return p3p_batch_scalar(bearings, points, n, poses_out, counts, statuses);
}
