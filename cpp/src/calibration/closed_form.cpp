// Closed-form pinhole intrinsics from the homographies of planar views (Zhang's constraints on
// the image of the absolute conic, zero skew).
#include <Eigen/Dense>
#include <cmath>

#include "calibration/calibration_internal.hpp"
#include "calibration/small_linalg.hpp"

namespace lambdatwist::detail {

namespace {

// w = K^-T K^-1 in centred, scaled pixels (u - width/2) / s: with zero skew
// w = [w11 0 w13; 0 w22 w23; w13 w23 w33], a combination of these symmetric basis matrices.
// Square pixels tie w11 = w22; a principal point at the centre makes w13 = w23 = 0.
std::vector<Eigen::Matrix3d> conic_basis(bool fix_aspect_ratio, bool fix_principal_point) {
    auto E = [](int i, int j) {
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        M(i, j) = M(j, i) = 1;
        return M;
    };
    std::vector<Eigen::Matrix3d> basis;
    if (fix_aspect_ratio) {
        basis.push_back(E(0, 0) + E(1, 1));
    } else {
        basis.push_back(E(0, 0));
        basis.push_back(E(1, 1));
    }
    if (!fix_principal_point) {
        basis.push_back(E(0, 2));
        basis.push_back(E(1, 2));
    }
    basis.push_back(E(2, 2));
    return basis;
}

}  // namespace

bool closed_form_intrinsics(const std::vector<Eigen::Matrix3d>& homographies, double width, double height,
                            bool fix_aspect_ratio, bool fix_principal_point, Camera* camera) {
    const std::vector<Eigen::Matrix3d> basis = conic_basis(fix_aspect_ratio, fix_principal_point);
    const int k = static_cast<int>(basis.size());
    const int views = static_cast<int>(homographies.size());
    if (2 * views < k - 1) return false;  // fewer equations than unknowns (up to scale)
    const double s = (width + height) / 2;
    Eigen::Matrix3d N;
    N << 1 / s, 0, -width / (2 * s), 0, 1 / s, -height / (2 * s), 0, 0, 1;
    // The null vector of the stacked equations as the eigenvector of their normal matrix
    // (k x k) with the smallest eigenvalue.
    double AtA[25] = {};
    for (int v = 0; v < views; ++v) {
        Eigen::Matrix3d H = N * homographies[v];
        H /= H.norm();  // every view weighs alike
        const Eigen::Vector3d h1 = H.col(0), h2 = H.col(1);
        double r1[5], r2[5];
        for (int j = 0; j < k; ++j) {
            r1[j] = h1.dot(basis[j] * h2);
            r2[j] = h1.dot(basis[j] * h1) - h2.dot(basis[j] * h2);
        }
        for (int a = 0; a < k; ++a)
            for (int c = 0; c < k; ++c) AtA[k * a + c] += r1[a] * r1[c] + r2[a] * r2[c];
    }
    double b[5], smallest, second, largest;
    null_vector(AtA, k, b, &smallest, &second, &largest);
    if (!(largest > 0)) return false;
    // A second null direction: the views do not determine the camera.
    if (k >= 3 && !(second > 1e-14 * largest)) return false;
    Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
    for (int j = 0; j < k; ++j) w += b[j] * basis[j];
    // w = mu K^-T K^-1: w11 = mu / fx^2, w22 = mu / fy^2, w13 = -mu cx / fx^2, w23 = -mu cy / fy^2,
    // w33 = mu (cx^2 / fx^2 + cy^2 / fy^2 + 1).
    const double cx = -w(0, 2) / w(0, 0), cy = -w(1, 2) / w(1, 1);
    const double mu = w(2, 2) - cx * cx * w(0, 0) - cy * cy * w(1, 1);
    const double fx2 = mu / w(0, 0), fy2 = mu / w(1, 1);
    if (!(fx2 > 0 && fy2 > 0 && std::isfinite(fx2) && std::isfinite(fy2))) return false;
    *camera = Camera{std::sqrt(fx2) * s, std::sqrt(fy2) * s, cx * s + width / 2, cy * s + height / 2};
    return std::isfinite(camera->cx) && std::isfinite(camera->cy);
}

}  // namespace lambdatwist::detail
