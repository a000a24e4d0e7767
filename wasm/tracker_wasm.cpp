// The C ABI of the production wasm module, its tracking part: MarkerTracker
// (lambdatwist/marker_tracker.hpp) behind a handle (tracker_wasm.hpp). Layouts (wasm/abi.json):
// marker_tracker_options in, marker_track_result out. Runs once a frame, as the tracker does, so
// the wasm build compiles both for size (wasm/build.mjs). Compiled natively too, into
// lambdatwist-native (track-run) and the tracker fuzz harness.
#include <cstdint>
#include <new>

#include "tracker_wasm.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

namespace {

namespace opt = c_abi::marker_tracker_options;
namespace res = c_abi::marker_track_result;

static_assert(res::pose - res::poses == 2 * c_abi::marker_pose::doubles, "marker_track_result: two poses");
static_assert(res::smoothed - res::pose == c_abi::marker_pose::doubles, "marker_track_result: pose");
static_assert(res::angular_velocity - res::smoothed == c_abi::pose::doubles, "marker_track_result: smoothed");
static_assert(opt::corner_sigma - opt::camera == c_abi::camera::doubles, "marker_tracker_options: camera");

// The options' fields besides the camera (all double), each at its offset in the layout: what
// decode_options reads and wasm::encode_tracker_options writes.
constexpr struct {
    int at;
    double MarkerTrackerOptions::*field;
} kScalarOptions[] = {{opt::size, &MarkerTrackerOptions::size},
                      {opt::corner_sigma, &MarkerTrackerOptions::corner_sigma},
                      {opt::rotation_noise, &MarkerTrackerOptions::rotation_noise},
                      {opt::translation_noise, &MarkerTrackerOptions::translation_noise},
                      {opt::switch_penalty, &MarkerTrackerOptions::switch_penalty},
                      {opt::settle_margin, &MarkerTrackerOptions::settle_margin},
                      {opt::max_gap_ms, &MarkerTrackerOptions::max_gap_ms}};

MarkerTrackerOptions decode_options(const double* o) {
    MarkerTrackerOptions m;
    m.camera = wasm::decode_camera(o + opt::camera);
    for (const auto& f : kScalarOptions) m.*f.field = o[f.at];
    return m;
}

void encode_marker_pose(const MarkerPose& p, double* out) {
    encode_pose(p.pose, out + c_abi::marker_pose::pose);
    out[c_abi::marker_pose::rms_error] = p.rms_error;
}

// Every field, whatever count and the flags say, so that each frame's block is fully defined.
__attribute__((noinline)) void encode_result(const MarkerTrackResult& r, double* out) {
    for (int k = 0; k < 2; ++k) encode_marker_pose(r.poses[k], out + res::poses + k * c_abi::marker_pose::doubles);
    encode_marker_pose(r.pose, out + res::pose);
    encode_pose(r.smoothed, out + res::smoothed);
    for (int i = 0; i < 3; ++i) {
        out[res::angular_velocity + i] = r.angular_velocity[i];
        out[res::velocity + i] = r.velocity[i];
    }
    using R = MarkerTrackResult;
    wasm::encode_fields(r, out, wasm::field_at(res::margin, &R::margin),
                        wasm::field_at(res::corner_sigma, &R::corner_sigma), wasm::field_at(res::count, &R::count),
                        wasm::field_at(res::frame_status, &R::frame_status), wasm::field_at(res::branch, &R::branch),
                        wasm::field_at(res::frames, &R::frames), wasm::field_at(res::has_pose, &R::has_pose),
                        wasm::field_at(res::has_smoothed, &R::has_smoothed),
                        wasm::field_at(res::predicted, &R::predicted), wasm::field_at(res::settled, &R::settled),
                        wasm::field_at(res::restarted, &R::restarted));
}

}  // namespace

void wasm::encode_tracker_options(const MarkerTrackerOptions& o, double* out) {
    encode_camera(o.camera, out + opt::camera);
    for (const auto& f : kScalarOptions) out[f.at] = o.*f.field;
}

// Declared, with what each does, in tracker_wasm.hpp.
LT_EXPORT std::int32_t lt_marker_tracker_check(const double* options) {
    return static_cast<std::int32_t>(MarkerTracker::check(decode_options(options)));
}

LT_EXPORT MarkerTracker* lt_marker_tracker_new(const double* options) {
    const MarkerTrackerOptions o = decode_options(options);
    if (MarkerTracker::check(o) != PnPStatus::ok) return nullptr;
    return new (std::nothrow) MarkerTracker(o);
}

LT_EXPORT std::int32_t lt_marker_tracker_update(MarkerTracker* tracker, const double* corners8, double time_ms,
                                                double* result) {
    MarkerTrackResult r;
    const PnPStatus s = tracker->update(corners8, time_ms, &r);
    if (s == PnPStatus::ok) encode_result(r, result);
    return static_cast<std::int32_t>(s);
}

LT_EXPORT void lt_marker_tracker_reset(MarkerTracker* tracker) { tracker->reset(); }

LT_EXPORT void lt_marker_tracker_delete(MarkerTracker* tracker) { delete tracker; }
