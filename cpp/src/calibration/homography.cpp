// The homography of a planar view by the normalised DLT, and the pose it implies.
#include <Eigen/Dense>
#include <cmath>

#include "calibration/calibration_internal.hpp"
#include "calibration/small_linalg.hpp"

namespace lambdatwist::detail {

namespace {

// The similarity T that moves 2D points (stride apart in v) to their centroid at the origin with
// mean distance sqrt(2), and its inverse (when asked for); false if they all coincide.
bool normalising_transform(const double* v, int stride, int n, Eigen::Matrix3d* T, Eigen::Matrix3d* inverse = nullptr) {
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
    if (inverse) *inverse << 1 / s, 0, cx, 0, 1 / s, cy, 0, 0, 1;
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
    Eigen::Matrix3d Tp, Tp_inverse, Tx;
    if (!normalising_transform(view.pixels, 2, n, &Tp, &Tp_inverse) || !normalising_transform(view.points, 3, n, &Tx))
        return false;
    // The null vector of the 2n x 9 system as the eigenvector of A^T A with the smallest
    // eigenvalue.
    double AtA[81] = {};
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d x = Tx * Eigen::Vector3d(view.points[3 * i], view.points[3 * i + 1], 1);
        const Eigen::Vector3d u = Tp * Eigen::Vector3d(view.pixels[2 * i], view.pixels[2 * i + 1], 1);
        // u x (H x) = 0: two independent rows.
        const double r1[9] = {-x(0), -x(1), -1, 0, 0, 0, u(0) * x(0), u(0) * x(1), u(0)};
        const double r2[9] = {0, 0, 0, -x(0), -x(1), -1, u(1) * x(0), u(1) * x(1), u(1)};
        for (int a = 0; a < 9; ++a)
            for (int b = 0; b < 9; ++b) AtA[9 * a + b] += r1[a] * r1[b] + r2[a] * r2[b];
    }
    double h[9], smallest, second, largest;
    null_vector(AtA, 9, h, &smallest, &second, &largest);
    if (!(second > 1e-13 * largest)) return false;  // more than one homography fits
    Eigen::Matrix3d Hn;
    Hn << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8];
    *H = Tp_inverse * Hn * Tx;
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
    const Eigen::Vector3d r3 = r1.cross(r2);
    const double Q[9] = {r1(0), r2(0), r3(0), r1(1), r2(1), r3(1), r1(2), r2(2), r3(2)};
    double Rr[9];
    nearest_rotation(Q, Rr);
    const Eigen::Vector3d t = lambda * M.col(2);
    PoseRt P;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) P.R[3 * r + k] = Rr[3 * r + k];
        P.t[r] = t(r);
    }
    return P;
}

}  // namespace lambdatwist::detail
