// The marker-tracking bench scenario and its scorer: seeded 10-second sequences (30 fps) of one
// square marker moving in front of an HD camera, generated once here for every estimator the bench
// measures (the tracker, per-frame branch choices, PyPI OpenCV), and every estimator's per-frame
// poses scored by the same code.
//
// Camera: pinhole 1280 x 720, fx = fy = 1000 px, principal point at the centre, no distortion.
// Marker: a square of side 0.1 m, corners in solve_square_marker's order (marker.hpp).
// A sequence (its own stream: depends only on (seed, index) and sigma):
//   - its ranges: distance band [d_lo, d_hi] = [d - h, d + h] within [0.3, 2] m, d log-uniform in
//     [0.3, 2) m, h = d times uniform [0.05, 0.3); the time between its motion's knots uniform in
//     [0.7, 2.5) s (its speed); its miss rate uniform in [0, 0.08); with probability 0.4 a burst of
//     3 to 45 missed frames starting in [30, 270);
//   - the motion: uniform cubic B-splines (C2: smooth position, velocity and acceleration) through
//     random knots of the distance (in the band), of the centre's pixel (the central 60 % of the
//     image in each axis), of the tilt (the marker's normal from the line of sight: the angle's
//     cosine uniform in [cos 70, cos 20 deg), its direction uniform; between knots the tilt passes
//     nearer the line of sight, where the two branches meet) and of the in-plane direction
//     (turning by at most 90 degrees from knot to knot);
//   - frame k at k * 1000 / 30 ms plus a uniform jitter in [-3, 3) ms;
//   - a frame's corners are missing when a corner leaves the image, at the miss rate and in the
//     burst; otherwise they get Gaussian noise of standard deviation sigma (sigma times standard
//     normals drawn on every frame, so that the sigmas see the same motion and the same unit noise).
// Bit-identical on every platform (+ - * / sqrt only).
//
// Sequence file format (headerless little-endian float64, 22 values per frame, 300 frames per
// sequence): time (ms), corners present (0 or 1), R (9, row-major), t (3) of the true pose, corners
// (8: u0 v0 .. u3 v3 with noise; 0 when missing).
//
// The scorer, per estimator, over the frames with corners: a frame's rotation error (degrees, the
// angle of R_est R_true^T; +inf without a pose); the rates of frames above 5 and above 15 degrees;
// the median and p95 error (nearest rank); the jitter, the rms over consecutive frames (k - 1, k)
// that both have corners and poses of the angle between the estimate's rotation change and the
// truth's, (R_k R_{k-1}^T)(T_k T_{k-1}^T)^T; the frames with corners but no pose, beyond the first
// frame of each sequence (`missing`); microseconds per update.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/eval/scenario_camera.hpp"

namespace lambdatwist {

constexpr ScenarioCamera kTrackCamera{1000, 1000, 640, 360, 1280, 720};
constexpr double kTrackMarkerSize = 0.1;
constexpr int kTrackFrames = 300;
constexpr double kTrackFrameMs = 1000.0 / 30.0;
constexpr double kTrackSigmas[2] = {0.5, 1};  // the bench's noise levels, px

struct TrackFrame {
    double time_ms = 0;
    bool detected = false;
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double corners[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

std::vector<TrackFrame> generate_track_sequence(std::uint64_t seed, std::uint64_t index, double sigma);

constexpr int kTrackFrameDoubles = 22;
void encode_track_frame(const TrackFrame& frame, double* out);
TrackFrame decode_track_frame(const double* in);

// One estimator's output for one frame.
struct TrackEstimate {
    bool has_pose = false;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    double us = 0;
};

struct TrackReport {
    std::uint64_t sequences = 0, frames = 0, missing = 0;  // frames: with corners
    double over5_rate = 0, over15_rate = 0;
    double median_rot_deg = 0, p95_rot_deg = 0, jitter_deg = 0;
    double median_us = 0, mean_us = 0;
};

class TrackAccumulator {
public:
    // One sequence's frames and the estimator's estimate for each (the same length).
    void add(const std::vector<TrackFrame>& frames, const std::vector<TrackEstimate>& estimates);
    TrackReport report() const;

private:
    std::uint64_t sequences_ = 0, missing_ = 0;
    std::vector<double> errors_, us_;
    double jitter2_ = 0;
    std::uint64_t jitter_count_ = 0;
};

// The report as one JSON object with the field names above (infinite values as null).
std::string to_json(const TrackReport& report);

}  // namespace lambdatwist
