// The calibration's steps (calibration.hpp): the homography of a view, the closed-form intrinsics
// and the initial poses from the homographies, and the Levenberg-Marquardt fit over the intrinsics
// and the poses with the pose blocks eliminated (Schur complement).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lambdatwist/calibration.hpp"
#include "math/pose_rt.hpp"

namespace lambdatwist::detail {

// homography.cpp. H with pixel ~ H (x, y, 1) by the normalised DLT; false if the view's points
// do not determine one (collinear or coincident points or pixels).
bool fit_homography(const CalibrationView& view, Eigen::Matrix3d* H);
// The pose of a view from its homography under a distortion-free camera (its distortion is
// ignored): the nearest rotation to (r1, r2, r1 x r2), the target in front of the camera.
PoseRt pose_from_homography(const Eigen::Matrix3d& H, const Camera& camera);

// closed_form.cpp. fx, fy, cx, cy from the homographies: each gives h1' w h2 = 0 and
// h1' w h1 = h2' w h2 on w = K^-T K^-1 (zero skew; w11 = w22 for square pixels; the principal
// point at the image centre when fixed). False if the views do not determine a camera (the
// system's null space is not one direction, or it gives f^2 <= 0).
bool closed_form_intrinsics(const std::vector<Eigen::Matrix3d>& homographies, double width, double height,
                            bool fix_aspect_ratio, bool fix_principal_point, Camera* camera);

// calib_fit.cpp. The intrinsics a fit estimates; F is fx = fy together.
enum CalibParam : int { kF, kFx, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3 };
constexpr int kMaxParams = 9;  // fx fy cx cy and five distortion terms

// The priors: on a free principal point, the residuals (cx - cx0, cy - cy0) * inv_sd (inv_sd = 0:
// none); on the radial terms, each one's share of the radial scale at the image's corner,
// k1 rc2 and k2 rc2^2 (rc2: the corner's squared normalised radius, (w^2 + h^2) / 4 / f^2, held
// during a fit), times k_inv_sd (0: none). Each weight is the noise's deviation over the prior's
// (calibrate_camera), the cost being in squared pixels.
struct CentrePrior {
    double cx0 = 0, cy0 = 0, inv_sd = 0;
    double k_inv_sd = 0, rc2 = 0;
};

// Sum of squared pixel residuals of one view; +inf if a point is behind the camera or the
// projection is not finite.
double view_cost(const CalibrationView& view, const Camera& camera, const PoseRt& pose);

// Levenberg-Marquardt over the params of *camera and every pose (one per view) in place; returns
// the iterations it ran.
int fit_calibration(const std::vector<CalibrationView>& views, const std::vector<int>& params, const CentrePrior& prior,
                    int max_iterations, Camera* camera, std::vector<PoseRt>* poses);

// (J^T J)^-1 of the intrinsics after eliminating the poses (the Schur complement of the pose
// blocks, undamped) at the given state, params x params row-major into inverse; false where it is
// singular.
bool intrinsic_information_inverse(const std::vector<CalibrationView>& views, const std::vector<int>& params,
                                   const CentrePrior& prior, const Camera& camera, const std::vector<PoseRt>& poses,
                                   double* inverse);
// The prior's share of the cost.
double prior_cost(const std::vector<int>& params, const CentrePrior& prior, const Camera& camera);

}  // namespace lambdatwist::detail
