#include "lambdatwist/eval/track_scenario.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/pose_io.hpp"
#include "eval/report_format.hpp"
#include "eval/scenario_random.hpp"
#include "math/rotation_log.hpp"

namespace lambdatwist {

namespace {

using detail::cross;
using detail::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTrackStream = 17;  // apart from the PnP cases' 0-4 and the marker trials' 16
constexpr double kCornerSign[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
constexpr double kSeconds = kTrackFrames * kTrackFrameMs / 1000;

// Uniform cubic B-spline of knots c[i .. i + 3] at u in [0, 1).
template <class T>
T bspline(const T* c, double u) {
    const double u2 = u * u, u3 = u2 * u;
    const double b0 = (1 - 3 * u + 3 * u2 - u3) / 6, b1 = (3 * u3 - 6 * u2 + 4) / 6;
    const double b2 = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, b3 = u3 / 6;
    return c[0] * b0 + c[1] * b1 + c[2] * b2 + c[3] * b3;
}

struct Knots {
    double seconds;  // between knots
    std::vector<double> distance, u, v;
    std::vector<Vec3> tilt;   // in the line-of-sight frame (a0, b0, to_camera)
    std::vector<Vec3> plane;  // in-plane direction (x, y, 0) in that frame
};

Knots draw_knots(SampleGenerator& rng, double* miss_rate, int* burst_start, int* burst_length) {
    const ScenarioCamera& k = kTrackCamera;
    Knots K;
    const double d_mid = detail::log_uniform(rng, 0.3, 2.0), half = d_mid * rng.uniform(0.05, 0.3);
    const double d_lo = std::fmax(0.3, d_mid - half), d_hi = std::fmin(2.0, d_mid + half);
    K.seconds = rng.uniform(0.7, 2.5);
    *miss_rate = rng.uniform(0, 0.08);
    const bool burst = rng.uniform(0, 1) < 0.4;
    const int start = 30 + static_cast<int>(rng.uniform(0, 240));
    const int length = 3 + static_cast<int>(rng.uniform(0, 43));
    *burst_start = burst ? start : -1;
    *burst_length = burst ? length : 0;
    const int n = static_cast<int>(kSeconds / K.seconds) + 5;
    double pc = 1, ps = 0;  // in-plane direction, turned by at most 90 degrees per knot
    for (int i = 0; i < n; ++i) {
        K.distance.push_back(rng.uniform(d_lo, d_hi));
        K.u.push_back(rng.uniform(0.2, 0.8) * k.width);
        K.v.push_back(rng.uniform(0.2, 0.8) * k.height);
        const double gz = rng.uniform(0.3420201433256687, 0.9396926207859084);  // cos 70, cos 20 deg
        double gc, gs;
        detail::random_angle(rng, &gc, &gs);
        const double gr = std::sqrt(1 - gz * gz);
        const Vec3 g = {{gr * gc, gr * gs, gz}};
        K.tilt.push_back(g);
        double c, s;
        do detail::random_angle(rng, &c, &s);
        while (c < 0);
        const double nc = pc * c - ps * s, ns = pc * s + ps * c;
        const double inv = 1 / std::sqrt(nc * nc + ns * ns);
        pc = nc * inv;
        ps = ns * inv;
        K.plane.push_back(Vec3{{pc, ps, 0}});
    }
    return K;
}

// The true pose at time s (seconds).
void pose_at(const Knots& K, double s, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
    const ScenarioCamera& k = kTrackCamera;
    const double x = s / K.seconds;
    const int i = static_cast<int>(x);
    const double u = x - i;
    const double d = bspline(K.distance.data() + i, u);
    const double pu = bspline(K.u.data() + i, u), pv = bspline(K.v.data() + i, u);
    const Vec3 ray = detail::normalized(Vec3{{(pu - k.cx) / k.fx, (pv - k.cy) / k.fy, 1.0}});
    const Vec3 centre = ray * d;
    const Vec3 to_camera = ray * -1.0;
    const Vec3 a0 = detail::normalized(cross(Vec3{{1, 0, 0}}, to_camera));
    const Vec3 b0 = cross(to_camera, a0);
    const Vec3 g = bspline(K.tilt.data() + i, u);
    const Vec3 normal = detail::normalized(a0 * g[0] + b0 * g[1] + to_camera * g[2]);
    const Vec3 p = bspline(K.plane.data() + i, u);
    const Vec3 ref = a0 * p[0] + b0 * p[1];
    const Vec3 ex = detail::normalized(ref - normal * detail::dot(ref, normal));
    const Vec3 ey = cross(normal, ex);
    const Vec3 cols[3] = {ex, ey, normal};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) (*R)(r, c) = cols[c][r];
        (*t)(r) = centre[r];
    }
}

}  // namespace

std::vector<TrackFrame> generate_track_sequence(std::uint64_t seed, std::uint64_t index, double sigma) {
    SampleGenerator rng(Dataset::generic, detail::trial_seed(kTrackStream, seed, index));
    double miss_rate;
    int burst_start, burst_length;
    const Knots K = draw_knots(rng, &miss_rate, &burst_start, &burst_length);
    const ScenarioCamera& k = kTrackCamera;
    std::vector<TrackFrame> frames(kTrackFrames);
    for (int f = 0; f < kTrackFrames; ++f) {
        TrackFrame& fr = frames[f];
        fr.time_ms = f * kTrackFrameMs + rng.uniform(-3, 3);
        const double s = fr.time_ms > 0 ? fr.time_ms / 1000 : 0;
        pose_at(K, s, &fr.R, &fr.t);
        const bool missed = rng.uniform(0, 1) < miss_rate || (f >= burst_start && f < burst_start + burst_length);
        double noise[8];
        for (double& e : noise) e = rng.normal();
        bool inside = true;
        for (int c = 0; c < 4; ++c) {
            const Eigen::Vector3d X(kCornerSign[c][0] * kTrackMarkerSize / 2, kCornerSign[c][1] * kTrackMarkerSize / 2,
                                    0);
            const Eigen::Vector3d p = fr.R * X + fr.t;
            const double u = k.fx * (p(0) / p(2)) + k.cx, v = k.fy * (p(1) / p(2)) + k.cy;
            inside = inside && p(2) > 0 && u >= 0 && u < k.width && v >= 0 && v < k.height;
            fr.corners[2 * c] = u + sigma * noise[2 * c];
            fr.corners[2 * c + 1] = v + sigma * noise[2 * c + 1];
        }
        fr.detected = inside && !missed;
        if (!fr.detected)
            for (double& c : fr.corners) c = 0;
    }
    return frames;
}

void encode_track_frame(const TrackFrame& f, double* out) {
    *out++ = f.time_ms;
    *out++ = f.detected ? 1 : 0;
    detail::write_pose_corners(f.R, f.t, f.corners, out);
}

TrackFrame decode_track_frame(const double* in) {
    TrackFrame f;
    f.time_ms = *in++;
    f.detected = *in++ == 1;
    detail::read_pose_corners(in, &f.R, &f.t, f.corners);
    return f;
}

namespace {

double angle_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
    double a[9], b[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a[3 * r + c] = A(r, c), b[3 * r + c] = B(r, c);
    return detail::rotation_angle(a, b) * (180 / 3.14159265358979323846);
}

}  // namespace

void TrackAccumulator::add(const std::vector<TrackFrame>& frames, const std::vector<TrackEstimate>& est) {
    ++sequences_;
    bool first = true;
    for (std::size_t k = 0; k < frames.size() && k < est.size(); ++k) {
        if (!frames[k].detected) continue;
        const bool ok = est[k].has_pose && est[k].R.allFinite();
        errors_.push_back(ok ? angle_deg(est[k].R, frames[k].R) : kInf);
        us_.push_back(est[k].us);
        if (!ok && !first) ++missing_;
        first = false;
        if (ok && k > 0 && frames[k - 1].detected && est[k - 1].has_pose && est[k - 1].R.allFinite()) {
            const Eigen::Matrix3d de = est[k].R * est[k - 1].R.transpose();
            const Eigen::Matrix3d dt = frames[k].R * frames[k - 1].R.transpose();
            const double j = angle_deg(de, dt);
            jitter2_ += j * j;
            ++jitter_count_;
        }
    }
}

TrackReport TrackAccumulator::report() const {
    TrackReport r;
    r.sequences = sequences_;
    r.frames = errors_.size();
    r.missing = missing_;
    if (r.frames == 0) return r;
    std::uint64_t over5 = 0, over15 = 0;
    double us_sum = 0;
    for (double e : errors_) over5 += !(e <= 5), over15 += !(e <= 15);
    for (double u : us_) us_sum += u;
    const double n = static_cast<double>(r.frames);
    r.over5_rate = over5 / n;
    r.over15_rate = over15 / n;
    std::vector<double> e = errors_, u = us_;
    r.median_rot_deg = detail::nearest_rank_percentile(e, 0.5);
    r.p95_rot_deg = detail::nearest_rank_percentile(e, 0.95);
    r.jitter_deg = jitter_count_ ? std::sqrt(jitter2_ / static_cast<double>(jitter_count_)) : 0;
    r.median_us = detail::nearest_rank_percentile(u, 0.5);
    r.mean_us = us_sum / n;
    return r;
}

std::string to_json(const TrackReport& r) {
    return detail::json_report({LT_JSON_FIELD(r, sequences), LT_JSON_FIELD(r, frames), LT_JSON_FIELD(r, missing)},
                               {LT_JSON_FIELD(r, over5_rate), LT_JSON_FIELD(r, over15_rate),
                                LT_JSON_FIELD(r, median_rot_deg), LT_JSON_FIELD(r, p95_rot_deg),
                                LT_JSON_FIELD(r, jitter_deg), LT_JSON_FIELD(r, median_us), LT_JSON_FIELD(r, mean_us)});
}

}  // namespace lambdatwist
