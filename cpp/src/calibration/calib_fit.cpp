// Levenberg-Marquardt over the free intrinsics and every view's pose, the pose blocks eliminated
// by the Schur complement: per step one m x m system (m <= 9 intrinsics) and a 6 x 6 one per view.
#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "calibration/calibration_internal.hpp"
#include "robust/distortion_jacobian.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist::detail {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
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
// gradients' negatives gi = -Ji' r, gp = -Jp' r.
struct Normal {
    Eigen::MatrixXd V;
    Eigen::VectorXd gi;
    std::vector<Mat6> U;
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, 6>> W;
    std::vector<Vec6> gp;
};

bool build_normal(const std::vector<CalibrationView>& views, const std::vector<int>& params, const CentrePrior& prior,
                  const Camera& c, const std::vector<PoseRt>& poses, Normal* N) {
    const int m = static_cast<int>(params.size());
    const int nv = static_cast<int>(views.size());
    N->V = Eigen::MatrixXd::Zero(m, m);
    N->gi = Eigen::VectorXd::Zero(m);
    N->U.assign(nv, Mat6::Zero());
    N->W.assign(nv, Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(m, 6));
    N->gp.assign(nv, Vec6::Zero());
    double Ji[18], Jp[12], uv[2];
    for (int v = 0; v < nv; ++v) {
        const CalibrationView& view = views[v];
        for (int i = 0; i < view.n; ++i) {
            if (!project_point(c, poses[v], view.points + 3 * i, params, uv, Ji, Jp)) return false;
            const double r[2] = {uv[0] - view.pixels[2 * i], uv[1] - view.pixels[2 * i + 1]};
            for (int row = 0; row < 2; ++row) {
                const double* ji = Ji + m * row;
                const double* jp = Jp + 6 * row;
                for (int a = 0; a < m; ++a) {
                    N->gi(a) -= ji[a] * r[row];
                    for (int b = 0; b <= a; ++b) N->V(a, b) += ji[a] * ji[b];
                    for (int b = 0; b < 6; ++b) N->W[v](a, b) += ji[a] * jp[b];
                }
                for (int a = 0; a < 6; ++a) {
                    N->gp[v](a) -= jp[a] * r[row];
                    for (int b = 0; b <= a; ++b) N->U[v](a, b) += jp[a] * jp[b];
                }
            }
        }
        N->U[v] = N->U[v].selfadjointView<Eigen::Lower>();
    }
    for (int a = 0; a < m; ++a) {
        if (params[a] != kCx && params[a] != kCy) continue;
        const double w2 = prior.inv_sd * prior.inv_sd;
        N->V(a, a) += w2;
        N->gi(a) -= w2 * (params[a] == kCx ? c.cx - prior.cx0 : c.cy - prior.cy0);
    }
    N->V = N->V.selfadjointView<Eigen::Lower>();
    return true;
}

// The damped step (Marquardt: diagonals times 1 + lambda); false if a system is not positive
// definite.
bool solve_step(const Normal& N, double lambda, Eigen::VectorXd* di, std::vector<Vec6>* dp) {
    const int m = static_cast<int>(N.V.rows());
    const int nv = static_cast<int>(N.U.size());
    Eigen::MatrixXd S = N.V;
    for (int a = 0; a < m; ++a) S(a, a) += lambda * N.V(a, a) + 1e-300;
    Eigen::VectorXd b = N.gi;
    std::vector<Eigen::LLT<Mat6>> chol(nv);
    for (int v = 0; v < nv; ++v) {
        Mat6 U = N.U[v];
        for (int a = 0; a < 6; ++a) U(a, a) += lambda * N.U[v](a, a) + 1e-300;
        chol[v].compute(U);
        if (chol[v].info() != Eigen::Success) return false;
        if (m == 0) continue;
        const Eigen::Matrix<double, 6, Eigen::Dynamic> UinvWt = chol[v].solve(N.W[v].transpose());
        S.noalias() -= N.W[v] * UinvWt;
        b.noalias() -= UinvWt.transpose() * N.gp[v];
    }
    *di = Eigen::VectorXd::Zero(m);
    if (m > 0) {
        const Eigen::LLT<Eigen::MatrixXd> cs(S);
        if (cs.info() != Eigen::Success) return false;
        *di = cs.solve(b);
    }
    dp->resize(nv);
    for (int v = 0; v < nv; ++v) (*dp)[v] = chol[v].solve(m > 0 ? Vec6(N.gp[v] - N.W[v].transpose() * *di) : N.gp[v]);
    return di->allFinite();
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
        const double d = (id == kCx ? c.cx - prior.cx0 : id == kCy ? c.cy - prior.cy0 : 0) * prior.inv_sd;
        cost += d * d;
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
    Eigen::VectorXd di;
    std::vector<Vec6> dp;
    int it = 0;
    while (it < max_iterations) {
        ++it;
        if (!build_normal(views, params, prior, *camera, *poses, &N)) break;
        bool accepted = false;
        double new_cost = cost;
        for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
            if (solve_step(N, lambda, &di, &dp)) {
                Camera trial_camera = *camera;
                for (std::size_t j = 0; j < params.size(); ++j) add_to_param(&trial_camera, params[j], di(j));
                std::vector<PoseRt> trial_poses = *poses;
                for (std::size_t v = 0; v < views.size(); ++v) apply_update(dp[v].data(), &trial_poses[v]);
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
                                   Eigen::MatrixXd* inverse) {
    Normal N;
    if (!build_normal(views, params, prior, camera, poses, &N)) return false;
    const int m = static_cast<int>(params.size());
    Eigen::MatrixXd S = N.V;
    for (std::size_t v = 0; v < views.size(); ++v) {
        const Eigen::LLT<Mat6> chol(N.U[v]);
        if (chol.info() != Eigen::Success) return false;
        S.noalias() -= N.W[v] * chol.solve(N.W[v].transpose());
    }
    // Scaled to a unit diagonal first, so that the test of definiteness does not depend on the
    // parameters' units.
    Eigen::VectorXd d(m);
    for (int a = 0; a < m; ++a) {
        if (!(S(a, a) > 0)) return false;
        d(a) = 1 / std::sqrt(S(a, a));
    }
    const Eigen::MatrixXd C = d.asDiagonal() * S * d.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-14 * eig.eigenvalues()(m - 1))) return false;
    *inverse = d.asDiagonal() * eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
               eig.eigenvectors().transpose() * d.asDiagonal();
    return inverse->allFinite();
}

}  // namespace lambdatwist::detail
