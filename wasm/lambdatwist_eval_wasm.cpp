// The C ABI of the evaluation wasm module (lambdatwist/eval in JS): the dataset generator, the
// fourth-point generator and the Table 1 scorer (the PnP scenario is in
// lambdatwist_pnp_bench_wasm.cpp). No solver: every solver's poses, lambdatwist's included, are
// solved elsewhere (the production module) and scored here alike. Layouts:
//   sample:  30 float64 = the dataset file format (see lambdatwist/eval/dataset.hpp)
//   pose:    19 float64 = R (9, row-major), t (3), q (4, w first), camera centre (3)
#include <cstdint>
#include <cstring>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/scoring.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;
using lambdatwist::wasm::decode_pose_rt;

LT_EXPORT std::int32_t lt_sample_doubles() { return kSampleDoubles; }

// Generators: a handle keeps the stream, so samples can be drawn in chunks.
LT_EXPORT SampleGenerator* lt_generator_new(std::int32_t dataset, std::uint32_t seed_lo, std::uint32_t seed_hi) {
    if (dataset < 0 || dataset >= kDatasetCount) return nullptr;
    const std::uint64_t seed = wasm::seed_of(seed_lo, seed_hi);
    return new SampleGenerator(static_cast<Dataset>(dataset), seed);
}
LT_EXPORT void lt_generator_next(SampleGenerator* g, std::int32_t n, double* samples_out) {
    for (std::int32_t i = 0; i < n; ++i) encode_sample(g->next(), samples_out + kSampleDoubles * i);
}
LT_EXPORT void lt_generator_delete(SampleGenerator* g) { delete g; }

// A fourth correspondence per sample (6 doubles: y4, x4), from the same pose.
LT_EXPORT void lt_fourth_points(std::int32_t dataset, std::uint32_t seed_lo, std::uint32_t seed_hi,
                                const double* samples, std::int32_t n, double* out) {
    if (dataset < 0 || dataset >= kDatasetCount) return;
    FourthPointGenerator gen(static_cast<Dataset>(dataset), wasm::seed_of(seed_lo, seed_hi));
    Eigen::Vector3d y4, x4;
    for (std::int32_t i = 0; i < n; ++i) {
        gen.next(decode_sample(samples + kSampleDoubles * i), &y4, &x4);
        for (int k = 0; k < 3; ++k) {
            out[6 * i + k] = y4(k);
            out[6 * i + 3 + k] = x4(k);
        }
    }
}

// Accuracy (paper Table 1) with the core's scorer, fed in chunks of samples and their poses.
LT_EXPORT AccuracyAccumulator* lt_accuracy_new() { return new AccuracyAccumulator(); }
// Scores given poses (19 doubles each, R and t read) against samples: for peers' output.
LT_EXPORT void lt_accuracy_add_poses(AccuracyAccumulator* acc, const double* samples, std::int32_t n,
                                     const double* poses, const std::uint8_t* counts) {
    for (std::int32_t i = 0; i < n; ++i) {
        const Sample s = decode_sample(samples + kSampleDoubles * i);
        CameraPose p[4];
        const int c = counts[i] > 4 ? 4 : counts[i];
        for (int k = 0; k < c; ++k) decode_pose_rt(poses + (4 * i + k) * kPoseDoubles, &p[k]);
        acc->add(score_sample(s, p, c));
    }
}
// Writes the report as JSON (json != 0, with `extra` after the brace) or text into out (cap
// bytes, NUL-terminated). Returns the full length; a result >= cap means it was cut.
LT_EXPORT std::int32_t lt_accuracy_report(AccuracyAccumulator* acc, std::int32_t json, const char* extra, char* out,
                                          std::int32_t cap) {
    const AccuracyReport r = acc->report();
    return wasm::copy_string_out(json ? to_json(r, extra ? extra : "") : to_text(r), out, cap);
}
// Per-sample errors in the order added (+inf where a sample has no valid pose).
LT_EXPORT std::int32_t lt_accuracy_count(AccuracyAccumulator* acc) {
    return static_cast<std::int32_t>(acc->errors().size());
}
LT_EXPORT void lt_accuracy_errors(AccuracyAccumulator* acc, double* out) {
    std::memcpy(out, acc->errors().data(), acc->errors().size() * sizeof(double));
}
LT_EXPORT void lt_accuracy_delete(AccuracyAccumulator* acc) { delete acc; }
