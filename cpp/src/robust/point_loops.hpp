// The loops over every point of a problem: RANSAC's MSAC score and inlier mask, LM's robust
// cost and normal equations. They are the robust estimator's hot code, so they live in their
// own file and are never inlined: the wasm build compiles this file for speed and the code
// around the loops, which runs once per hypothesis or per call, for size (wasm/build.mjs).
#pragma once

#include <cstdint>

#include "lambdatwist/robust_pose.hpp"
#include "math/vec3.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist::detail {

// rho(e^2) and its IRLS weight rho'(e^2), T = threshold^2.
double robust_cost(RobustLoss loss, double e2, double T);
double robust_weight(RobustLoss loss, double e2, double T);

// MSAC: sum of min(e^2, T) with T = threshold^2, stopping early once above `stop_above`;
// *inliers counts the points with e^2 < T (only meaningful when the sum was not cut short).
LAMBDATWIST_NOINLINE double msac_score(const PnPProblem& pb, const PoseRt& P, double T, double stop_above,
                                       int* inliers);

// active[i] = 1 where e^2 < T; returns the count.
LAMBDATWIST_NOINLINE int mark_inliers(const PnPProblem& pb, const PoseRt& P, double T, std::uint8_t* active);

// Total robust cost of a pose over the active points (all if active is null; behind the
// camera: rho at 1e4 T).
LAMBDATWIST_NOINLINE double total_cost(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T,
                                       const std::uint8_t* active);

// The IRLS normal equations at P over the active points: H (6 x 6, row-major, upper triangle
// only) and g, both zeroed first; columns (w, v) as in error_rows.
LAMBDATWIST_NOINLINE void normal_equations(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T,
                                           const std::uint8_t* active, double H[36], double g[6]);

}  // namespace lambdatwist::detail
