// The C ABI of the square-marker bench scenario and scorer (cpp/include/lambdatwist/eval/
// marker_scenario.hpp): thin wrappers, so that the JS bench generates and scores with the core.
// Layouts are those of the trial and result files (see the header).
#include <cstdint>

#include "lambdatwist/eval/marker_scenario.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

// fx, fy, cx, cy, width, height, marker size, min and max distance, max tilt (deg), flip
// threshold (deg), the number of bench sigmas, then those sigmas (px): 12 + 3 values.
LT_EXPORT std::int32_t lt_marker_scenario(double* out) {
    const MarkerScenarioCamera& k = kMarkerCamera;
    const double v[12] = {k.fx,
                          k.fy,
                          k.cx,
                          k.cy,
                          k.width,
                          k.height,
                          kMarkerSize,
                          kMarkerMinDistance,
                          kMarkerMaxDistance,
                          kMarkerMaxTiltDeg,
                          kMarkerFlipDeg,
                          3};
    for (int i = 0; i < 12; ++i) out[i] = v[i];
    for (int i = 0; i < 3; ++i) out[12 + i] = kMarkerSigmas[i];
    return 15;
}

// Trials first .. first + count - 1 at noise sigma (px) into out (20 doubles each). 0 or -1.
LT_EXPORT std::int32_t lt_marker_generate(std::uint32_t seed_lo, std::uint32_t seed_hi, double sigma,
                                          std::uint32_t first, std::int32_t count, double* out) {
    if (count < 0 || !(sigma >= 0)) return -1;
    const std::uint64_t seed = (static_cast<std::uint64_t>(seed_hi) << 32) | seed_lo;
    for (std::int32_t i = 0; i < count; ++i)
        encode_marker_trial(generate_marker_trial(seed, first + static_cast<std::uint64_t>(i), sigma),
                            out + i * kMarkerTrialDoubles);
    return 0;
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
        const double v[4] = {s.rotation_deg, s.min_rotation_deg, s.position_rel, s.reprojection_px};
        for (int k = 0; k < 4; ++k) per_trial[4 * i + k] = v[k];
    }
    return wasm::copy_string_out(to_json(acc.report()), out, cap);
}
