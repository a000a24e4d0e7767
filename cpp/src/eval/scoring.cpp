#include "lambdatwist/eval/scoring.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/report_format.hpp"

namespace lambdatwist {

double pose_error(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    return (sample.t - t).cwiseAbs().sum() + (sample.R - R).cwiseAbs().sum();
}

bool pose_is_valid(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    if (!R.allFinite() || !t.allFinite()) return false;
    if (!(std::fabs(R.determinant() - 1) <= kValidityTolerance)) return false;
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().sum() <= kValidityTolerance)) return false;
    for (int i = 0; i < 3; ++i)
        if (!((R * sample.x[i] + t).dot(sample.y[i]) > 0)) return false;
    return true;
}

bool scale_free_success(const Sample& sample, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    // The angle of the relative rotation from its trace is inaccurate near 0 (1 - cos); from the
    // Frobenius distance it is not: |R - R_gen|_F = 2 sqrt(2) sin(angle / 2).
    const double chord = (R - sample.R).norm();
    const double angle = 2 * std::asin(std::min(1.0, chord / std::sqrt(8.0)));
    const Eigen::Vector3d c = -sample.R.transpose() * sample.t;
    double extent = 0;
    for (int i = 0; i < 3; ++i) extent = std::max(extent, (sample.x[i] - c).norm());
    return angle <= kScaleFreeThreshold && (t - sample.t).norm() <= kScaleFreeThreshold * extent;
}

SampleScore score_sample(const Sample& sample, const CameraPose* poses, int count) {
    SampleScore score{std::numeric_limits<double>::infinity(), false, count, 0, 0, 0};
    const CameraPose* kept[4];
    int num_kept = 0;
    for (int k = 0; k < count; ++k) {
        const CameraPose& p = poses[k];
        if (!pose_is_valid(sample, p.R, p.t)) {
            ++score.invalid;
            continue;
        }
        score.error = std::min(score.error, pose_error(sample, p.R, p.t));
        score.scale_free = score.scale_free || scale_free_success(sample, p.R, p.t);
        bool duplicate = false;
        for (int m = 0; m < num_kept && !duplicate; ++m)
            duplicate = (kept[m]->R - p.R).cwiseAbs().sum() <= kUniqueThreshold;
        if (duplicate) {
            ++score.duplicates;
        } else {
            ++score.unique;
            if (num_kept < 4) kept[num_kept++] = &p;
        }
    }
    return score;
}

void AccuracyAccumulator::add(const SampleScore& s) {
    ++totals_.samples;
    if (s.error <= kSuccessThreshold)
        ++totals_.successes;
    else
        ++totals_.failures;
    if (!s.scale_free) ++totals_.scale_free_failures;
    totals_.solutions += s.solutions;
    totals_.unique += s.unique;
    totals_.duplicates += s.duplicates;
    totals_.invalid += s.invalid;
    errors_.push_back(s.error);
}

AccuracyReport AccuracyAccumulator::report() const {
    AccuracyReport r = totals_;
    if (r.samples == 0) return r;
    r.mean_solutions = static_cast<double>(r.solutions) / static_cast<double>(r.samples);
    std::vector<double> e = errors_;
    r.p50 = detail::nearest_rank_percentile(e, 0.5);
    r.p90 = detail::nearest_rank_percentile(e, 0.9);
    r.p99 = detail::nearest_rank_percentile(e, 0.99);
    r.p999 = detail::nearest_rank_percentile(e, 0.999);
    r.max_error = *std::max_element(e.begin(), e.end());
    return r;
}

static std::string number(double v) { return detail::json_number(v, 6); }

std::string to_json(const AccuracyReport& r, const std::string& extra) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "\"samples\":%llu,\"successes\":%llu,\"failures\":%llu,\"scale_free_failures\":%llu,"
                  "\"solutions\":%llu,\"mean_solutions\":%.6f,\"unique\":%llu,\"duplicates\":%llu,\"invalid\":%llu,",
                  static_cast<unsigned long long>(r.samples), static_cast<unsigned long long>(r.successes),
                  static_cast<unsigned long long>(r.failures), static_cast<unsigned long long>(r.scale_free_failures),
                  static_cast<unsigned long long>(r.solutions), r.mean_solutions,
                  static_cast<unsigned long long>(r.unique), static_cast<unsigned long long>(r.duplicates),
                  static_cast<unsigned long long>(r.invalid));
    return "{" + extra + buf + "\"error_percentiles\":{\"p50\":" + number(r.p50) + ",\"p90\":" + number(r.p90) +
           ",\"p99\":" + number(r.p99) + ",\"p99.9\":" + number(r.p999) + "},\"max_error\":" + number(r.max_error) +
           "}";
}

std::string to_text(const AccuracyReport& r) {
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "samples         %llu\n"
                  "successes       %llu\n"
                  "failures        %llu\n"
                  "scale-free fail %llu\n"
                  "mean solutions  %.6f\n"
                  "unique          %llu\n"
                  "duplicates      %llu\n"
                  "invalid         %llu\n"
                  "error p50 %s  p90 %s  p99 %s  p99.9 %s  max %s\n",
                  static_cast<unsigned long long>(r.samples), static_cast<unsigned long long>(r.successes),
                  static_cast<unsigned long long>(r.failures), static_cast<unsigned long long>(r.scale_free_failures),
                  r.mean_solutions, static_cast<unsigned long long>(r.unique),
                  static_cast<unsigned long long>(r.duplicates), static_cast<unsigned long long>(r.invalid),
                  number(r.p50).c_str(), number(r.p90).c_str(), number(r.p99).c_str(), number(r.p999).c_str(),
                  number(r.max_error).c_str());
    return buf;
}

}  // namespace lambdatwist
