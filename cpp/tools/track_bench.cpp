#include <chrono>
#include <cstdio>
#include <vector>

#include "abi.hpp"
#include "lambdatwist/eval/track_scenario.hpp"
#include "lambdatwist/marker.hpp"
#include "lambdatwist/marker_tracker.hpp"
#include "tools.hpp"
#include "tracker_wasm.hpp"
#include "wasm_abi.hpp"

namespace lambdatwist::tools {

namespace {

// The rows of the tracking table, natively: per-frame choices among solve_square_marker's two
// poses (the better-fitting one; the one nearest the previous frame's choice; the one nearest the
// truth, an oracle, not an estimator), and the tracker's pose and smoothed pose.
constexpr int kRows = 5;
constexpr const char* kRowNames[kRows] = {
    "per frame: lower rms (C++)", "per frame: nearest the previous (C++)", "oracle: branch nearest the truth (C++)",
    "lambdatwist MarkerTracker pose (C++)", "lambdatwist MarkerTracker smoothed (C++)"};

double distance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return 3 - (a.array() * b.array()).sum(); }

MarkerTrackerOptions tracker_options(const TrackArgs& a) {
    MarkerTrackerOptions o;
    o.size = kTrackMarkerSize;
    o.camera = Camera{kTrackCamera.fx, kTrackCamera.fy, kTrackCamera.cx, kTrackCamera.cy};
    if (a.corner_sigma >= 0) o.corner_sigma = a.corner_sigma;
    if (a.rotation_noise >= 0) o.rotation_noise = a.rotation_noise;
    if (a.translation_noise >= 0) o.translation_noise = a.translation_noise;
    if (a.switch_penalty >= 0) o.switch_penalty = a.switch_penalty;
    return o;
}

// Every row's estimates for one sequence.
void run_sequence(const TrackArgs& args, const std::vector<TrackFrame>& frames,
                  std::vector<TrackEstimate> rows[kRows]) {
    const Camera camera{kTrackCamera.fx, kTrackCamera.fy, kTrackCamera.cx, kTrackCamera.cy};
    for (int r = 0; r < kRows; ++r) rows[r].assign(frames.size(), TrackEstimate());
    bool has_previous = false;
    Eigen::Matrix3d previous;
    MarkerTracker tracker(tracker_options(args));
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const TrackFrame& f = frames[k];
        const auto t0 = std::chrono::steady_clock::now();
        MarkerTrackResult r;
        tracker.update(f.detected ? f.corners : nullptr, f.time_ms, &r);
        const auto t1 = std::chrono::steady_clock::now();
        const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
        rows[3][k] = {r.has_pose, r.pose.pose.R, us};
        rows[4][k] = {r.has_smoothed && !r.predicted, r.smoothed.R, us};
        if (!f.detected) continue;
        MarkerPose two[2];
        const auto s0 = std::chrono::steady_clock::now();
        const int count = solve_square_marker(f.corners, kTrackMarkerSize, camera, two);
        const auto s1 = std::chrono::steady_clock::now();
        const double solve_us = std::chrono::duration<double, std::micro>(s1 - s0).count();
        if (count == 0) continue;
        rows[0][k] = {true, two[0].pose.R, solve_us};
        int near = 0;
        if (count == 2 && has_previous && distance(two[1].pose.R, previous) < distance(two[0].pose.R, previous))
            near = 1;
        rows[1][k] = {true, two[near].pose.R, solve_us};
        previous = two[near].pose.R;
        has_previous = true;
        const int best = count == 2 && distance(two[1].pose.R, f.R) < distance(two[0].pose.R, f.R) ? 1 : 0;
        rows[2][k] = {true, two[best].pose.R, solve_us};
    }
}

}  // namespace

int track_generate(const TrackArgs& args) {
    if (args.output.empty()) return error("track-generate needs --output FILE");
    if (!(args.sigma >= 0) || !std::isfinite(args.sigma)) return error("--sigma needs a finite value >= 0");
    std::vector<double> out;
    out.reserve(args.sequences * kTrackFrames * kTrackFrameDoubles);
    double v[kTrackFrameDoubles];
    for (std::uint64_t s = 0; s < args.sequences; ++s)
        for (const TrackFrame& f : generate_track_sequence(args.seed, s, args.sigma)) {
            encode_track_frame(f, v);
            out.insert(out.end(), v, v + kTrackFrameDoubles);
        }
    if (write_float64_file(args.output, out) != WriteStatus::ok) return error("cannot write " + args.output);
    return 0;
}

int track_run(const TrackArgs& args) {
    if (args.input.empty() || args.output.empty()) return error("track-run needs --input FILE --output FILE");
    std::vector<double> in;
    std::size_t trailing = 0;
    if (!read_float64_file(args.input, &in, &trailing)) return error("cannot read " + args.input);
    constexpr std::size_t kSequenceDoubles = static_cast<std::size_t>(kTrackFrames) * kTrackFrameDoubles;
    if (trailing != 0 || in.size() % kSequenceDoubles != 0)
        return error(args.input + " is not whole sequences of " + std::to_string(kTrackFrames) + " frames");
    // The options in the C ABI's layout, then the tracker as the wasm module runs it.
    double options[c_abi::marker_tracker_options::doubles];
    wasm::encode_tracker_options(tracker_options(args), options);
    constexpr int kOut = 1 + c_abi::marker_track_result::doubles;
    std::vector<double> out(in.size() / kTrackFrameDoubles * kOut, 0.0);
    for (std::size_t s = 0; s < in.size() / kSequenceDoubles; ++s) {
        MarkerTracker* tracker = lt_marker_tracker_new(options);
        if (!tracker) return error("the tracker's options are invalid");
        for (int f = 0; f < kTrackFrames; ++f) {
            const std::size_t frame = s * kTrackFrames + f;
            const TrackFrame t = decode_track_frame(&in[frame * kTrackFrameDoubles]);
            double* o_frame = &out[frame * kOut];
            o_frame[0] = lt_marker_tracker_update(tracker, t.detected ? t.corners : nullptr, t.time_ms, o_frame + 1);
        }
        lt_marker_tracker_delete(tracker);
    }
    if (write_float64_file(args.output, out) != WriteStatus::ok) return error("cannot write " + args.output);
    return 0;
}

int bench_track(const TrackArgs& args, bool json) {
    std::string out =
        "{\"seed\":" + std::to_string(args.seed) + ",\"sequences\":" + std::to_string(args.sequences) + ",\"sigmas\":[";
    for (int s = 0; s < 2; ++s) {
        const double sigma = kTrackSigmas[s];
        TrackAccumulator acc[kRows];
        std::vector<TrackEstimate> rows[kRows];
        for (std::uint64_t q = 0; q < args.sequences; ++q) {
            const std::vector<TrackFrame> frames = generate_track_sequence(args.seed, q, sigma);
            run_sequence(args, frames, rows);
            for (int r = 0; r < kRows; ++r) acc[r].add(frames, rows[r]);
        }
        char head[64];
        std::snprintf(head, sizeof head, "%s{\"sigma\":%g,\"rows\":[", s ? "," : "", sigma);
        out += head;
        if (!json) std::printf("sigma = %g px\n", sigma);
        for (int r = 0; r < kRows; ++r) {
            const TrackReport t = acc[r].report();
            out += std::string(r ? "," : "") + "{\"name\":\"" + kRowNames[r] + "\"," + to_json(t).substr(1);
            if (!json)
                std::printf(
                    "  %-44s >5 %6.3f%%  >15 %6.3f%%  p50 %.3f  p95 %.3f deg  jitter %.3f deg  missing %llu/%llu"
                    "  us p50 %.2f\n",
                    kRowNames[r], 100 * t.over5_rate, 100 * t.over15_rate, t.median_rot_deg, t.p95_rot_deg,
                    t.jitter_deg, static_cast<unsigned long long>(t.missing), static_cast<unsigned long long>(t.frames),
                    t.median_us);
        }
        out += "]}";
    }
    if (json) std::printf("%s]}\n", out.c_str());
    return 0;
}

}  // namespace lambdatwist::tools
