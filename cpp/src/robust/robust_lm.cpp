#include "robust/robust_lm.hpp"

#include <cmath>
#include <cstdint>

#include "math/portable_math.hpp"
#include "robust/point_loops.hpp"

namespace lambdatwist::detail {

void apply_update(const double delta[6], PoseRt* P) {
    // Exp([w]x) as the unit quaternion (cos(a/2), sin(a/2) w/a), a = |w|.
    const double* w = delta;
    double a = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (!(a <= 1e150)) {  // |w|^2 may overflow: scale by the largest component first
        const double m = std::fmax(std::fabs(w[0]), std::fmax(std::fabs(w[1]), std::fabs(w[2])));
        a = m * std::sqrt((w[0] / m) * (w[0] / m) + (w[1] / m) * (w[1] / m) + (w[2] / m) * (w[2] / m));
    }
    double sinc_half, cos_half;
    portable_sinc_cos(0.5 * a, &sinc_half, &cos_half);  // sin(a/2) / (a/2)
    const double qw = cos_half, f = 0.5 * sinc_half;
    const double qx = f * w[0], qy = f * w[1], qz = f * w[2];
    const double E[9] = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz),     2 * (qx * qz + qw * qy),
                         2 * (qx * qy + qw * qz),     1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx),
                         2 * (qx * qz - qw * qy),     2 * (qy * qz + qw * qx),     1 - 2 * (qx * qx + qy * qy)};
    double R[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            R[3 * r + c] = E[3 * r] * P->R[c] + E[3 * r + 1] * P->R[3 + c] + E[3 * r + 2] * P->R[6 + c];
    for (int i = 0; i < 9; ++i) P->R[i] = R[i];
    for (int i = 0; i < 3; ++i) P->t[i] += delta[3 + i];
}

namespace {

// Solves A x = b for a symmetric positive definite 6x6 A (row-major, lower triangle read) by
// Cholesky, A overwritten by L; false if A is not positive definite (too few active points to
// fix all six parameters). Each pivot's reciprocal is taken once: six divisions, not 27.
bool solve_spd6(double A[36], const double b[6], double x[6]) {
    double inv[6];  // 1 / L_jj
    for (int j = 0; j < 6; ++j) {
        double d = A[7 * j];
        for (int k = 0; k < j; ++k) d -= A[6 * j + k] * A[6 * j + k];
        if (!(d > 0)) return false;
        A[7 * j] = std::sqrt(d);
        inv[j] = 1 / A[7 * j];
        for (int i = j + 1; i < 6; ++i) {
            double v = A[6 * i + j];
            for (int k = 0; k < j; ++k) v -= A[6 * i + k] * A[6 * j + k];
            A[6 * i + j] = v * inv[j];
        }
    }
    for (int i = 0; i < 6; ++i) {  // L y = b
        double v = b[i];
        for (int k = 0; k < i; ++k) v -= A[6 * i + k] * x[k];
        x[i] = v * inv[i];
    }
    for (int i = 5; i >= 0; --i) {  // L^T x = y
        double v = x[i];
        for (int k = i + 1; k < 6; ++k) v -= A[6 * k + i] * x[k];
        x[i] = v * inv[i];
    }
    return true;
}

// |v|^2 of 3 values, summed as Eigen's squaredNorm() sums them (the convergence test's
// figures stay bit for bit those of the Eigen version).
double norm2_3(const double* v) { return v[0] * v[0] + (v[1] * v[1] + v[2] * v[2]); }

// A step (w, v) below the tolerance: |w|^2 < tol2 and |v|^2 < tol2 (1 + |t|^2).
bool below_tolerance(const double step[6], const double t[3], double tol2) {
    return norm2_3(step) < tol2 && norm2_3(step + 3) < tol2 * (1 + dot3(t, t));
}

}  // namespace

// Plain arrays, no Eigen: this runs once per LM iteration, and the wasm build compiles it for
// size (Eigen's expression templates at -Os leave many small out-of-line functions).
int robust_lm(const PnPProblem& pb, const LMSettings& s, PoseRt* pose, const std::uint8_t* active, double* last_H) {
    const double T = s.threshold * s.threshold;
    double cost = total_cost(pb, *pose, s.loss, T, active);
    double lambda = 1e-4;  // Marquardt damping, relative to diag(H)
    double last_decrease = 0;
    int it = 0;
    double H[36], g[6];  // row-major, upper triangle filled, mirrored below
    for (; it < s.max_iterations; ++it) {
        normal_equations(pb, *pose, s.loss, T, active, H, g);
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < a; ++b) H[6 * a + b] = H[6 * b + a];
        double trace = 0;
        bool moving = false, nan = false;
        for (int a = 0; a < 6; ++a) trace += H[7 * a], moving |= g[a] != 0, nan |= std::isnan(g[a]);
        if (!(trace > 0) || !moving || nan) break;  // nothing to fit, at the optimum, or lost
        double minus_g[6];
        for (int a = 0; a < 6; ++a) minus_g[a] = -g[a];
        bool accepted = false, converged = false;
        double step[6];
        double new_cost = cost;
        while (lambda < 1e8) {
            double A[36];
            for (int a = 0; a < 36; ++a) A[a] = H[a];
            for (int a = 0; a < 6; ++a) A[7 * a] += lambda * H[7 * a] + 1e-300;
            if (!solve_spd6(A, minus_g, step)) break;  // rank-deficient: no step to take
            // A step below the tolerance: converged. (Trying it, or ever more damped ones, only
            // meets rounding: up to 12 rejected steps until lambda reaches 1e8.)
            if (below_tolerance(step, pose->t, s.step_tolerance2)) {
                converged = true;
                break;
            }
            PoseRt trial = *pose;
            apply_update(step, &trial);
            // A step that overflowed is never taken (its cost could look low: NaN errors
            // count as points behind the camera).
            const bool finite = all_finite(trial.R, 9) && all_finite(trial.t, 3);
            new_cost = finite ? total_cost(pb, trial, s.loss, T, active) : cost;
            if (new_cost < cost) {
                *pose = trial;
                accepted = true;
                lambda = std::fmax(lambda * 0.1, 1e-10);
                break;
            }
            lambda *= 10;
        }
        if (!accepted || converged) break;
        const double decrease = cost - new_cost;
        cost = new_cost;
        if (below_tolerance(step, pose->t, s.step_tolerance2)) break;  // converged
        if (decrease <= s.decrease_tolerance * cost) break;            // no relative progress left
        // The decreases shrink by a ratio rho < 1 from step to step (quadratically near a
        // zero-residual minimum, linearly where the residuals stay): what is left is about
        // decrease rho / (1 - rho). Below the tolerance, the next iteration would only confirm it.
        const double rho = decrease / last_decrease;
        if (rho < 1 && decrease * rho <= (1 - rho) * s.decrease_tolerance * cost) break;
        last_decrease = decrease;
    }
    if (last_H && s.max_iterations > 0)  // the last iteration's H
        for (int a = 0; a < 36; ++a) last_H[a] = H[a];
    return it + (it < s.max_iterations ? 1 : 0);
}

}  // namespace lambdatwist::detail
