#include "lambdatwist/eval/marker_scenario.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/pose_io.hpp"
#include "eval/report_format.hpp"
#include "eval/scenario_random.hpp"
#include "lambdatwist/eval/pnp_scoring.hpp"

namespace lambdatwist {

namespace {

using detail::random_angle;
using detail::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kMarkerStream = 16;  // the trials' streams, apart from the PnP cases' 0-4

// The corners' signs in the marker's frame, in solve_square_marker's order.
constexpr double kCornerSign[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};

// A unit 2-vector (cos, sin) of an angle uniform in [0, 75 deg]: a uniform angle of the circle,
// kept when it falls in that arc (about one in five).
void random_tilt(SampleGenerator& rng, double* c, double* s) {
    for (;;) {
        random_angle(rng, c, s);
        if (*s >= 0 && *c >= kMarkerMaxTiltCos) return;
    }
}

// One draw of the geometry; false if a corner is behind the camera or outside the image.
bool draw_pose(SampleGenerator& rng, MarkerTrial* trial) {
    const ScenarioCamera& k = kMarkerCamera;
    const double distance = rng.uniform(kMarkerMinDistance, kMarkerMaxDistance);
    const double u0 = rng.uniform(0, k.width), v0 = rng.uniform(0, k.height);
    const Vec3 ray = detail::normalized(Vec3{{(u0 - k.cx) / k.fx, (v0 - k.cy) / k.fy, 1.0}});
    const detail::TargetFrame f = detail::draw_target_frame(rng, ray, distance, random_tilt);
    f.pose(&trial->R, &trial->t);
    const double h = kMarkerSize / 2;
    for (int i = 0; i < 4; ++i) {
        const Vec3 p = f.centre + f.ex * (kCornerSign[i][0] * h) + f.ey * (kCornerSign[i][1] * h);
        if (!(p[2] > 0)) return false;
        const double u = k.fx * (p[0] / p[2]) + k.cx, v = k.fy * (p[1] / p[2]) + k.cy;
        if (!(u >= 0 && u < k.width && v >= 0 && v < k.height)) return false;
        trial->pixels[2 * i] = u;
        trial->pixels[2 * i + 1] = v;
    }
    return true;
}

}  // namespace

Eigen::Vector3d marker_corner(int index, double size) {
    return Eigen::Vector3d(kCornerSign[index][0] * size / 2, kCornerSign[index][1] * size / 2, 0);
}

MarkerTrial generate_marker_trial(std::uint64_t seed, std::uint64_t index, double sigma) {
    // The data sets' stream and Gaussian (xoshiro256**, Marsaglia), used as a plain source here.
    SampleGenerator rng(Dataset::generic, detail::trial_seed(kMarkerStream, seed, index));
    MarkerTrial trial;
    while (!draw_pose(rng, &trial)) {}
    for (double& p : trial.pixels) p += sigma * rng.normal();
    return trial;
}

void encode_marker_trial(const MarkerTrial& trial, double* out) {
    detail::write_pose_corners(trial.R, trial.t, trial.pixels, out);
}

MarkerTrial decode_marker_trial(const double* in) {
    MarkerTrial trial;
    detail::read_pose_corners(in, &trial.R, &trial.t, trial.pixels);
    return trial;
}

void encode_marker_result(const MarkerResult& m, double* out) {
    *out++ = m.count;
    for (int p = 0; p < 2; ++p) detail::write_rt(m.R[p], m.t[p], out);
    *out = m.us;
}

MarkerResult decode_marker_result(const double* in) {
    MarkerResult m;
    const double count = *in++;
    m.count = count >= 2 ? 2 : count >= 1 ? 1 : 0;  // NaN or anything below 1: no pose
    for (int p = 0; p < 2; ++p) detail::read_rt(in, &m.R[p], &m.t[p]);
    m.us = *in;
    return m;
}

MarkerTrialScore score_marker_trial(const MarkerTrial& trial, const MarkerResult& m) {
    MarkerTrialScore s{true, kInf, kInf, kInf, kInf, m.us};
    if (m.count < 1 || !m.R[0].allFinite() || !m.t[0].allFinite()) return s;
    s.failed = false;
    s.rotation_deg = rotation_error_deg(m.R[0], trial.R);
    if (!std::isfinite(s.rotation_deg)) s.rotation_deg = kInf;
    s.min_rotation_deg = s.rotation_deg;
    if (m.count == 2 && m.R[1].allFinite() && m.t[1].allFinite()) {
        const double second = rotation_error_deg(m.R[1], trial.R);
        if (second < s.min_rotation_deg) s.min_rotation_deg = second;
    }
    s.position_rel = (m.t[0] - trial.t).norm() / trial.t.norm();
    if (!std::isfinite(s.position_rel)) s.position_rel = kInf;
    const ScenarioCamera& k = kMarkerCamera;
    double worst = 0;
    for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d p = m.R[0] * marker_corner(i, kMarkerSize) + m.t[0];
        if (!(p(2) > 0)) return s.reprojection_px = kInf, s;
        const double du = k.fx * (p(0) / p(2)) + k.cx - trial.pixels[2 * i];
        const double dv = k.fy * (p(1) / p(2)) + k.cy - trial.pixels[2 * i + 1];
        const double e = std::sqrt(du * du + dv * dv);
        if (!(e <= worst)) worst = e;  // NaN propagates as the worst
    }
    s.reprojection_px = std::isfinite(worst) ? worst : kInf;
    return s;
}

void summarize(const std::vector<MarkerTrialScore>& scores, MarkerReport* report) {
    MarkerReport& r = *report;
    std::vector<double> rot, pos, us;
    double us_sum = 0;
    for (const MarkerTrialScore& s : scores) {
        r.failures += s.failed;
        r.flips += !s.failed && !(s.rotation_deg <= kMarkerFlipDeg);
        r.within += s.min_rotation_deg <= kMarkerFlipDeg;
        rot.push_back(s.rotation_deg);
        pos.push_back(s.position_rel);
        us.push_back(s.us);
        us_sum += s.us;
    }
    const double n = static_cast<double>(r.trials);
    r.failure_rate = static_cast<double>(r.failures) / n;
    r.flip_rate = static_cast<double>(r.flips) / n;
    r.within_rate = static_cast<double>(r.within) / n;
    detail::median_p90(rot, &r.median_rot_deg, &r.p90_rot_deg);
    r.median_pos_rel = detail::nearest_rank_percentile(pos, 0.5);
    r.median_us = detail::nearest_rank_percentile(us, 0.5);
    r.mean_us = us_sum / n;
}

std::string to_json(const MarkerReport& r) {
    return detail::json_report(
        {LT_JSON_FIELD(r, trials), LT_JSON_FIELD(r, failures), LT_JSON_FIELD(r, flips), LT_JSON_FIELD(r, within)},
        {LT_JSON_FIELD(r, failure_rate), LT_JSON_FIELD(r, flip_rate), LT_JSON_FIELD(r, within_rate),
         LT_JSON_FIELD(r, median_rot_deg), LT_JSON_FIELD(r, p90_rot_deg), LT_JSON_FIELD(r, median_pos_rel),
         LT_JSON_FIELD(r, median_us), LT_JSON_FIELD(r, mean_us)});
}

}  // namespace lambdatwist
