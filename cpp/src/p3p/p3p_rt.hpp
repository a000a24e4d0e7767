// The solver as the robust layer calls it (ransac.cpp, planar/p4p.cpp): flat arrays in, the
// hot loops' pose form (PoseRt) out. Defined in p3p_batch.cpp.
#pragma once

#include "math/pose_rt.hpp"

namespace lambdatwist::detail {

// p3p() with the default options on flat arrays, for the robust estimator: y9 the three
// bearings, x9 the three points; returns the number of poses, written as R and t. The same
// poses as p3p(); in the SIMD wasm module straight from the lanes' own layout (no Eigen poses
// in between, and no memcpy call per pose), which keeps RANSAC's P3P calls about as fast there
// as the scalar solver's (docs/benchmarks.md, "Robust estimator and planar solvers: measurements").
int p3p_rt(const double y9[9], const double x9[9], PoseRt poses[4]);
// Two problems at once (two per SIMD vector where there is a vector unit: the batch solver's
// lanes, natively SSE2 and wasm simd128; else two p3p_rt calls): problem k's poses at
// poses[k], their number at counts[k]. The same poses as p3p_rt on each.
void p3p_rt_pair(const double y9[2][9], const double x9[2][9], PoseRt poses[2][4], int counts[2]);

}  // namespace lambdatwist::detail
