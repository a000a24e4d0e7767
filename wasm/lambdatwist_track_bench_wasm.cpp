// The C ABI of the marker-tracking bench scenario and scorer (cpp/include/lambdatwist/eval/
// track_scenario.hpp): thin wrappers, so that the JS bench generates and scores with the same code
// as lambdatwist-native bench-track. Layouts as in wasm/abi.json (track_frame is the sequence
// file's).
#include <cstdint>
#include <vector>

#include "lambdatwist/eval/track_scenario.hpp"
#include "bench_scenario_wasm.hpp"

using namespace lambdatwist;

static_assert(kTrackFrameDoubles == c_abi::track_frame::doubles, "abi.json: track_frame");

// The scenario's constants in the track_scenario layout; returns its size.
LT_EXPORT std::int32_t lt_track_scenario(double* out) {
    namespace s = c_abi::track_scenario;
    return wasm::encode_scenario<s::sigmas, s::doubles>(
        {s::fx, s::fy, s::cx, s::cy, s::width, s::height, s::sigma_count}, kTrackCamera, kTrackSigmas,
        {{s::marker_size, kTrackMarkerSize}, {s::frames, kTrackFrames}, {s::frame_ms, kTrackFrameMs}}, out);
}

// Sequences first .. first + count - 1 at noise sigma (px) into out (kTrackFrames frames of 22
// doubles each). 0 or -1.
LT_EXPORT std::int32_t lt_track_generate(std::uint32_t seed_lo, std::uint32_t seed_hi, double sigma,
                                         std::uint32_t first, std::int32_t count, double* out) {
    const auto sequence = [](std::uint64_t seed, std::uint64_t index, double noise, double* at) {
        const std::vector<TrackFrame> frames = generate_track_sequence(seed, index, noise);
        for (int f = 0; f < kTrackFrames; ++f) encode_track_frame(frames[f], at + f * kTrackFrameDoubles);
    };
    return wasm::generate_trials(seed_lo, seed_hi, sigma, first, count,
                                 static_cast<std::size_t>(kTrackFrames) * kTrackFrameDoubles, sequence, out);
}

// Scores one estimator's estimates (track_estimate layout, one per frame) against `sequences`
// whole sequences of frames (track_frame layout) with the core's TrackAccumulator; the report's
// JSON into out (cap bytes, NUL-terminated). Returns the JSON's full length, or -1.
LT_EXPORT std::int32_t lt_track_score(const double* frames, const double* estimates, std::int32_t sequences, char* out,
                                      std::int32_t cap) {
    if (sequences < 0) return -1;
    namespace e = c_abi::track_estimate;
    TrackAccumulator acc;
    std::vector<TrackFrame> f(kTrackFrames);
    std::vector<TrackEstimate> est(kTrackFrames);
    for (std::int32_t s = 0; s < sequences; ++s) {
        for (int k = 0; k < kTrackFrames; ++k) {
            const std::size_t i = static_cast<std::size_t>(s) * kTrackFrames + k;
            f[k] = decode_track_frame(frames + i * kTrackFrameDoubles);
            const double* v = estimates + i * e::doubles;
            est[k].has_pose = v[e::has_pose] == 1;
            for (int j = 0; j < 9; ++j) est[k].R(j / 3, j % 3) = v[e::R + j];
            est[k].us = v[e::us];
        }
        acc.add(f, est);
    }
    return wasm::copy_string_out(to_json(acc.report()), out, cap);
}
