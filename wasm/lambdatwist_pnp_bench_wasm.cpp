// The C ABI of the PnP bench scenario and scorer (cpp/include/lambdatwist/eval/pnp_scenario.hpp,
// pnp_scoring.hpp): thin wrappers, so that the JS bench generates and scores with the core.
// Layouts are those of the trial and estimate files (see the headers).
#include <cstdint>

#include "lambdatwist/eval/pnp_scenario.hpp"
#include "lambdatwist/eval/pnp_scoring.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

namespace {
bool valid_case(std::int32_t c) { return c >= 0 && static_cast<std::size_t>(c) < pnp_cases().size(); }

struct ScoreRun {
    int case_index;
    PnPAccumulator acc;
};
}  // namespace

LT_EXPORT std::int32_t lt_pnp_case_count() { return static_cast<std::int32_t>(pnp_cases().size()); }

// Case c: out = points, outlier fraction, outlier count, planar (0/1); returns its NUL-terminated
// name (static), or 0 for a bad index.
LT_EXPORT const char* lt_pnp_case(std::int32_t c, double* out) {
    if (!valid_case(c)) return nullptr;
    const PnPCase& k = pnp_cases()[c];
    out[0] = k.points;
    out[1] = k.outlier_fraction;
    out[2] = pnp_outlier_count(k);
    out[3] = k.planar ? 1 : 0;
    return k.name;
}

// fx, fy, cx, cy, width, height, noise sigma (px).
LT_EXPORT void lt_pnp_camera(double* out) {
    const double v[7] = {kPnPCamera.fx,    kPnPCamera.fy,     kPnPCamera.cx,  kPnPCamera.cy,
                         kPnPCamera.width, kPnPCamera.height, kPnPNoisePixels};
    for (int i = 0; i < 7; ++i) out[i] = v[i];
}

// Trials first .. first + count - 1 of case c into out (pnp_trial_doubles(n) each). 0 or -1.
LT_EXPORT std::int32_t lt_pnp_generate(std::int32_t c, std::uint32_t seed_lo, std::uint32_t seed_hi,
                                       std::uint32_t first, std::int32_t count, double* out) {
    if (!valid_case(c) || count < 0) return -1;
    const std::uint64_t seed = wasm::seed_of(seed_lo, seed_hi);
    const int n = pnp_cases()[c].points;
    for (std::int32_t i = 0; i < count; ++i)
        encode_pnp_trial(generate_pnp_trial(c, seed, first + static_cast<std::uint64_t>(i)),
                         out + i * pnp_trial_doubles(n));
    return 0;
}

LT_EXPORT ScoreRun* lt_pnp_score_new(std::int32_t c) { return valid_case(c) ? new ScoreRun{c, {}} : nullptr; }

// Scores count trials (trial file layout) against estimates (estimate file layout).
LT_EXPORT void lt_pnp_score_add(ScoreRun* run, const double* trials, const double* estimates, std::int32_t count) {
    const int n = pnp_cases()[run->case_index].points;
    for (std::int32_t i = 0; i < count; ++i)
        run->acc.add(score_pnp_trial(decode_pnp_trial(trials + i * pnp_trial_doubles(n), n),
                                     decode_pnp_estimate(estimates + i * pnp_estimate_doubles(n), n)));
}

// The report as JSON (to_json) into out (cap bytes, NUL-terminated); returns the full length.
LT_EXPORT std::int32_t lt_pnp_score_report(ScoreRun* run, char* out, std::int32_t cap) {
    return wasm::copy_string_out(to_json(run->acc.report()), out, cap);
}
LT_EXPORT void lt_pnp_score_delete(ScoreRun* run) { delete run; }
