#include "lambdatwist/eval/pnp_scoring.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/pose_io.hpp"
#include "eval/report_format.hpp"

namespace lambdatwist {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void encode_pnp_estimate(const PnPEstimate& e, int n, double* out) {
    *out++ = e.has_pose ? 1 : 0;
    detail::write_rt(e.R, e.t, out);
    *out++ = e.ms;
    for (int i = 0; i < n; ++i) *out++ = i < static_cast<int>(e.inliers.size()) && e.inliers[i] ? 1 : 0;
}

PnPEstimate decode_pnp_estimate(const double* in, int n) {
    PnPEstimate e;
    e.has_pose = *in++ != 0;
    detail::read_rt(in, &e.R, &e.t);
    e.ms = *in++;
    e.inliers.resize(n);
    for (int i = 0; i < n; ++i) e.inliers[i] = in[i] != 0;
    return e;
}

double rotation_error_deg(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
    const Eigen::Matrix3d D = Ra * Rb.transpose();
    // D = exp([theta w]x): its skew part is sin(theta) w, its trace 1 + 2 cos(theta).
    const double s = 0.5 * Eigen::Vector3d(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1)).norm();
    const double c = 0.5 * (D.trace() - 1);
    return std::atan2(s, c) * (180.0 / 3.14159265358979323846);
}

PnPTrialScore score_pnp_trial(const PnPTrial& trial, const PnPEstimate& e) {
    PnPTrialScore s{kInf, kInf, false, 0, 0, e.ms};
    if (!e.has_pose || !e.R.allFinite() || !e.t.allFinite()) return s;
    s.rotation_deg = rotation_error_deg(e.R, trial.R);
    const Eigen::Vector3d c_true = -trial.R.transpose() * trial.t;
    const Eigen::Vector3d c_est = -e.R.transpose() * e.t;
    s.centre_relative = (c_est - c_true).norm() / c_true.norm();
    if (!std::isfinite(s.rotation_deg)) s.rotation_deg = kInf;
    if (!std::isfinite(s.centre_relative)) s.centre_relative = kInf;
    s.success = s.rotation_deg < kPnPSuccessRotationDeg && s.centre_relative < kPnPSuccessCentreRelative;
    int true_inliers = 0, found = 0, correct = 0;
    for (std::size_t i = 0; i < trial.inliers.size(); ++i) {
        const bool est = i < e.inliers.size() && e.inliers[i];
        true_inliers += trial.inliers[i];
        found += est;
        correct += est && trial.inliers[i];
    }
    s.recall = true_inliers ? static_cast<double>(correct) / true_inliers : 1.0;
    s.precision = found ? static_cast<double>(correct) / found : 0.0;
    return s;
}

void summarize(const std::vector<PnPTrialScore>& scores, PnPReport* report) {
    PnPReport& r = *report;
    std::vector<double> rot, pos, ms;
    double recall = 0, precision = 0, ms_sum = 0;
    for (const PnPTrialScore& s : scores) {
        r.successes += s.success;
        r.no_pose += std::isinf(s.rotation_deg);
        rot.push_back(s.rotation_deg);
        pos.push_back(s.centre_relative);
        ms.push_back(s.ms);
        recall += s.recall;
        precision += s.precision;
        ms_sum += s.ms;
    }
    const double n = static_cast<double>(r.trials);
    r.success = static_cast<double>(r.successes) / n;
    detail::median_p90(rot, &r.median_rot_deg, &r.p90_rot_deg);
    detail::median_p90(pos, &r.median_pos_rel, &r.p90_pos_rel);
    r.recall = recall / n;
    r.precision = precision / n;
    r.median_ms = detail::nearest_rank_percentile(ms, 0.5);
    r.mean_ms = ms_sum / n;
}

// 9 significant digits: enough for any comparison the bench makes.
static std::string json_number(double v) { return detail::json_number(v, 9); }

std::string to_json(const PnPReport& r, const std::string& extra) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "\"trials\":%llu,\"successes\":%llu,\"no_pose\":%llu,",
                  static_cast<unsigned long long>(r.trials), static_cast<unsigned long long>(r.successes),
                  static_cast<unsigned long long>(r.no_pose));
    return "{" + extra + buf + "\"success\":" + json_number(r.success) +
           ",\"median_rot_deg\":" + json_number(r.median_rot_deg) + ",\"p90_rot_deg\":" + json_number(r.p90_rot_deg) +
           ",\"median_pos_rel\":" + json_number(r.median_pos_rel) + ",\"p90_pos_rel\":" + json_number(r.p90_pos_rel) +
           ",\"recall\":" + json_number(r.recall) + ",\"precision\":" + json_number(r.precision) +
           ",\"median_ms\":" + json_number(r.median_ms) + ",\"mean_ms\":" + json_number(r.mean_ms) + "}";
}

}  // namespace lambdatwist
