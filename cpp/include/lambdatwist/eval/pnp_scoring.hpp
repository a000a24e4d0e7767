// The PnP bench metrics, computed once here for every estimator: lambdatwist native
// and wasm, and the peers' poses read back from their result files.
//
// Per trial: rotation error (degrees, the angle of R_est R_true^T), camera-centre error relative
// to the true camera's distance from the origin, success (rotation error < 5 deg and centre
// error < 5%), inlier recall and precision of the estimator's mask against the true one, and the
// time of the call. A call that returned no pose (or a non-finite one) has infinite errors and
// counts 0 recall and 0 precision.
//
// Estimate file format (headerless little-endian float64, 14 + n values per trial):
//   has_pose (1 or 0), R (9, row-major), t (3), ms per call (1), inlier mask (n: 1 or 0).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/eval/pnp_scenario.hpp"
#include "lambdatwist/eval/trial_accumulator.hpp"

namespace lambdatwist {

constexpr double kPnPSuccessRotationDeg = 5.0;
constexpr double kPnPSuccessCentreRelative = 0.05;

struct PnPEstimate {
    bool has_pose = false;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    double ms = 0;
    std::vector<std::uint8_t> inliers;  // n values; empty counts as no inlier reported
};

inline int pnp_estimate_doubles(int n) { return 14 + n; }
void encode_pnp_estimate(const PnPEstimate& e, int n, double* out);
PnPEstimate decode_pnp_estimate(const double* in, int n);

// Angle of R_a R_b^T in degrees, accurate near 0 (atan2 of its sine and cosine parts).
double rotation_error_deg(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb);

struct PnPTrialScore {
    double rotation_deg;     // +inf without a pose
    double centre_relative;  // |c_est - c_true| / |c_true|; +inf without a pose
    bool success;
    double recall, precision;
    double ms;
};

PnPTrialScore score_pnp_trial(const PnPTrial& trial, const PnPEstimate& estimate);

// Aggregates over trials. Percentiles by nearest rank (the median of an even count is the lower
// middle value); infinite errors take part, so a median is infinite once half the trials fail.
struct PnPReport {
    std::uint64_t trials = 0, successes = 0, no_pose = 0;
    double success = 0;  // fraction
    double median_rot_deg = 0, p90_rot_deg = 0;
    double median_pos_rel = 0, p90_pos_rel = 0;
    double recall = 0, precision = 0;  // means over trials
    double median_ms = 0, mean_ms = 0;
};

// The report's figures over scores (at least one), `trials` already set.
void summarize(const std::vector<PnPTrialScore>& scores, PnPReport* report);

using PnPAccumulator = TrialAccumulator<PnPTrialScore, PnPReport>;

// The report as one JSON object with the field names above (infinite values as null); `extra`
// goes verbatim after the opening brace (e.g. "\"name\":\"...\","). Every tool's rows use it.
std::string to_json(const PnPReport& report, const std::string& extra = "");

}  // namespace lambdatwist
