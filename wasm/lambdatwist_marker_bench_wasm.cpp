// The C ABI of the square-marker bench scenario and scorer (cpp/include/lambdatwist/eval/
// marker_scenario.hpp): thin wrappers, so that the JS bench generates and scores with the core.
// Layouts are those of the trial and result files (see the header), as in wasm/abi.json.
#include <cstdint>

#include "lambdatwist/eval/marker_scenario.hpp"
#include "bench_scenario_wasm.hpp"

using namespace lambdatwist;

static_assert(kMarkerTrialDoubles == c_abi::marker_trial::doubles, "abi.json: marker_trial");
static_assert(kMarkerResultDoubles == c_abi::marker_result::doubles, "abi.json: marker_result");

// The scenario's constants in the marker_scenario layout; returns its size.
LT_EXPORT std::int32_t lt_marker_scenario(double* out) {
    namespace s = c_abi::marker_scenario;
    return wasm::encode_scenario<s::sigmas, s::doubles>(
        {s::fx, s::fy, s::cx, s::cy, s::width, s::height, s::sigma_count}, kMarkerCamera, kMarkerSigmas,
        {{s::marker_size, kMarkerSize},
         {s::min_distance, kMarkerMinDistance},
         {s::max_distance, kMarkerMaxDistance},
         {s::max_tilt_deg, kMarkerMaxTiltDeg},
         {s::flip_deg, kMarkerFlipDeg}},
        out);
}

// Trials first .. first + count - 1 at noise sigma (px) into out (20 doubles each). 0 or -1.
LT_EXPORT std::int32_t lt_marker_generate(std::uint32_t seed_lo, std::uint32_t seed_hi, double sigma,
                                          std::uint32_t first, std::int32_t count, double* out) {
    const auto trial = [](std::uint64_t seed, std::uint64_t index, double noise, double* at) {
        encode_marker_trial(generate_marker_trial(seed, index, noise), at);
    };
    return wasm::generate_trials(seed_lo, seed_hi, sigma, first, count, kMarkerTrialDoubles, trial, out);
}

// Scores count results (26 doubles each) against their trials: per trial 4 values into
// per_trial (first pose's rotation error, the better pose's, position error, largest
// reprojection error; null-free: infinities as they are), the report's JSON into out (cap
// bytes, NUL-terminated). Returns the JSON's full length.
LT_EXPORT std::int32_t lt_marker_score(const double* trials, const double* results, std::int32_t count,
                                       double* per_trial, char* out, std::int32_t cap) {
    MarkerAccumulator acc;
    for (std::int32_t i = 0; i < count; ++i) {
        const MarkerTrialScore s = score_marker_trial(decode_marker_trial(trials + i * kMarkerTrialDoubles),
                                                      decode_marker_result(results + i * kMarkerResultDoubles));
        acc.add(s);
        namespace m = c_abi::marker_score;
        double* v = per_trial + m::doubles * i;
        v[m::rotation_deg] = s.rotation_deg;
        v[m::min_rotation_deg] = s.min_rotation_deg;
        v[m::position_rel] = s.position_rel;
        v[m::reprojection_px] = s.reprojection_px;
    }
    return wasm::copy_string_out(to_json(acc.report()), out, cap);
}
