// bench-calib: calibrate_camera on the calibration scenario's problems (calib_scenario.hpp) of
// every case, scored by its scorer.
#include <chrono>
#include <cstdio>
#include <limits>

#include "abi.hpp"
#include "lambdatwist/calibration.hpp"
#include "lambdatwist/eval/calib_scenario.hpp"
#include "tools.hpp"

// The wasm module's calibration C ABI (wasm/calibration_wasm.cpp), compiled natively.
extern "C" std::int32_t lt_calibrate_camera(const double* pixels, const double* points, const std::int32_t* counts,
                                            std::int32_t views, double width, double height, const double* options,
                                            double* result, double* view_results);

namespace lambdatwist::tools {

namespace {

constexpr double kInfSd = std::numeric_limits<double>::infinity();

const char* target_name(CalibTarget t) { return t == CalibTarget::marker ? "marker (4 corners)" : "chessboard 9x6"; }

}  // namespace

bool parse_distortion(const std::string& name, DistortionModel* model) {
    const char* names[5] = {"none", "k1", "k1k2", "k1k2p1p2", "full"};
    for (int i = 0; i < 5; ++i)
        if (name == names[i]) return *model = static_cast<DistortionModel>(i), true;
    return false;
}

// --oracle: per case, calibrate_camera's row and the rows of the fits that know part of the truth
// (oracle_calibration), on the same problems.
int bench_calib_oracle(const CalibBenchArgs& args) {
    const char* names[4] = {"calibrate_camera", "oracle: focal", "oracle: focal k1 k2", "oracle: focal cx cy k1 k2"};
    std::printf("%-20s %5s %5s %-26s | %8s %8s | %8s %8s | %8s\n", "target", "views", "sigma", "fit", "focal50",
                "focal90", "ray50 px", "ray90 px", "failures");
    for (const CalibCase& c : kCalibCases) {
        CalibAccumulator acc[4];
        for (std::uint64_t i = 0; i < args.trials; ++i) {
            const CalibProblem p = generate_calib_problem(c, args.seed, i);
            CalibrationResult r;
            const CalibrationStatus s = calibrate_camera(calib_views(p), p.width, p.height, args.options, &r);
            acc[0].add(score_calibration(p, s == CalibrationStatus::ok, r.camera, r.stddev.fx, 0));
            for (int k = 0; k < 3; ++k)
                acc[k + 1].add(
                    score_calibration(p, true, oracle_calibration(p, static_cast<CalibOracleFit>(k)), kInfSd, 0));
        }
        for (int k = 0; k < 4; ++k) {
            const CalibReport rep = acc[k].report();
            std::printf("%-20s %5d %5.1f %-26s | %7.2f%% %7.2f%% | %8.2f %8.2f | %4llu/%-3llu\n", target_name(c.target),
                        c.views, c.sigma, names[k], 100 * rep.median_focal_rel, 100 * rep.p90_focal_rel,
                        rep.median_ray_px, rep.p90_ray_px, static_cast<unsigned long long>(rep.failures),
                        static_cast<unsigned long long>(rep.trials));
        }
    }
    return 0;
}

int bench_calib(const CalibBenchArgs& args) {
    if (args.oracle) return bench_calib_oracle(args);
    std::string json = "{\"trials\":" + std::to_string(args.trials) + ",\"cases\":[";
    if (!args.json)
        std::printf("%-20s %5s %5s | %8s %8s | %8s %8s | %8s | %7s | %s\n", "target", "views", "sigma", "focal50",
                    "focal90", "ray50 px", "ray90 px", "failures", "ms", "|df|<=2sd");
    for (int k = 0; k < 4; ++k) {
        const CalibCase& c = kCalibCases[k];
        CalibAccumulator acc;
        for (std::uint64_t i = 0; i < args.trials; ++i) {
            const CalibProblem p = generate_calib_problem(c, args.seed, i);
            const std::vector<CalibrationView> views = calib_views(p);
            CalibrationResult r;
            const auto t0 = std::chrono::steady_clock::now();
            const CalibrationStatus s = calibrate_camera(views, p.width, p.height, args.options, &r);
            const auto t1 = std::chrono::steady_clock::now();
            const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
            acc.add(score_calibration(p, s == CalibrationStatus::ok, r.camera, r.stddev.fx, ms));
        }
        const CalibReport rep = acc.report();
        if (args.json) {
            char head[96];
            std::snprintf(head, sizeof head, "%s{\"target\":\"%s\",\"views\":%d,\"sigma\":%g,\"report\":", k ? "," : "",
                          c.target == CalibTarget::marker ? "marker" : "chessboard", c.views, c.sigma);
            json += head + to_json(rep) + "}";
        } else {
            std::printf("%-20s %5d %5.1f | %7.2f%% %7.2f%% | %8.2f %8.2f | %4llu/%-3llu | %7.3f | %llu\n",
                        target_name(c.target), c.views, c.sigma, 100 * rep.median_focal_rel, 100 * rep.p90_focal_rel,
                        rep.median_ray_px, rep.p90_ray_px, static_cast<unsigned long long>(rep.failures),
                        static_cast<unsigned long long>(rep.trials), rep.median_ms,
                        static_cast<unsigned long long>(rep.within_2sd));
        }
    }
    if (args.json) std::printf("%s]}\n", json.c_str());
    return 0;
}

int calib_generate(const CalibBenchArgs& args, int case_index, const std::string& output) {
    std::vector<double> out;
    for (std::uint64_t i = 0; i < args.trials; ++i) {
        const CalibProblem p = generate_calib_problem(kCalibCases[case_index], args.seed, i);
        const std::size_t at = out.size();
        out.resize(at +
                   calib_problem_doubles(static_cast<int>(p.pixels.size()), static_cast<int>(p.points.size() / 3)));
        encode_calib_problem(p, args.options, out.data() + at);
    }
    return write_float64_file(output, out) == WriteStatus::ok ? 0 : error("cannot write " + output);
}

int calib_score(const std::string& input, const std::string& estimates, bool json) {
    std::vector<double> in, est;
    if (!read_float64_file(input, &in)) return error("cannot read " + input);
    if (!read_float64_file(estimates, &est)) return error("cannot read " + estimates);
    constexpr std::size_t kEst = 2 + c_abi::camera::doubles;  // ok, camera, ms
    CalibAccumulator acc;
    std::size_t o = 0, k = 0;
    for (; o + 3 <= in.size(); ++k) {
        CalibProblem p;
        p.width = in[o];
        p.height = in[o + 1];
        const int views = static_cast<int>(in[o + 2]);
        long total = 0;
        for (int v = 0; v < views; ++v) total += static_cast<long>(in[o + 3 + v]);
        o += 3 + views + c_abi::calibration_options::doubles + 5 * total;
        if (o + 9 > in.size() || (k + 1) * kEst > est.size()) return error("calib-score: the files do not match");
        const double* c = &in[o];
        p.camera = Camera{c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]};
        o += 9;
        const double* e = &est[k * kEst];
        const Camera camera{e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8], e[9]};
        acc.add(score_calibration(p, e[0] != 0, camera, kInfSd, e[10]));
    }
    const CalibReport r = acc.report();
    if (json) {
        std::printf("%s\n", to_json(r).c_str());
    } else {
        std::printf("focal %.2f%% / %.2f%%  ray %.2f / %.2f px  failures %llu/%llu  ms %.3f\n",
                    100 * r.median_focal_rel, 100 * r.p90_focal_rel, r.median_ray_px, r.p90_ray_px,
                    static_cast<unsigned long long>(r.failures), static_cast<unsigned long long>(r.trials),
                    r.median_ms);
    }
    return 0;
}

int calib_run(const std::string& input, const std::string& output) {
    std::vector<double> in;
    if (!read_float64_file(input, &in)) return error("cannot read " + input);
    const std::size_t head = 3;
    if (in.size() < head || !(in[2] >= 0 && in[2] <= 1e6) || in[2] != static_cast<double>(static_cast<int>(in[2])))
        return error("calib-run: bad header in " + input);
    const int views = static_cast<int>(in[2]);
    const std::size_t opt = head + views;
    if (in.size() < opt + c_abi::calibration_options::doubles) return error("calib-run: truncated " + input);
    std::vector<std::int32_t> counts(views);
    long total = 0;
    for (int k = 0; k < views; ++k) {
        const double c = in[head + k];
        if (!(c >= 0 && c <= 1e6) || c != static_cast<double>(static_cast<int>(c)))
            return error("calib-run: bad point count in " + input);
        counts[k] = static_cast<std::int32_t>(c);
        total += counts[k];
    }
    const std::size_t px = opt + c_abi::calibration_options::doubles, pts = px + 2 * total;
    const std::size_t end = pts + 3 * total;  // then, from calib-generate, the true camera (9)
    if (in.size() != end && in.size() != end + c_abi::camera::doubles)
        return error("calib-run: " + input + " does not hold the counts' points");
    std::vector<double> out(1 + c_abi::calibration_result::doubles + views * c_abi::calibration_view::doubles);
    out[0] = lt_calibrate_camera(in.data() + px, in.data() + pts, counts.data(), views, in[0], in[1], in.data() + opt,
                                 out.data() + 1, out.data() + 1 + c_abi::calibration_result::doubles);
    if (write_float64_file(output, out) != WriteStatus::ok) return error("cannot write " + output);
    return 0;
}

}  // namespace lambdatwist::tools
