// The paper's Table 1 metrics, computed once here for every solver the project measures
// (lambdatwist native and wasm, and peers' poses fed back through the same code).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/pose.hpp"

namespace lambdatwist {

constexpr double kSuccessThreshold = 1e-6;  // pose error at or below this is a success
constexpr double kUniqueThreshold = 1e-6;   // |R_i - R_j|_1 above this: distinct solutions
constexpr double kValidityTolerance = 1e-6;

// Pose error of the paper (Sect. 4.2): |t_gen - t|_1 + |R_gen - R|_1, element-wise.
double pose_error(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

// A returned pose is invalid if |det R - 1| > 1e-6, |R^T R - I|_1 > 1e-6, a point has a
// non-positive depth (R x_i + t) . y_i, or any value is not finite.
bool pose_is_valid(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

// Scale-free success: some valid pose has a rotation error (the angle of R_gen^T R) of at most
// 1e-6 rad and |t - t_gen| at most 1e-6 max_i |x_i - c| (c = -R_gen^T t_gen, the camera centre),
// so that a scene of 1 km is not judged by the absolute 1e-6 of pose_error.
constexpr double kScaleFreeThreshold = 1e-6;
bool scale_free_success(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

struct SampleScore {
    double error;     // min pose error over valid poses; +inf if there is none
    bool scale_free;  // scale_free_success for some valid pose
    int solutions;
    int unique;
    int duplicates;
    int invalid;
};

// Only R and t of each pose are read: q may be anything.
SampleScore score_sample(const Sample& sample, const CameraPose* poses, int count);

struct AccuracyReport {
    std::uint64_t samples = 0, successes = 0, failures = 0;
    std::uint64_t scale_free_failures = 0;  // samples with no scale-free success
    std::uint64_t solutions = 0, unique = 0, duplicates = 0, invalid = 0;
    double mean_solutions = 0;
    // Percentiles of the per-sample error (+inf when that many samples have no valid pose).
    double p50 = 0, p90 = 0, p99 = 0, p999 = 0, max_error = 0;
};

class AccuracyAccumulator {
public:
    void add(const SampleScore& score);
    AccuracyReport report() const;                                 // percentiles need the stored errors: O(n)
    const std::vector<double>& errors() const { return errors_; }  // per sample, in order added

private:
    AccuracyReport totals_;
    std::vector<double> errors_;
};

// One JSON object with every field of the report (infinite errors as null). `extra` is
// inserted verbatim after the opening brace (e.g. "\"dataset\":\"generic\",").
std::string to_json(const AccuracyReport& report, const std::string& extra = "");
std::string to_text(const AccuracyReport& report);

}  // namespace lambdatwist
