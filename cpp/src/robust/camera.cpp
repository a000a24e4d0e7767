// The pinhole + Brown-Conrady camera: forward distortion, its inverse, projection.
#include <cmath>

#include "lambdatwist/robust_pose.hpp"
#include "robust/distortion_jacobian.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist {

namespace {

bool has_distortion(const Camera& c) { return c.k1 != 0 || c.k2 != 0 || c.p1 != 0 || c.p2 != 0 || c.k3 != 0; }

}  // namespace

void distort(const Camera& c, double x, double y, double* xd, double* yd) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
    *xd = x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
    *yd = y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
}

bool undistort(const Camera& c, double xd, double yd, double* x, double* y) {
    if (!has_distortion(c)) {
        *x = xd;
        *y = yd;
        return std::isfinite(xd) && std::isfinite(yd);
    }
    // Newton on distort(x, y) = (xd, yd) from (xd, yd): the model is close to the identity
    // near the centre, where it converges in 3-5 steps to rounding.
    double u = xd, v = yd;
    const double tol = 1e-15 * (1 + std::fabs(xd) + std::fabs(yd));
    for (int it = 0; it < 50; ++it) {
        double fu, fv;
        distort(c, u, v, &fu, &fv);
        fu -= xd;
        fv -= yd;
        if (!(std::isfinite(fu) && std::isfinite(fv))) return false;
        double j11, j12, j22;
        detail::distortion_jacobian(c, u, v, &j11, &j12, &j22);
        const double det = j11 * j22 - j12 * j12;  // the Jacobian is symmetric
        if (std::fabs(fu) <= tol && std::fabs(fv) <= tol) {
            // Only a root where the model is locally orientation-preserving (positive definite
            // Jacobian) is the inverse; beyond the fold, e.g. of a barrel model, another root
            // maps the point through the centre.
            if (!(j11 > 0 && det > 0)) return false;
            *x = u;
            *y = v;
            return true;
        }
        if (!(std::fabs(det) > 1e-12)) return false;  // at the fold of the model
        u -= (j22 * fu - j12 * fv) / det;
        v -= (j11 * fv - j12 * fu) / det;
    }
    return false;
}

bool project(const Camera& c, const CameraPose& pose, const double X[3], double uv[2]) {
    const Eigen::Vector3d p = pose.R * Eigen::Vector3d(X[0], X[1], X[2]) + pose.t;
    if (!(p(2) > 0)) return false;
    double xd, yd;
    distort(c, p(0) / p(2), p(1) / p(2), &xd, &yd);
    uv[0] = c.fx * xd + c.cx;
    uv[1] = c.fy * yd + c.cy;
    return true;
}

namespace detail {

PnPStatus check_camera(const Camera& c) {
    for (double v : {c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3}) {
        if (!std::isfinite(v)) return PnPStatus::invalid_camera;
    }
    if (!(c.fx > 0 && c.fy > 0)) return PnPStatus::invalid_camera;
    return PnPStatus::ok;
}

}  // namespace detail

}  // namespace lambdatwist
