// Levenberg-Marquardt over the free intrinsics and every view's pose, the pose blocks eliminated
// by the Schur complement: per step one m x m system (m <= 9 intrinsics) and a 6 x 6 one per view.
#include <algorithm>
#include <cmath>
#include <limits>

#include "calibration/calibration_internal.hpp"
#include "calibration/small_linalg.hpp"
#include "robust/distortion_jacobian.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double* param_ref(Camera* c, int id) {
    switch (id) {
        case kF:
        case kFx: return &c->fx;
        case kFy: return &c->fy;
        case kCx: return &c->cx;
        case kCy: return &c->cy;
        case kK1: return &c->k1;
        case kK2: return &c->k2;
        case kP1: return &c->p1;
        case kP2: return &c->p2;
        default: return &c->k3;
    }
}

void add_to_param(Camera* c, int id, double delta) {
    *param_ref(c, id) += delta;
    if (id == kF) c->fy = c->fx;
}

// The priors' weight on parameter id (0: none) and into *offset its distance from the value they
// pull it to: the centre for cx, cy; 0 for k1, k2 with the weight of each one's power of rc2
// (calibration_internal.hpp).
double prior_weight(int id, const CentrePrior& prior, const Camera& c, double* offset) {
    Camera copy = c;
    const double r = prior.rc2;
    double w = (id == kK1 ? r : id == kK2 ? r * r : 0) * prior.k_inv_sd;
    *offset = *param_ref(&copy, id);
    if (id == kCx) w = prior.inv_sd, *offset -= prior.cx0;
    if (id == kCy) w = prior.inv_sd, *offset -= prior.cy0;
    return w;
}

// The projection of target point X (pixels) and, when Ji and Jp are given, its derivatives: Ji
// 2 x m (row-major, the params' columns), Jp 2 x 6 (the pose update (w, v) of apply_update).
// False if the point is behind the camera.
bool project_point(const Camera& c, const PoseRt& P, const double* X, const std::vector<int>& params, double uv[2],
                   double* Ji, double Jp[12]) {
    const double q[3] = {P.R[0] * X[0] + P.R[1] * X[1] + P.R[2] * X[2], P.R[3] * X[0] + P.R[4] * X[1] + P.R[5] * X[2],
                         P.R[6] * X[0] + P.R[7] * X[1] + P.R[8] * X[2]};
    const double p[3] = {q[0] + P.t[0], q[1] + P.t[1], q[2] + P.t[2]};
    if (!(p[2] > 0)) return false;
    const double inv = 1 / p[2];
    const double x = p[0] * inv, y = p[1] * inv;
    double xd, yd;
    distort(c, x, y, &xd, &yd);  // the project's camera model (robust_pose.hpp)
    uv[0] = c.fx * xd + c.cx;
    uv[1] = c.fy * yd + c.cy;
    if (!Ji) return true;
    const int m = static_cast<int>(params.size());
    const double r2 = x * x + y * y;
    for (int j = 0; j < m; ++j) {
        double du = 0, dv = 0;
        switch (params[j]) {
            case kF: du = xd, dv = yd; break;
            case kFx: du = xd; break;
            case kFy: dv = yd; break;
            case kCx: du = 1; break;
            case kCy: dv = 1; break;
            case kK1: du = c.fx * x * r2, dv = c.fy * y * r2; break;
            case kK2: du = c.fx * x * r2 * r2, dv = c.fy * y * r2 * r2; break;
            case kK3: du = c.fx * x * r2 * r2 * r2, dv = c.fy * y * r2 * r2 * r2; break;
            case kP1: du = c.fx * 2 * x * y, dv = c.fy * (r2 + 2 * y * y); break;
            default: du = c.fx * (r2 + 2 * x * x), dv = c.fy * 2 * x * y; break;  // kP2
        }
        Ji[j] = du;
        Ji[m + j] = dv;
    }
    double j11, j12, j22;
    distortion_jacobian(c, x, y, &j11, &j12, &j22);
    // d(u, v)/d(x, y) = diag(fx, fy) Jd; d(x, y)/dp = [1 0 -x; 0 1 -y] / p_z.
    const double a[2][2] = {{c.fx * j11, c.fx * j12}, {c.fy * j12, c.fy * j22}};
    for (int row = 0; row < 2; ++row) {
        const double g[3] = {a[row][0] * inv, a[row][1] * inv, -(a[row][0] * x + a[row][1] * y) * inv};
        double* J = Jp + 6 * row;
        // d p / d w = -[q]x, so d r / d w = q x g.
        J[0] = q[1] * g[2] - q[2] * g[1];
        J[1] = q[2] * g[0] - q[0] * g[2];
        J[2] = q[0] * g[1] - q[1] * g[0];
        J[3] = g[0];
        J[4] = g[1];
        J[5] = g[2];
    }
    return true;
}

// The normal equations: V (m x m) of the intrinsics, per view U (6 x 6), W (m x 6) and the
// gradients' negatives gi = -Ji' r, gp = -Jp' r. Row-major, full matrices.
struct Normal {
    int m = 0;
    double V[kMaxParams * kMaxParams], gi[kMaxParams];
    std::vector<double> U, W, gp;  // 36, 6 m and 6 per view (W empty when m = 0: read via data())
};

bool build_normal(const std::vector<CalibrationView>& views, const std::vector<int>& params, const CentrePrior& prior,
                  const Camera& c, const std::vector<PoseRt>& poses, Normal* N) {
    const int m = static_cast<int>(params.size());
    const std::size_t nv = views.size();
    N->m = m;
    std::fill(N->V, N->V + m * m, 0.0);
    std::fill(N->gi, N->gi + m, 0.0);
    N->U.assign(36 * nv, 0.0);
    N->W.assign(6 * m * nv, 0.0);
    N->gp.assign(6 * nv, 0.0);
    double Ji[2 * kMaxParams], Jp[12], uv[2];
    for (std::size_t v = 0; v < nv; ++v) {
        const CalibrationView& view = views[v];
        double* U = &N->U[36 * v];
        double* W = N->W.data() + 6 * m * v;
        double* gp = &N->gp[6 * v];
        for (int i = 0; i < view.n; ++i) {
            if (!project_point(c, poses[v], view.points + 3 * i, params, uv, Ji, Jp)) return false;
            const double r[2] = {uv[0] - view.pixels[2 * i], uv[1] - view.pixels[2 * i + 1]};
            for (int row = 0; row < 2; ++row) {
                const double* ji = Ji + m * row;
                const double* jp = Jp + 6 * row;
                for (int a = 0; a < m; ++a) {
                    N->gi[a] -= ji[a] * r[row];
                    for (int b = 0; b <= a; ++b) N->V[m * a + b] += ji[a] * ji[b];
                    for (int b = 0; b < 6; ++b) W[6 * a + b] += ji[a] * jp[b];
                }
                for (int a = 0; a < 6; ++a) {
                    gp[a] -= jp[a] * r[row];
                    for (int b = 0; b <= a; ++b) U[6 * a + b] += jp[a] * jp[b];
                }
            }
        }
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < a; ++b) U[6 * b + a] = U[6 * a + b];
    }
    for (int a = 0; a < m; ++a) {
        double d;
        const double w = prior_weight(params[a], prior, c, &d), w2 = w * w;
        N->V[(m + 1) * a] += w2;
        N->gi[a] -= w2 * d;
    }
    for (int a = 0; a < m; ++a)
        for (int b = 0; b < a; ++b) N->V[m * b + a] = N->V[m * a + b];
    return true;
}

// S = V - sum W U^-1 W^T and rhs = gi - sum W U^-1 gp with the diagonals of V and every U times
// 1 + lambda; the views' factors of U kept in L (36 per view). False if a system is not
// positive definite.
bool reduce(const Normal& N, double lambda, double* S, double* rhs, std::vector<double>* L) {
    const int m = N.m;
    const std::size_t nv = N.U.size() / 36;
    std::copy(N.V, N.V + m * m, S);
    for (int a = 0; a < m; ++a) S[(m + 1) * a] += lambda * N.V[(m + 1) * a];
    std::copy(N.gi, N.gi + m, rhs);
    L->resize(36 * nv);
    double Y[6 * kMaxParams];  // row a: U^-1 W_a^T
    for (std::size_t v = 0; v < nv; ++v) {
        double* Lv = &(*L)[36 * v];
        std::copy(&N.U[36 * v], &N.U[36 * v] + 36, Lv);
        for (int a = 0; a < 6; ++a) Lv[7 * a] += lambda * N.U[36 * v + 7 * a];
        if (!cholesky(Lv, 6)) return false;
        const double* W = N.W.data() + 6 * m * v;
        const double* gp = &N.gp[6 * v];
        for (int a = 0; a < m; ++a) cholesky_solve(Lv, 6, W + 6 * a, Y + 6 * a);
        for (int a = 0; a < m; ++a) {
            for (int b = 0; b < m; ++b) {
                double d = 0;
                for (int k = 0; k < 6; ++k) d += W[6 * a + k] * Y[6 * b + k];
                S[m * a + b] -= d;
            }
            double d = 0;
            for (int k = 0; k < 6; ++k) d += Y[6 * a + k] * gp[k];
            rhs[a] -= d;
        }
    }
    return true;
}

// The damped step (Marquardt: diagonals times 1 + lambda) for the intrinsics (di, m) and the
// poses (dp, 6 per view); false if a system is not positive definite.
bool solve_step(const Normal& N, double lambda, double* di, std::vector<double>* dp) {
    const int m = N.m;
    const std::size_t nv = N.U.size() / 36;
    double S[kMaxParams * kMaxParams], rhs[kMaxParams];
    std::vector<double> L;
    if (!reduce(N, lambda, S, rhs, &L)) return false;
    if (m > 0) {
        if (!cholesky(S, m)) return false;
        cholesky_solve(S, m, rhs, di);
    }
    dp->resize(6 * nv);
    for (std::size_t v = 0; v < nv; ++v) {
        double b[6];
        const double* W = N.W.data() + 6 * m * v;
        for (int k = 0; k < 6; ++k) {
            b[k] = N.gp[6 * v + k];
            for (int a = 0; a < m; ++a) b[k] -= W[6 * a + k] * di[a];
        }
        cholesky_solve(&L[36 * v], 6, b, &(*dp)[6 * v]);
    }
    for (int a = 0; a < m; ++a)
        if (!std::isfinite(di[a])) return false;
    return true;
}

double total_cost(const std::vector<CalibrationView>& views, const std::vector<int>& params, const CentrePrior& prior,
                  const Camera& c, const std::vector<PoseRt>& poses) {
    double cost = prior_cost(params, prior, c);
    for (std::size_t v = 0; v < views.size(); ++v) cost += view_cost(views[v], c, poses[v]);
    return cost;
}

}  // namespace

double prior_cost(const std::vector<int>& params, const CentrePrior& prior, const Camera& c) {
    double cost = 0;
    for (int id : params) {
        double d;
        const double w = prior_weight(id, prior, c, &d);
        cost += w * w * d * d;
    }
    return cost;
}

double view_cost(const CalibrationView& view, const Camera& c, const PoseRt& pose) {
    static const std::vector<int> none;
    double cost = 0, uv[2];
    for (int i = 0; i < view.n; ++i) {
        if (!project_point(c, pose, view.points + 3 * i, none, uv, nullptr, nullptr)) return kInf;
        const double du = uv[0] - view.pixels[2 * i], dv = uv[1] - view.pixels[2 * i + 1];
        cost += du * du + dv * dv;
    }
    return std::isfinite(cost) ? cost : kInf;
}

int fit_calibration(const std::vector<CalibrationView>& views, const std::vector<int>& params, const CentrePrior& prior,
                    int max_iterations, Camera* camera, std::vector<PoseRt>* poses) {
    double cost = total_cost(views, params, prior, *camera, *poses);
    if (!std::isfinite(cost)) return 0;
    double lambda = 1e-3;
    Normal N;
    double di[kMaxParams];
    std::vector<double> dp;
    int it = 0;
    while (it < max_iterations) {
        ++it;
        if (!build_normal(views, params, prior, *camera, *poses, &N)) break;
        bool accepted = false;
        double new_cost = cost;
        for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
            if (solve_step(N, lambda, di, &dp)) {
                Camera trial_camera = *camera;
                for (std::size_t j = 0; j < params.size(); ++j) add_to_param(&trial_camera, params[j], di[j]);
                std::vector<PoseRt> trial_poses = *poses;
                for (std::size_t v = 0; v < views.size(); ++v) apply_update(&dp[6 * v], &trial_poses[v]);
                new_cost = total_cost(views, params, prior, trial_camera, trial_poses);
                if (new_cost <= cost) {
                    *camera = trial_camera;
                    *poses = std::move(trial_poses);
                    accepted = true;
                    lambda = std::fmax(lambda * 0.1, 1e-12);
                    break;
                }
            }
            lambda *= 10;
        }
        if (!accepted) break;
        const double decrease = cost - new_cost;
        cost = new_cost;
        if (decrease <= 1e-14 * cost || cost <= 1e-28) break;
    }
    return it;
}

bool intrinsic_information_inverse(const std::vector<CalibrationView>& views, const std::vector<int>& params,
                                   const CentrePrior& prior, const Camera& camera, const std::vector<PoseRt>& poses,
                                   double* inverse) {
    Normal N;
    if (!build_normal(views, params, prior, camera, poses, &N)) return false;
    const int m = N.m;
    double S[kMaxParams * kMaxParams], rhs[kMaxParams];
    std::vector<double> L;
    if (!reduce(N, 0, S, rhs, &L)) return false;
    // Scaled to a unit diagonal first, so that the test of definiteness does not depend on the
    // parameters' units: a pivot of the factor below 1e-7 (its square: the part of a column not
    // explained by the others) is a singular S.
    double d[kMaxParams];
    for (int a = 0; a < m; ++a) {
        if (!(S[(m + 1) * a] > 0)) return false;
        d[a] = 1 / std::sqrt(S[(m + 1) * a]);
    }
    for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) S[m * a + b] *= d[a] * d[b];
    if (!cholesky(S, m)) return false;
    for (int a = 0; a < m; ++a)
        if (!(S[(m + 1) * a] > 1e-7)) return false;
    for (int b = 0; b < m; ++b) {
        double e[kMaxParams] = {}, col[kMaxParams];
        e[b] = 1;
        cholesky_solve(S, m, e, col);
        for (int a = 0; a < m; ++a) inverse[m * a + b] = d[a] * col[a] * d[b];
    }
    for (int a = 0; a < m * m; ++a)
        if (!std::isfinite(inverse[a])) return false;
    return true;
}

}  // namespace lambdatwist::detail
