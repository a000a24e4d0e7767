// What the bench scenarios' C ABI files (lambdatwist_marker_bench_wasm.cpp,
// lambdatwist_track_bench_wasm.cpp) share: writing the scenario's constants (lt_*_scenario) and
// generating a run of its trials (lt_*_generate).
#pragma once

#include <cstddef>
#include <cstdint>

#include "wasm_abi.hpp"

namespace lambdatwist::wasm {

// Where a scenario's layout (marker_scenario, track_scenario) holds its camera and the count of
// its noise levels.
struct ScenarioCameraLayout {
    int fx, fy, cx, cy, width, height, sigma_count;
};

// One of a scenario's own constants and its offset in the scenario's layout.
struct ScenarioConstant {
    int at;
    double value;
};

// Writes a scenario's constants into out in its layout, which is Doubles long and ends with the
// noise levels (px) from offset Sigmas: the camera k (fx, fy, cx, cy, width, height), the noise
// levels and their count, and each of the scenario's own constants. Returns Doubles.
template <int Sigmas, int Doubles, class Camera, int N, std::size_t M>
std::int32_t encode_scenario(const ScenarioCameraLayout& at, const Camera& k, const double (&sigmas)[N],
                             const ScenarioConstant (&constants)[M], double* out) {
    static_assert(Sigmas + N == Doubles, "abi.json: the scenario layout's sigmas");
    out[at.fx] = k.fx;
    out[at.fy] = k.fy;
    out[at.cx] = k.cx;
    out[at.cy] = k.cy;
    out[at.width] = k.width;
    out[at.height] = k.height;
    out[at.sigma_count] = N;
    for (int i = 0; i < N; ++i) out[Sigmas + i] = sigmas[i];
    for (const ScenarioConstant& c : constants) out[c.at] = c.value;
    return Doubles;
}

// Trials first .. first + count - 1 of a scenario at noise sigma (px), the seed given as its two
// 32-bit halves, one after another into out, each `doubles` long: generate(seed, index, sigma, at)
// writes trial index at `at`. Returns 0, or -1 (nothing written) for count < 0 or sigma not >= 0.
template <class Generate>
std::int32_t generate_trials(std::uint32_t seed_lo, std::uint32_t seed_hi, double sigma, std::uint32_t first,
                             std::int32_t count, std::size_t doubles, Generate generate, double* out) {
    if (count < 0 || !(sigma >= 0)) return -1;
    const std::uint64_t seed = seed_of(seed_lo, seed_hi);
    for (std::int32_t i = 0; i < count; ++i)
        generate(seed, first + static_cast<std::uint64_t>(i), sigma, out + static_cast<std::size_t>(i) * doubles);
    return 0;
}

}  // namespace lambdatwist::wasm
