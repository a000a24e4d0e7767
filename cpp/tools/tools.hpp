// What lambdatwist-native's source files share: the commands defined outside
// lambdatwist_native.cpp, the error report and the float64 files.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lambdatwist/calibration.hpp"

namespace lambdatwist::tools {

// Prints "lambdatwist-native: MESSAGE" to stderr; returns 2, the exit code of every error.
inline int error(const std::string& message) {
    std::fprintf(stderr, "lambdatwist-native: %s\n", message.c_str());
    return 2;
}
[[noreturn]] inline void fail(const std::string& message) { std::exit(error(message)); }

// Headerless little-endian float64 files, whatever the host's byte order.

// Reads every whole value of the file into *values; *trailing_bytes (if given) gets the size
// of a trailing partial value, which is not read. False if the file cannot be opened or read.
inline bool read_float64_file(const std::string& path, std::vector<double>* values,
                              std::size_t* trailing_bytes = nullptr) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    std::vector<unsigned char> bytes;
    unsigned char chunk[1 << 16];
    std::size_t got;
    while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) bytes.insert(bytes.end(), chunk, chunk + got);
    const bool ok = !std::ferror(f);
    std::fclose(f);
    if (!ok) return false;
    values->resize(bytes.size() / 8);
    for (std::size_t i = 0; i < values->size(); ++i) {
        std::uint64_t bits = 0;
        for (int b = 0; b < 8; ++b) bits |= static_cast<std::uint64_t>(bytes[8 * i + b]) << (8 * b);
        std::memcpy(&(*values)[i], &bits, 8);
    }
    if (trailing_bytes) *trailing_bytes = bytes.size() % 8;
    return true;
}

enum class WriteStatus { ok, cannot_open, write_failed };

// Creates or truncates the file and writes the values.
inline WriteStatus write_float64_file(const std::string& path, const std::vector<double>& values) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return WriteStatus::cannot_open;
    constexpr std::size_t kChunk = 4096;
    unsigned char bytes[8 * kChunk];
    bool ok = true;
    for (std::size_t i = 0; i < values.size() && ok; i += kChunk) {
        const std::size_t n = std::min(kChunk, values.size() - i);
        for (std::size_t k = 0; k < n; ++k) {
            std::uint64_t bits;
            std::memcpy(&bits, &values[i + k], 8);
            for (int b = 0; b < 8; ++b) bytes[8 * k + b] = static_cast<unsigned char>(bits >> (8 * b));
        }
        ok = std::fwrite(bytes, 1, 8 * n, f) == 8 * n;
    }
    return std::fclose(f) == 0 && ok ? WriteStatus::ok : WriteStatus::write_failed;
}

// robust (robust_command.cpp): the robust estimator on the problems of a file. Returns the
// exit code.
int cmd_robust(const std::string& input, const std::string& output);

// The PnP bench commands (pnp_bench.cpp): the scenario's trials, and the native
// robust estimator run on them, scored by the core's PnP scorer.
struct PnPBenchArgs {
    int case_index = -1;  // -1: every case
    std::uint64_t trials = 500, seed = 1;
    std::string input;   // a trial file of one case (needs case_index)
    std::string output;  // pnp-generate: the trial file; bench-pnp: the estimate file (one case)
    bool json = false;
};

// Both return the exit code; errors go to stderr with code 2.
int pnp_generate(const PnPBenchArgs& args);
int bench_pnp(const PnPBenchArgs& args);

// marker-generate and bench-marker (marker_bench.cpp): the square-marker scenario's
// trials at one sigma, and the three lambdatwist rows of its table natively at every sigma.
struct MarkerGenerateArgs {
    std::uint64_t trials = 1000, seed = 1;
    double sigma = 0;
    std::string output;
};
int marker_generate(const MarkerGenerateArgs& args);
int bench_marker(const MarkerGenerateArgs& args, bool json);  // sigma and output unused

// track-generate and bench-track (track_bench.cpp): the tracking scenario's sequences at one sigma,
// and the lambdatwist rows of its table natively at every sigma. track-run: the tracker through the
// wasm module's C ABI (wasm/tracker_wasm.cpp, compiled natively) on a track-generate file, a fresh
// tracker per sequence; per frame the update's status, then its marker_track_result (wasm/abi.json),
// as float64 (tests/node/tracker.test.ts compares the wasm module's results with them).
struct TrackArgs {
    std::uint64_t sequences = 200, seed = 1;
    double sigma = 1;
    std::string input, output;
    // The tracker's options (MarkerTrackerOptions' defaults when negative).
    double corner_sigma = -1, rotation_noise = -1, translation_noise = -1, switch_penalty = -1;
};
int track_generate(const TrackArgs& args);
int bench_track(const TrackArgs& args, bool json);  // sigma and output unused
int track_run(const TrackArgs& args);               // sequences, seed and sigma unused

// bench-calib (calib_bench.cpp): calibrate_camera on the calibration scenario's cases, with the
// options given (--distortion, --principal-point, --aspect, --centre-prior).
struct CalibBenchArgs {
    std::uint64_t trials = 50, seed = 1;
    CalibrationOptions options;
    bool json = false;
    bool oracle = false;  // bench-calib --oracle: the information bound's rows beside calibrate_camera's
};
bool parse_distortion(const std::string& name, DistortionModel* model);  // none k1 k1k2 k1k2p1p2 full
int bench_calib(const CalibBenchArgs& args);
// calib-run: the wasm module's calibration C ABI (wasm/calibration_wasm.cpp, compiled natively)
// on one problem. Input (float64): width, height, the view count V, V point counts, the
// calibration_options layout (wasm/abi.json), then every view's pixels (2n each), then every
// view's points (3n each), optionally the true camera (9, as calib-generate writes). Output: the status, the calibration_result, V calibration_views
// (tests/node/calibration.test.ts compares the wasm module's results with them).
int calib_run(const std::string& input, const std::string& output);
// calib-generate: the scenario's problems of one case (0-3, kCalibCases) with the options, each a
// calib-run input followed by the true camera's 9 values (the camera layout).
int calib_generate(const CalibBenchArgs& args, int case_index, const std::string& output);
// calib-score: another estimator's cameras for a calib-generate file scored by the scenario's
// scorer. Estimates (float64, 11 per problem): ok (0 or 1), the camera (9, the camera layout), ms.
int calib_score(const std::string& input, const std::string& estimates, bool json);

}  // namespace lambdatwist::tools
