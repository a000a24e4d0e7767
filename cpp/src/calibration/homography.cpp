// The homography of a planar view by the normalised DLT, and the pose it implies.
#include <Eigen/Dense>
#include <cmath>

#include "calibration/calibration_internal.hpp"

namespace lambdatwist::detail {

namespace {

// The similarity that moves 2D points (stride apart in v) to their centroid at the origin with
// mean distance sqrt(2); false if they all coincide.
bool normalising_transform(const double* v, int stride, int n, Eigen::Matrix3d* T) {
    double cx = 0, cy = 0;
    for (int i = 0; i < n; ++i) cx += v[stride * i], cy += v[stride * i + 1];
    cx /= n;
    cy /= n;
    double d = 0;
    for (int i = 0; i < n; ++i) {
        const double dx = v[stride * i] - cx, dy = v[stride * i + 1] - cy;
        d += std::sqrt(dx * dx + dy * dy);
    }
    d /= n;
    if (!(d > 0)) return false;
    const double s = std::sqrt(2.0) / d;
    *T << s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1;
    return true;
}

// The 2D points (stride apart in v) span a plane: the smaller eigenvalue of their scatter is
// not negligible beside the larger.
bool spans_plane(const double* v, int stride, int n) {
    double mx = 0, my = 0;
    for (int i = 0; i < n; ++i) mx += v[stride * i], my += v[stride * i + 1];
    mx /= n;
    my /= n;
    double sxx = 0, sxy = 0, syy = 0;
    for (int i = 0; i < n; ++i) {
        const double dx = v[stride * i] - mx, dy = v[stride * i + 1] - my;
        sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
    }
    const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
    return tr > 0 && det > 1e-12 * tr * tr;
}

// Four points determine a homography only if no three are collinear.
bool no_three_collinear(const double* v, int stride) {
    for (int skip = 0; skip < 4; ++skip) {
        const double* p[3];
        for (int i = 0, k = 0; i < 4; ++i)
            if (i != skip) p[k++] = v + stride * i;
        const double ax = p[1][0] - p[0][0], ay = p[1][1] - p[0][1];
        const double bx = p[2][0] - p[0][0], by = p[2][1] - p[0][1];
        const double area = std::fabs(ax * by - ay * bx);
        const double scale = ax * ax + ay * ay + bx * bx + by * by;
        if (!(area > 1e-9 * scale)) return false;
    }
    return true;
}

}  // namespace

bool fit_homography(const CalibrationView& view, Eigen::Matrix3d* H) {
    const int n = view.n;
    if (!spans_plane(view.points, 3, n) || !spans_plane(view.pixels, 2, n)) return false;
    if (n == 4 && (!no_three_collinear(view.points, 3) || !no_three_collinear(view.pixels, 2))) return false;
    Eigen::Matrix3d Tp, Tx;
    if (!normalising_transform(view.pixels, 2, n, &Tp) || !normalising_transform(view.points, 3, n, &Tx)) return false;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(std::max(2 * n, 9), 9);
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d x = Tx * Eigen::Vector3d(view.points[3 * i], view.points[3 * i + 1], 1);
        const Eigen::Vector3d u = Tp * Eigen::Vector3d(view.pixels[2 * i], view.pixels[2 * i + 1], 1);
        // u x (H x) = 0: two independent rows.
        A.row(2 * i) << -x(0), -x(1), -1, 0, 0, 0, u(0) * x(0), u(0) * x(1), u(0);
        A.row(2 * i + 1) << 0, 0, 0, -x(0), -x(1), -1, u(1) * x(0), u(1) * x(1), u(1);
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::VectorXd& s = svd.singularValues();
    if (!(s(7) > 1e-12 * s(0))) return false;  // more than one homography fits
    const Eigen::VectorXd h = svd.matrixV().col(8);
    Eigen::Matrix3d Hn;
    Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
    *H = Tp.inverse() * Hn * Tx;
    *H /= H->norm();
    return H->allFinite();
}

PoseRt pose_from_homography(const Eigen::Matrix3d& H, const Camera& c) {
    Eigen::Matrix3d Kinv;
    Kinv << 1 / c.fx, 0, -c.cx / c.fx, 0, 1 / c.fy, -c.cy / c.fy, 0, 0, 1;
    const Eigen::Matrix3d M = Kinv * H;
    double lambda = 2 / (M.col(0).norm() + M.col(1).norm());
    if (M(2, 2) < 0) lambda = -lambda;  // the target's origin in front of the camera
    const Eigen::Vector3d r1 = lambda * M.col(0), r2 = lambda * M.col(1);
    Eigen::Matrix3d Q;
    Q << r1, r2, r1.cross(r2);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Q, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
    const Eigen::Vector3d t = lambda * M.col(2);
    PoseRt P;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) P.R[3 * r + k] = R(r, k);
        P.t[r] = t(r);
    }
    return P;
}

}  // namespace lambdatwist::detail
