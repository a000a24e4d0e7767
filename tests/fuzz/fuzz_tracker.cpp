// libFuzzer harness for the marker tracker: the wasm module's C ABI (lt_marker_tracker_*,
// compiled natively from wasm/tracker_wasm.cpp) on options and a sequence of up to 64 updates
// decoded from the input. Options: raw (every value through fuzz::special_value) or valid (a
// camera, a size and each tuning value from the default, 0, small, large or huge). Each update:
// corners of a moving marker (exact, noisy, or with one value made special, or three on a line),
// raw special corners, or none; a time that goes on, stays, goes back, jumps far, or is special;
// now and then a reset. Invariants: lt_marker_tracker_new makes a tracker exactly when the check
// is ok; each status is the one the header documents for the input (non_finite_input for a NaN or
// infinite time or corner, invalid_argument for a time not greater than the last accepted one,
// else ok); on ok every pose (candidates, pose, smoothed) is finite with R in SO(3), the flags and
// counts agree (has_pose: 1 or 2 candidates, branch -1 or one of them;
// predicted: a smoothed pose and no pose; restarted: frames == 1), margin, sigma and velocities
// finite; on anything else the result buffer is untouched and the tracker is unchanged: a copy
// made before the call and the tracker after it give the same bits on the next valid frame.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#include "abi.hpp"
#include "fuzz_input.hpp"
#include "lambdatwist/random.hpp"
#include "tracker_wasm.hpp"

using namespace lambdatwist;

namespace {

namespace opt = c_abi::marker_tracker_options;
namespace res = c_abi::marker_track_result;
constexpr int kResult = res::doubles;
constexpr double kSentinel = -12345.678;

void check_pose(const double* p, const char* what) {
    for (int k = 0; k < c_abi::pose::doubles; ++k) fuzz::check(std::isfinite(p[k]), what);
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = p[i];
    fuzz::check((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "R orthonormal");
    fuzz::check(std::fabs(R.determinant() - 1) <= 1e-9, "det R = 1");
}

void check_result(const double* r, bool corners_given) {
    const double count = r[res::count], branch = r[res::branch];
    const bool has_pose = r[res::has_pose] != 0, has_smoothed = r[res::has_smoothed] != 0;
    for (int f : {res::has_pose, res::has_smoothed, res::predicted, res::settled, res::restarted})
        fuzz::check(r[f] == 0 || r[f] == 1, "flags are 0 or 1");
    fuzz::check(count == 0 || count == 1 || count == 2, "0, 1 or 2 candidates");
    fuzz::check(r[res::frame_status] >= 0 && r[res::frame_status] < c_abi::pnp_status_count &&
                    r[res::frame_status] == std::floor(r[res::frame_status]),
                "frame_status a PnPStatus");
    fuzz::check((count > 0) == (r[res::frame_status] == 0 && corners_given), "candidates exactly when solved");
    for (int k = 0; k < count; ++k) {
        const double* p = r + res::poses + k * c_abi::marker_pose::doubles;
        check_pose(p, "finite candidate");
        fuzz::check(std::isfinite(p[c_abi::marker_pose::rms_error]) && p[c_abi::marker_pose::rms_error] >= 0,
                    "candidate rms finite, >= 0");
    }
    fuzz::check(!has_pose || count > 0, "a pose only from candidates");
    if (has_pose) {
        check_pose(r + res::pose, "finite pose");
        fuzz::check(branch == -1 || (branch >= 0 && branch < count), "branch -1 or a candidate");
        fuzz::check(has_smoothed, "a pose has a smoothed pose");
        fuzz::check(r[res::frames] >= 1, "frames >= 1 with a pose");
    }
    if (has_smoothed) check_pose(r + res::smoothed, "finite smoothed pose");
    fuzz::check(r[res::predicted] == 0 || (has_smoothed && !has_pose), "predicted: smoothed without a pose");
    fuzz::check(r[res::restarted] == 0 || (has_pose && r[res::frames] == 1), "restarted: a pose, frames 1");
    fuzz::check(std::isfinite(r[res::margin]) && r[res::margin] >= 0 && r[res::margin] <= 1e3, "margin in [0, 1e3]");
    fuzz::check(r[res::corner_sigma] > 0 && std::isfinite(r[res::corner_sigma]), "corner_sigma > 0 and finite");
    for (int i = 0; i < 3; ++i)
        fuzz::check(std::isfinite(r[res::angular_velocity + i]) && std::isfinite(r[res::velocity + i]),
                    "finite velocities");
}

// A tuning value: the default, 0, small, large, huge, or special.
double tuning(fuzz::Reader& r, double fallback) {
    const std::uint8_t c = r.byte();
    switch (c % 8) {
        case 0:
        case 1: return fallback;
        case 2: return 0;
        case 3: return (c >> 3) / 16.0;
        case 4: return (c >> 3) * 10.0;
        case 5: return 1e6 * ((c >> 3) + 1);
        case 6: return 1e300;
        default: return fuzz::special_value(r);
    }
}

// The options layout: raw values, or a usable camera and size and fuzzed tuning.
void decode_options(fuzz::Reader& r, double o[opt::doubles]) {
    if (r.byte() % 4 == 0) {
        for (int k = 0; k < opt::doubles; ++k) o[k] = fuzz::special_value(r);
        return;
    }
    for (int k = 0; k < opt::doubles; ++k) o[k] = 0;
    namespace cam = c_abi::camera;
    o[opt::size] = 0.02 + r.byte() / 256.0;
    o[opt::camera + cam::fx] = 200 + 8 * r.byte();
    o[opt::camera + cam::fy] = o[opt::camera + cam::fx] * (0.9 + r.byte() / 1280.0);
    o[opt::camera + cam::cx] = 320 + r.byte();
    o[opt::camera + cam::cy] = 240 + r.byte();
    if (r.byte() % 2) o[opt::camera + cam::k1] = (static_cast<int>(r.byte()) - 128) / 1280.0;
    const MarkerTrackerOptions d;
    o[opt::corner_sigma] = tuning(r, d.corner_sigma);
    o[opt::rotation_noise] = tuning(r, d.rotation_noise);
    o[opt::translation_noise] = tuning(r, d.translation_noise);
    o[opt::switch_penalty] = tuning(r, d.switch_penalty);
    o[opt::settle_margin] = tuning(r, d.settle_margin);
    o[opt::max_gap_ms] = tuning(r, d.max_gap_ms);
}

// A marker moving in front of the camera: its pose drifts a little from frame to frame.
struct Marker {
    CameraPose pose;
    Eigen::Vector3d w, v;  // per frame: rotation vector, translation
    double size = 0.1;

    void corners(const double* o, double out[8]) const {
        namespace cam = c_abi::camera;
        const double h = 0.5 * size;
        const double X[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
        for (int i = 0; i < 4; ++i) {
            const Eigen::Vector3d x = pose.R * Eigen::Vector3d(X[i][0], X[i][1], 0) + pose.t;
            out[2 * i] = o[opt::camera + cam::fx] * x(0) / x(2) + o[opt::camera + cam::cx];
            out[2 * i + 1] = o[opt::camera + cam::fy] * x(1) / x(2) + o[opt::camera + cam::cy];
        }
    }
    void step() {
        const double a = w.norm();
        if (a > 0) pose.R = Eigen::AngleAxisd(a, w / a).toRotationMatrix() * pose.R;
        pose.t += v;
    }
};

Marker start_marker(fuzz::Reader& r, const double* o) {
    Xoshiro256 g(r.u64());
    Marker m;
    m.size = std::isfinite(o[opt::size]) && o[opt::size] > 0 ? o[opt::size] : 0.1;
    const Eigen::Vector3d axis(g.uniform(-1, 1), g.uniform(-1, 1), 0);
    const double tilt = g.uniform(0, 1.4);
    const double spin = g.uniform(-3.2, 3.2);
    m.pose.R = (axis.norm() > 1e-6 ? Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix()
                                   : Eigen::Matrix3d::Identity()) *
               Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double d = m.size * (2 + 100 * g.uniform(0, 1) * g.uniform(0, 1));
    m.pose.t = Eigen::Vector3d(g.uniform(-0.3, 0.3) * d, g.uniform(-0.2, 0.2) * d, d);
    const double speed = (r.byte() % 4) * 0.02;
    m.w = Eigen::Vector3d(g.uniform(-1, 1), g.uniform(-1, 1), g.uniform(-1, 1)) * speed;
    m.v = Eigen::Vector3d(g.uniform(-1, 1), g.uniform(-1, 1), g.uniform(-1, 1)) * speed * m.size;
    return m;
}

bool all_finite(const double* v, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    fuzz::Reader r{data, size};
    // Exact-size heap buffers: ASan flags any access past them.
    std::unique_ptr<double[]> options(new double[opt::doubles]);
    decode_options(r, options.get());
    const std::int32_t checked = lt_marker_tracker_check(options.get());
    fuzz::check(checked >= 0 && checked < c_abi::pnp_status_count, "check: a PnPStatus");
    MarkerTracker* tracker = lt_marker_tracker_new(options.get());
    fuzz::check((tracker != nullptr) == (checked == 0), "a tracker exactly when the check is ok");
    if (!tracker) return 0;

    Marker marker = start_marker(r, options.get());
    std::unique_ptr<double[]> corners(new double[8]), result(new double[kResult]);
    std::unique_ptr<double[]> probe_a(new double[kResult]), probe_b(new double[kResult]);
    Xoshiro256 noise(r.u64());
    bool has_time = false;
    double last_time = 0, time = 0;
    for (int u = 0; u < 64 && !r.exhausted(); ++u) {
        const std::uint8_t op = r.byte();
        if (op == 255) {
            lt_marker_tracker_reset(tracker);
            has_time = false;
            continue;
        }
        marker.step();
        // The corners.
        const double* c = corners.get();
        switch (op % 8) {
            case 0:
            case 1: c = nullptr; break;
            case 2: marker.corners(options.get(), corners.get()); break;
            case 3: {
                const std::uint8_t e = r.byte();
                marker.corners(options.get(), corners.get());
                if (e % 2)
                    corners[e / 2 % 8] = fuzz::special_value(r);
                else  // corner 2 on the line through corners 0 and 1
                    for (int k = 0; k < 2; ++k) corners[4 + k] = 2 * corners[2 + k] - corners[k];
                break;
            }
            case 4:
                for (int k = 0; k < 8; ++k) corners[k] = fuzz::special_value(r);
                break;
            default: {
                marker.corners(options.get(), corners.get());
                const double sigma = (op >> 6) * 0.5;
                for (int k = 0; k < 8; ++k) corners[k] += sigma * noise.uniform(-1.7, 1.7);
            }
        }
        // The time.
        const std::uint8_t t = r.byte();
        switch (t % 8) {
            case 0:
            case 1:
            case 2: time = last_time + 33.3 + (t >> 3) * 0.25; break;
            case 3: time = last_time; break;
            case 4: time = last_time - 1 - (t >> 3); break;
            case 5: time = last_time + std::ldexp(1.0, t >> 3); break;  // up to 2^31 ms later
            case 6: time = (t >> 3) % 2 ? 1e300 : -1e300; break;
            default: time = fuzz::special_value(r);
        }
        const bool corners_finite = !c || all_finite(c, 8);
        const bool finite = std::isfinite(time) && corners_finite;
        const bool increasing = !has_time || time > last_time;

        const MarkerTracker before = *tracker;
        for (int k = 0; k < kResult; ++k) result[k] = kSentinel;
        const std::int32_t status = lt_marker_tracker_update(tracker, c, time, result.get());
        if (!finite)
            fuzz::check(status == static_cast<int>(PnPStatus::non_finite_input) ||
                            (!increasing && status == static_cast<int>(PnPStatus::invalid_argument)),
                        "NaN or infinity: non_finite_input");
        else if (!increasing)
            fuzz::check(status == static_cast<int>(PnPStatus::invalid_argument),
                        "time not increasing: invalid_argument");
        else
            fuzz::check(status == 0, "valid frame: ok");
        if (status == 0) {
            check_result(result.get(), c != nullptr);
            has_time = true;
            last_time = time;
            continue;
        }
        for (int k = 0; k < kResult; ++k) fuzz::check(result[k] == kSentinel, "result untouched unless ok");
        // Unchanged: the copy from before the call and the tracker give the same next frame.
        MarkerTracker after = *tracker;
        MarkerTracker copy = before;
        const double next = has_time ? last_time + 33.3 : 0;
        if (has_time && !(next > last_time)) continue;  // last_time too large to step past
        double exact[8];
        marker.corners(options.get(), exact);
        const double* probe_corners = all_finite(exact, 8) ? exact : nullptr;
        const std::int32_t sa = lt_marker_tracker_update(&copy, probe_corners, next, probe_a.get());
        const std::int32_t sb = lt_marker_tracker_update(&after, probe_corners, next, probe_b.get());
        fuzz::check(sa == 0 && sb == 0, "the probe frame is valid");
        fuzz::check(std::memcmp(probe_a.get(), probe_b.get(), kResult * sizeof(double)) == 0,
                    "a rejected frame leaves the tracker unchanged");
    }
    lt_marker_tracker_delete(tracker);
    return 0;
}
