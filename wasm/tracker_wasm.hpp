// The marker tracker's C ABI (tracker_wasm.cpp), declared for its native callers: lambdatwist-native's
// track-run and the tracker fuzz harness call the wasm module's code compiled natively.
// Layouts (wasm/abi.json, abi.hpp): marker_tracker_options in, marker_track_result out.
#pragma once

#include <cstdint>

#include "lambdatwist/marker_tracker.hpp"

extern "C" {

// The PnPStatus of MarkerTracker::check on the options: ok, invalid_argument, invalid_camera or
// non_finite_input (size NaN).
std::int32_t lt_marker_tracker_check(const double* options);

// A new tracker, or null when the options fail lt_marker_tracker_check or memory is exhausted.
lambdatwist::MarkerTracker* lt_marker_tracker_new(const double* options);

// One frame: corners8 (8 pixels, solve_square_marker's order) or null when the marker was not
// seen, at time_ms. Returns the PnPStatus of MarkerTracker::update; since the options passed
// lt_marker_tracker_new's check, invalid_argument means time_ms is not greater than the last
// frame's. result (marker_track_result, every field written) on ok only; on anything else the
// tracker is as before the call.
std::int32_t lt_marker_tracker_update(lambdatwist::MarkerTracker* tracker, const double* corners8, double time_ms,
                                      double* result);

// Starts over: the next frame with corners starts a track, and any time is accepted.
void lt_marker_tracker_reset(lambdatwist::MarkerTracker* tracker);

void lt_marker_tracker_delete(lambdatwist::MarkerTracker* tracker);
}

namespace lambdatwist::wasm {

// o in the marker_tracker_options layout, as lt_marker_tracker_new and lt_marker_tracker_check
// read it.
void encode_tracker_options(const MarkerTrackerOptions& o, double* out);

}  // namespace lambdatwist::wasm
