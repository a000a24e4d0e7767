// The camera-calibration bench scenario and its scorer: seeded calibration problems of webcam-like
// cameras looking at a planar target, generated once here for every estimator the bench measures,
// and every estimator's camera scored by the same code.
//
// A problem (its own stream: depends only on (target, seed, index), and sigma only through the
// noise):
//   - the camera: 1280 x 720, fx = fy = f uniform in [550, 1500) px, the principal point uniform
//     in the disc of radius 25 px about the image centre, radial k1 uniform in [-0.35, 0.15),
//     k2 in [-0.15, 0.15), redrawn until the distortion is monotone (does not fold) out to beyond
//     the image's corners (p1 = p2 = k3 = 0);
//   - each view: the target's centre at a distance uniform in [0.25, 0.9) m on the ray of a pixel
//     uniform over the image, tilted (the angle between its normal and the line to the camera)
//     uniformly in [15, 60] degrees about an axis perpendicular to that line in a uniformly random
//     direction, turned uniformly about its normal; redrawn until every point projects inside the
//     image;
//   - targets: one 10 cm square marker's 4 corners (solve_square_marker's order, marker.hpp), or a
//     9 x 6 chessboard's inner corners 25 mm apart (row by row, centred on the board's origin);
//   - pixel noise: sigma times standard normals drawn after every view's geometry.
// Bit-identical on every platform (Random, and only + - * / sqrt in the geometry).
//
// The scorer: the focal error |(fx + fy) / 2 - f| / f; the ray error, the mean angle between the
// true and the estimated camera's rays through a 16 x 9 grid over the central 80 % of the image
// after the rotation that best aligns the two bundles, times f (px); a failure is a calibration
// that returned no camera or a ray error above 20 px (or one a grid pixel cannot be undistorted by).
// The honesty of the stated deviation: whether |f_est - f| is within twice it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/calibration.hpp"
#include "lambdatwist/eval/trial_accumulator.hpp"

namespace lambdatwist {

enum class CalibTarget : int { marker = 0, chessboard = 1 };

struct CalibCase {
    CalibTarget target;
    int views;
    double sigma;  // px
};
// The bench's cases.
constexpr CalibCase kCalibCases[4] = {{CalibTarget::marker, 12, 0.3},
                                      {CalibTarget::marker, 12, 1},
                                      {CalibTarget::chessboard, 10, 0.3},
                                      {CalibTarget::chessboard, 10, 1}};
constexpr double kCalibWidth = 1280, kCalibHeight = 720;
constexpr double kCalibFailPx = 20;

struct CalibProblem {
    Camera camera{0, 0, 0, 0};
    double width = kCalibWidth, height = kCalibHeight;
    std::vector<CameraPose> poses;            // per view, target to camera
    std::vector<std::vector<double>> pixels;  // per view, 2n (with noise)
    std::vector<double> points;               // the target, 3n (z = 0), the same in every view
};

CalibProblem generate_calib_problem(const CalibCase& c, std::uint64_t seed, std::uint64_t index);
// Views over the problem's arrays (valid while it lives).
std::vector<CalibrationView> calib_views(const CalibProblem& problem);

// The information bound of a problem (bench-calib --oracle): the maximum-likelihood fit (no
// priors, square pixels) of what is named, the rest of the camera held at the truth, started at
// the truth (the camera and every view's pose): what the views alone say of the focal when the
// principal point and the lens are known, when the principal point is, and when nothing is.
enum class CalibOracleFit : int { focal = 0, focal_k1k2 = 1, focal_centre_k1k2 = 2 };
Camera oracle_calibration(const CalibProblem& problem, CalibOracleFit fit);

// A problem as lambdatwist-native calib-generate writes it (docs/formats.md): width, height, the
// view count V, V point counts, the options in the calibration_options layout (wasm/abi.json),
// every view's pixels, every view's points, the true camera (camera layout). The JS bench's
// problems (lt_calib_generate) are these bytes too, so that its peers read the same input.
// calib_problem_doubles(views, points) doubles into out.
void encode_calib_problem(const CalibProblem& problem, const CalibrationOptions& options, double* out);
// The doubles of an encoded problem of `views` views of a target of `points` points.
std::size_t calib_problem_doubles(int views, int points);

// The ray error in px (+inf if a grid pixel cannot be undistorted by either camera).
double ray_error_px(const Camera& truth, const Camera& estimate, double width, double height);

struct CalibTrialScore {
    bool failed = true;
    double focal_rel = 0;  // +inf when no camera
    double ray_px = 0;     // +inf when no camera
    double ms = 0;
    bool within_2sd = false;  // |f_est - f| <= 2 times the stated deviation of the focal
};
// focal_sd: the estimate's stated standard deviation of the focal (fx's), +inf if unknown.
CalibTrialScore score_calibration(const CalibProblem& problem, bool has_camera, const Camera& estimate, double focal_sd,
                                  double ms);

// Percentiles by nearest rank (the median of an even count is the lower middle value); failures
// take part with their errors (infinite when no camera).
struct CalibReport {
    std::uint64_t trials = 0, failures = 0;
    std::uint64_t within_2sd = 0;  // trials whose focal error is within twice its stated deviation
    double median_focal_rel = 0, p90_focal_rel = 0, median_ray_px = 0, p90_ray_px = 0;
    double median_ms = 0;
};

// The report's figures over scores (at least one), `trials` already set.
void summarize(const std::vector<CalibTrialScore>& scores, CalibReport* report);

using CalibAccumulator = TrialAccumulator<CalibTrialScore, CalibReport>;

std::string to_json(const CalibReport& report);

}  // namespace lambdatwist
