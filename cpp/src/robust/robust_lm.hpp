// Robust Levenberg-Marquardt on the pose manifold: R <- Exp([w]x) R, t <- t + v, analytic
// Jacobians (pnp_problem.hpp), IRLS weights of the chosen loss with the threshold as scale.
#pragma once

#include "robust/pnp_problem.hpp"

namespace lambdatwist::detail {

struct LMSettings {
    int max_iterations = 50;
    double threshold = 4;  // the loss's scale, in the problem's error units
    RobustLoss loss = RobustLoss::truncated;
};

// rho(e^2) and its IRLS weight rho'(e^2), T = threshold^2.
double robust_cost(RobustLoss loss, double e2, double T);
double robust_weight(RobustLoss loss, double e2, double T);

// Total robust cost of a pose over the active points (behind the camera: rho at 100 T).
double total_cost(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T, const std::uint8_t* active);

// R <- Exp([w]x) R, t <- t + v for delta = (w, v); the exponential map from + - * / sqrt only.
void apply_update(const double delta[6], PoseRt* P);

// Refines *pose in place on the points with active[i] != 0 (all if active is null); returns
// the number of iterations it ran.
int robust_lm(const PnPProblem& pb, const LMSettings& settings, PoseRt* pose, const std::uint8_t* active = nullptr);

}  // namespace lambdatwist::detail
