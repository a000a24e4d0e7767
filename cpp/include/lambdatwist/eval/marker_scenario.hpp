// The square-marker bench scenario and its scorer: seeded trials of one square marker
// seen by an HD web-AR camera, generated once here for every estimator the bench measures
// (lambdatwist from JS, js-aruco2, opencv.js and PyPI OpenCV, which read the trials from a
// file), and every estimator's poses scored by the same code.
//
// Camera: pinhole 1280 x 720, 60 degrees horizontal field of view (fx = fy = 640 / tan(30 deg)
// = 640 sqrt(3)), principal point at the centre, no distortion. Marker: a square of side 0.1 m,
// corners in solve_square_marker's order (marker.hpp; OpenCV's SOLVEPNP_IPPE_SQUARE order).
// Per trial, drawn until all four corners project inside the image:
//   - the distance from the camera centre to the marker's centre, uniform in [0.15, 2) m;
//   - the pixel of the marker's centre, uniform over the image (the centre lies on its ray);
//   - the tilt, the angle between the marker's normal (+z of the marker, towards the camera)
//     and the line from the marker's centre to the camera, uniform in [0, 75] degrees, about an
//     axis perpendicular to that line in a uniformly random direction;
//   - the in-plane rotation of the marker about its normal, uniform.
// Then each corner pixel gets Gaussian noise of standard deviation sigma (px). The noise is
// sigma times standard normals drawn after the geometry, so trial k has the same pose and the
// same unit noise at every sigma: the three sigmas of the bench see the same markers.
//
// Bit-identical on every platform (Random, and only + - * / sqrt); trial k depends only on
// (seed, k) and sigma, not on how many trials are requested.
//
// Trial file format (headerless little-endian float64, 20 values per trial):
//   R (9, row-major), t (3) of the true pose (lambda y = R x + t, x in the marker's frame, so t
//   is the marker's centre in the camera, metres), corner pixels (8: u0 v0 .. u3 v3, with noise).
//
// The scorer. Per trial an estimator returns up to two poses, the first its choice. Scored:
//   rotation error of the first pose (degrees, the angle of R_est R_true^T); a flip: the first
//   pose's rotation error above 5 degrees; within: one of the returned poses within 5 degrees;
//   position error of the first pose relative to the distance, |t_est - t_true| / |t_true|;
//   the largest reprojection error of the first pose over the four corners (px, against the
//   noisy corners the estimator was given); the time of the call (microseconds). A call that
//   returned no pose (or a non-finite one) is a failure: infinite errors, not a flip, not within.
//
// Result file format (headerless little-endian float64, 26 values per trial):
//   pose count (0, 1 or 2), R0 (9, row-major), t0 (3), R1 (9), t1 (3), microseconds per call.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/eval/scenario_camera.hpp"
#include "lambdatwist/eval/trial_accumulator.hpp"

namespace lambdatwist {

// fx = fy = 640 sqrt(3).
constexpr ScenarioCamera kMarkerCamera{1108.5125168440813, 1108.5125168440813, 640, 360, 1280, 720};
constexpr double kMarkerSize = 0.1;  // side, metres
constexpr double kMarkerMinDistance = 0.15, kMarkerMaxDistance = 2.0;
constexpr double kMarkerMaxTiltDeg = 75;
constexpr double kMarkerMaxTiltCos = 0.25881904510252074;  // cos(75 deg) = (sqrt(6) - sqrt(2)) / 4
constexpr double kMarkerFlipDeg = 5;
constexpr double kMarkerSigmas[3] = {0, 0.3, 1};  // the bench's noise levels, px

struct MarkerTrial {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double pixels[8];
};

MarkerTrial generate_marker_trial(std::uint64_t seed, std::uint64_t index, double sigma);

constexpr int kMarkerTrialDoubles = 20;
void encode_marker_trial(const MarkerTrial& trial, double* out);
MarkerTrial decode_marker_trial(const double* in);

// The corner of the square marker (side `size`) in its own frame: index 0..3 in the order above.
Eigen::Vector3d marker_corner(int index, double size);

struct MarkerResult {
    int count = 0;  // 0: no pose
    Eigen::Matrix3d R[2] = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
    Eigen::Vector3d t[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    double us = 0;
};

constexpr int kMarkerResultDoubles = 26;
void encode_marker_result(const MarkerResult& r, double* out);
MarkerResult decode_marker_result(const double* in);

struct MarkerTrialScore {
    bool failed;
    double rotation_deg;      // first pose; +inf when failed
    double min_rotation_deg;  // the better of the returned poses; +inf when failed
    double position_rel;      // first pose; +inf when failed
    double reprojection_px;   // first pose, largest over the corners; +inf when failed or behind
    double us;
};

MarkerTrialScore score_marker_trial(const MarkerTrial& trial, const MarkerResult& result);

// Aggregates over trials. Rates are fractions of all trials. Percentiles by nearest rank (the
// median of an even count is the lower middle value); failures take part with infinite errors.
struct MarkerReport {
    std::uint64_t trials = 0, failures = 0, flips = 0, within = 0;
    double failure_rate = 0, flip_rate = 0, within_rate = 0;
    double median_rot_deg = 0, p90_rot_deg = 0, median_pos_rel = 0;
    double median_us = 0, mean_us = 0;
};

// The report's figures over scores (at least one), `trials` already set.
void summarize(const std::vector<MarkerTrialScore>& scores, MarkerReport* report);

using MarkerAccumulator = TrialAccumulator<MarkerTrialScore, MarkerReport>;

// The report as one JSON object with the field names above (infinite values as null).
std::string to_json(const MarkerReport& report);

}  // namespace lambdatwist
