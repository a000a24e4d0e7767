// Robust Levenberg-Marquardt on the pose manifold: R <- Exp([w]x) R, t <- t + v, analytic
// Jacobians (pnp_problem.hpp), IRLS weights of the chosen loss with the threshold as scale.
#pragma once

#include "robust/point_loops.hpp"

namespace lambdatwist::detail {

struct LMSettings {
    int max_iterations = 50;
    double threshold = 4;  // the loss's scale, in the problem's error units
    RobustLoss loss = RobustLoss::truncated;
    // Converged: a step below sqrt(step_tolerance2) (rotation, rad; translation relative to
    // 1 + |t|), or a relative cost decrease at or below decrease_tolerance, or one whose
    // geometric tail (the decreases to come, extrapolated from the last two) is. The defaults
    // are rounding level.
    double step_tolerance2 = 1e-28;
    double decrease_tolerance = 1e-14;
};

// R <- Exp([w]x) R, t <- t + v for delta = (w, v); the exponential map from + - * / sqrt only.
void apply_update(const double delta[6], PoseRt* P);

// Refines *pose in place on the points with active[i] != 0 (all if active is null); returns
// the number of iterations it ran.
//
// last_H (if given) gets the Gauss-Newton matrix J^T J (weighted by the loss; 6 x 6, row-major)
// of the last iteration, at the returned pose or, when the last step stopped for too small a
// decrease, one step before it.
int robust_lm(const PnPProblem& pb, const LMSettings& settings, PoseRt* pose, const std::uint8_t* active = nullptr,
              double* last_H = nullptr);

}  // namespace lambdatwist::detail
