#include <chrono>
#include <cstdio>
#include <vector>

#include "lambdatwist/eval/pnp_scenario.hpp"
#include "lambdatwist/eval/pnp_scoring.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "tools.hpp"

namespace lambdatwist::tools {

namespace {

// The trials of one case: from the input file or generated.
bool trials_of(const PnPBenchArgs& args, int c, std::vector<PnPTrial>* trials, std::string* why) {
    const int n = pnp_cases()[c].points;
    if (args.input.empty()) {
        for (std::uint64_t k = 0; k < args.trials; ++k) trials->push_back(generate_pnp_trial(c, args.seed, k));
        return true;
    }
    std::vector<double> raw;
    std::size_t trailing_bytes;
    if (!read_float64_file(args.input, &raw, &trailing_bytes) || trailing_bytes)
        return *why = "cannot read " + args.input, false;
    const std::size_t per = pnp_trial_doubles(n);
    if (raw.size() % per) return *why = args.input + ": not a whole number of trials of this case", false;
    for (std::size_t k = 0; k < raw.size() / per; ++k) trials->push_back(decode_pnp_trial(raw.data() + k * per, n));
    return true;
}

// The native estimator with the bench's options (threshold 4 px, defaults otherwise), each
// call timed alone.
PnPEstimate estimate(const PnPTrial& t) {
    const Camera camera{kPnPCamera.fx, kPnPCamera.fy, kPnPCamera.cx, kPnPCamera.cy};
    RansacOptions options;
    options.threshold = 4.0;
    RansacResult result;
    const int n = static_cast<int>(t.inliers.size());
    const auto t0 = std::chrono::steady_clock::now();
    const PnPStatus status = estimate_absolute_pose(t.pixels.data(), t.points.data(), n, camera, options, &result);
    const auto t1 = std::chrono::steady_clock::now();
    PnPEstimate e;
    e.ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    e.has_pose = status == PnPStatus::ok;
    if (e.has_pose) {
        e.R = result.pose.R;
        e.t = result.pose.t;
        e.inliers = result.inliers;
    }
    return e;
}

}  // namespace

int pnp_generate(const PnPBenchArgs& args) {
    if (args.case_index < 0)
        return error("pnp-generate needs --case I (0.." + std::to_string(pnp_cases().size() - 1) + ")");
    if (args.output.empty()) return error("pnp-generate needs --output FILE");
    const int n = pnp_cases()[args.case_index].points;
    std::vector<double> out(args.trials * pnp_trial_doubles(n));
    for (std::uint64_t k = 0; k < args.trials; ++k)
        encode_pnp_trial(generate_pnp_trial(args.case_index, args.seed, k), out.data() + k * pnp_trial_doubles(n));
    if (write_float64_file(args.output, out) != WriteStatus::ok) return error("cannot write " + args.output);
    return 0;
}

int bench_pnp(const PnPBenchArgs& args) {
    if ((!args.input.empty() || !args.output.empty()) && args.case_index < 0)
        return error("--input and --output need --case I");
    std::string json = "{\"seed\":" + std::to_string(args.seed) + ",\"cases\":[";
    const int first = args.case_index < 0 ? 0 : args.case_index;
    const int last = args.case_index < 0 ? static_cast<int>(pnp_cases().size()) - 1 : args.case_index;
    for (int c = first; c <= last; ++c) {
        const PnPCase& pc = pnp_cases()[c];
        std::vector<PnPTrial> trials;
        std::string why;
        if (!trials_of(args, c, &trials, &why)) return error(why);
        PnPAccumulator acc;
        std::vector<double> estimates(trials.size() * pnp_estimate_doubles(pc.points));
        for (std::size_t k = 0; k < trials.size(); ++k) {
            const PnPEstimate e = estimate(trials[k]);
            acc.add(score_pnp_trial(trials[k], e));
            encode_pnp_estimate(e, pc.points, estimates.data() + k * pnp_estimate_doubles(pc.points));
        }
        if (!args.output.empty() && write_float64_file(args.output, estimates) != WriteStatus::ok)
            return error("cannot write " + args.output);
        const PnPReport r = acc.report();
        if (args.json) {
            json += std::string(c > first ? "," : "") + "{\"name\":\"" + pc.name + "\",\"rows\":[" +
                    to_json(r, "\"name\":\"lambdatwist native (C++)\",") + "]}";
        } else {
            std::printf(
                "%-28s trials %4llu  success %6.2f%%  rot p50 %.3f deg p90 %.3f  pos p50 %.4f  recall %.3f"
                "  precision %.3f  ms p50 %.3f mean %.3f\n",
                pc.name, static_cast<unsigned long long>(r.trials), 100 * r.success, r.median_rot_deg, r.p90_rot_deg,
                r.median_pos_rel, r.recall, r.precision, r.median_ms, r.mean_ms);
        }
    }
    if (args.json) std::printf("%s]}\n", json.c_str());
    return 0;
}

}  // namespace lambdatwist::tools
