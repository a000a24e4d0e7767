#include "robust/robust_lm.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "math/portable_math.hpp"

namespace lambdatwist::detail {

double robust_cost(RobustLoss loss, double e2, double T) {
    switch (loss) {
        case RobustLoss::truncated: return e2 < T ? e2 : T;
        case RobustLoss::huber: return e2 <= T ? e2 : 2 * std::sqrt(e2 * T) - T;
        case RobustLoss::cauchy: {
            // log(1 + x) by its series while 1 + x would round x away (near convergence).
            const double x = e2 / T;
            return T * (x < 1e-4 ? x * (1 - x * (0.5 - x * (1.0 / 3 - 0.25 * x))) : portable_log(1 + x));
        }
    }
    return e2;
}

double robust_weight(RobustLoss loss, double e2, double T) {
    switch (loss) {
        case RobustLoss::truncated: return e2 < T ? 1 : 0;
        case RobustLoss::huber: return e2 <= T ? 1 : std::sqrt(T / e2);
        case RobustLoss::cauchy: return 1 / (1 + e2 / T);
    }
    return 1;
}

double total_cost(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T, const std::uint8_t* active) {
    const double behind = robust_cost(loss, 1e4 * T, T);
    double cost = 0;
    const int n = pb.size();
    for (int i = 0; i < n; ++i) {
        if (active && !active[i]) continue;
        const Correspondence& k = pb.pts[i];
        const double e2 = squared_error(k, P, pb.s1, pb.s2);
        cost += std::isfinite(e2) ? robust_cost(loss, e2, T) : behind;
    }
    return cost;
}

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
    const double E[9] = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy),
                         2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx),
                         2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)};
    double R[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[3 * r + c] = E[3 * r] * P->R[c] + E[3 * r + 1] * P->R[3 + c] + E[3 * r + 2] * P->R[6 + c];
    for (int i = 0; i < 9; ++i) P->R[i] = R[i];
    for (int i = 0; i < 3; ++i) P->t[i] += delta[3 + i];
}

namespace {

// Solves A x = b for a symmetric positive definite 6x6 A by Cholesky (A is overwritten);
// false if A is not positive definite (too few active points to fix all six parameters).
bool solve_spd6(Eigen::Matrix<double, 6, 6>& A, const Eigen::Matrix<double, 6, 1>& b, Eigen::Matrix<double, 6, 1>* x) {
    for (int j = 0; j < 6; ++j) {
        double d = A(j, j);
        for (int k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
        if (!(d > 0)) return false;
        A(j, j) = std::sqrt(d);
        for (int i = j + 1; i < 6; ++i) {
            double v = A(i, j);
            for (int k = 0; k < j; ++k) v -= A(i, k) * A(j, k);
            A(i, j) = v / A(j, j);
        }
    }
    Eigen::Matrix<double, 6, 1>& y = *x;
    for (int i = 0; i < 6; ++i) {  // L y = b
        double v = b(i);
        for (int k = 0; k < i; ++k) v -= A(i, k) * y(k);
        y(i) = v / A(i, i);
    }
    for (int i = 5; i >= 0; --i) {  // L^T x = y
        double v = y(i);
        for (int k = i + 1; k < 6; ++k) v -= A(k, i) * y(k);
        y(i) = v / A(i, i);
    }
    return true;
}

}  // namespace

int robust_lm(const PnPProblem& pb, const LMSettings& s, PoseRt* pose, const std::uint8_t* active) {
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    const double T = s.threshold * s.threshold;
    double cost = total_cost(pb, *pose, s.loss, T, active);
    const int n = pb.size();
    double lambda = 1e-4;  // Marquardt damping, relative to diag(H)
    int it = 0;
    for (; it < s.max_iterations; ++it) {
        Mat6 H = Mat6::Zero();
        Vec6 g = Vec6::Zero();
        double r[2], J[12];
        for (int i = 0; i < n; ++i) {
            if (active && !active[i]) continue;
            if (!residual_jacobian(pb.pts[i], *pose, pb.s1, pb.s2, r, J)) continue;
            const double wt = robust_weight(s.loss, r[0] * r[0] + r[1] * r[1], T);
            if (wt == 0) continue;
            for (int a = 0; a < 6; ++a) {
                const double ja0 = wt * J[a], ja1 = wt * J[6 + a];
                g(a) += ja0 * r[0] + ja1 * r[1];
                for (int b = a; b < 6; ++b) H(a, b) += ja0 * J[b] + ja1 * J[6 + b];
            }
        }
        if (!(H.trace() > 0) || !(g.cwiseAbs().maxCoeff() > 0)) break;  // nothing to fit, or at the optimum
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < a; ++b) H(a, b) = H(b, a);
        bool accepted = false;
        Vec6 step;
        double new_cost = cost;
        while (lambda < 1e8) {
            Mat6 A = H;
            for (int a = 0; a < 6; ++a) A(a, a) += lambda * H(a, a) + 1e-300;
            if (!solve_spd6(A, -g, &step)) break;  // rank-deficient: no step to take
            PoseRt trial = *pose;
            apply_update(step.data(), &trial);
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
        if (!accepted) break;
        const double decrease = cost - new_cost;
        cost = new_cost;
        const double t2 = pose->t[0] * pose->t[0] + pose->t[1] * pose->t[1] + pose->t[2] * pose->t[2];
        const double step_rot2 = step.head<3>().squaredNorm(), step_t2 = step.tail<3>().squaredNorm();
        if (step_rot2 < 1e-28 && step_t2 < 1e-28 * (1 + t2)) break;  // converged to rounding
        if (decrease <= 1e-14 * cost) break;  // no relative progress left
    }
    return it + (it < s.max_iterations ? 1 : 0);
}

}  // namespace lambdatwist::detail
