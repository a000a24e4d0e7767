// Camera calibration from views of a planar target (a square marker's corners, several markers, a
// chessboard): the intrinsics and distortion of the project's Camera, every view's pose, and the
// standard deviation of each estimated intrinsic.
//
// Method (Zhang's flexible technique): a homography per view by the normalised DLT; closed-form
// intrinsics from the homographies' two constraints each on the image of the absolute conic (with
// the principal point at the image centre and square pixels, one tilted view determines the
// focal); then Levenberg-Marquardt over the free intrinsics and all view poses, the pose blocks
// eliminated by the Schur complement. A view whose residuals are far above the others' is dropped
// and the rest refitted (robust to one bad view). The maximum-likelihood fit is continued with the
// priors on a free centre and on the radial terms (CalibrationOptions), weighed against the pixels
// at that fit's noise level, before the test of a bad view. The deviations are sqrt of the
// diagonal of sigma^2 S^-1, S the Schur complement of the final J^T J (the priors' rows included)
// on the intrinsics and sigma^2 the residual sum of squares over its degrees of freedom
// (2 sum n - free intrinsics - 6 per view).
//
// Convention as everywhere in lambdatwist: lambda * y = R * x + t, x a target point (z = 0).
// Nothing here throws; every call returns a CalibrationStatus.
#pragma once

#include <vector>

#include "lambdatwist/pose.hpp"
#include "lambdatwist/robust_pose.hpp"

namespace lambdatwist {

// One view: n >= 4 pixels (2n doubles, u v) and their target points (3n doubles, x y z, z = 0).
struct CalibrationView {
    const double* pixels = nullptr;
    const double* points = nullptr;
    int n = 0;
};

// Which distortion coefficients are estimated (the others stay 0), in OpenCV's order.
enum class DistortionModel : int {
    none = 0,
    k1 = 1,
    k1_k2 = 2,
    k1_k2_p1_p2 = 3,
    full = 4,  // k1 k2 p1 p2 k3
};

struct CalibrationOptions {
    bool fix_aspect_ratio = true;      // fx = fy (square pixels)
    bool fix_principal_point = false;  // (cx, cy) = (width / 2, height / 2)
    DistortionModel distortion = DistortionModel::k1_k2;
    // A free principal point's prior: Gaussian about the image centre, its deviation on each axis
    // this fraction of the image's larger side (a camera's centring: 0.01 is the spread of a
    // principal point within 2 % of the side, 25 px at 1280, of the centre), in pixels whatever
    // the pixel noise: its weight against the views is the residual variance of the
    // maximum-likelihood fit over its variance, so that it says the same at any noise level and
    // nothing on exact data. Together with distortion_prior. 0: no priors (the
    // maximum-likelihood fit).
    double principal_point_prior = 0.01;
    // The model reduced to what the views support: with fewer than 3 views the principal point
    // is fixed at the centre (two views do not determine it with the focal), and while the fit
    // has no degree of freedom (e.g. one four-point view) distortion terms are dropped from the
    // end of the list (k3, p2 and p1, k2, k1); result.distortion and
    // result.principal_point_estimated say what was estimated. Off: underdetermined.
    bool reduce_model = true;
    // A view is dropped when refitting without it lowers the others' residual sum of squares by
    // more than outlier_ratio times its own degrees of freedom (2n - 6) times the others' noise
    // variance (the candidate: the view with the largest sum of squares per degree of freedom,
    // when above outlier_ratio / 4 times the median view's); at most a quarter of the views, and
    // only while 3 or more remain. 0 keeps every view.
    double outlier_ratio = 16;
    int max_iterations = 100;
    // With the principal point's prior (a free principal point and principal_point_prior > 0;
    // weighed the same way): a Gaussian prior about 0 on each radial term's share of the radial
    // scale at the image's corner (k1 r^2, k2 r^4, r the corner's normalised radius at the
    // maximum-likelihood fit's focal), its deviation this value: 0.5 says a lens does not move its
    // corner by much more than half its radius. Weak, but it keeps four-point views at 1 px from a
    // focal and k1, k2 that trade far off together. 0: none. (C++ only: the wasm ABI's calls use
    // the default.)
    double distortion_prior = 0.5;
};

enum class CalibrationStatus : int {
    ok = 0,
    no_views,            // an empty view list
    too_few_points,      // a view with fewer than 4 points
    non_finite_input,    // a NaN or an infinity in a pixel or a point
    non_planar_points,   // a target point with z != 0
    degenerate_points,   // a view's points (or pixels) collinear or coincident: no homography
    invalid_image_size,  // width or height not finite and > 0
    invalid_argument,    // options out of range (max_iterations < 1, outlier_ratio or a prior < 0 or NaN)
    underdetermined,     // more parameters than residuals even after reduce_model
    degenerate_views,    // no camera from the closed form, or a focal above 100 image sides (only
                         // frontal views with a free focal: no perspective to measure it by)
    no_convergence,      // the fit left points behind the camera or went non-finite
};
const char* to_string(CalibrationStatus status);

struct CalibrationViewResult {
    CameraPose pose;   // target to camera
    double rms = 0;    // reprojection error of this view's points, px
    bool used = true;  // false: dropped as an outlier (its pose fitted to the final camera alone)
};

struct CalibrationResult {
    Camera camera{0, 0, 0, 0};
    // Standard deviation of each estimated intrinsic (the same for fx and fy when the aspect
    // ratio is fixed); 0 for a fixed one; +inf where the data do not determine it.
    Camera stddev{0, 0, 0, 0};
    DistortionModel distortion = DistortionModel::none;  // the model actually estimated
    bool principal_point_estimated = false;
    double rms = 0;    // over every used view's points, px
    double sigma = 0;  // residual standard deviation: sqrt(sum of squares / degrees of freedom)
    int degrees_of_freedom = 0;
    int iterations = 0;  // LM iterations of the final fit
    int views_used = 0;
    std::vector<CalibrationViewResult> views;  // one per input view, in order
};

// width, height: the image size in pixels (the principal point's fixed value is its centre).
CalibrationStatus calibrate_camera(const std::vector<CalibrationView>& views, double width, double height,
                                   const CalibrationOptions& options, CalibrationResult* result);

}  // namespace lambdatwist
