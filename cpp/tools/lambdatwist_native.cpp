// lambdatwist-native: generate data sets, measure accuracy (paper Table 1) and time (Tables 1-2)
// of the native Lambda Twist solver.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/pnp_scenario.hpp"
#include "lambdatwist/eval/scoring.hpp"
#include "lambdatwist/p3p.hpp"
#include "tools.hpp"

using namespace lambdatwist;
using lambdatwist::tools::fail;

namespace {

const char* kUsage =
    "usage: lambdatwist-native <command> [options]\n"
    "\n"
    "commands:\n"
    "  generate   --dataset NAME --samples N --seed S --output FILE\n"
    "  accuracy   (--input FILE | --dataset NAME --samples N --seed S) [--json]\n"
    "  bench      (--input FILE | --dataset NAME --samples N --seed S) [--repeat K] [--json]\n"
    "             [--path single|batch|batch-scalar]: p3p() per sample (default), p3p_batch\n"
    "             (two problems per SIMD vector) or p3p_batch_scalar over the whole set\n"
    "  quaternion (--input FILE | --dataset NAME --samples N --seed S) [--json]\n"
    "             accuracy of both quaternion methods against the generating rotation\n"
    "  solve      (--input FILE | --dataset ...) --output FILE [--path single|batch|batch-scalar]\n"
    "             per sample: the pose count, then 4 poses of 19 float64 (R row-major, t,\n"
    "             q w-first, centre; unused slots 0), little-endian\n"
    "  robust     --input FILE --output FILE\n"
    "             the robust estimator on the problems in FILE (layout: cpp/tools/robust_command.cpp)\n"
    "  pnp-generate --case I --trials N --seed S --output FILE\n"
    "             the PnP bench scenario's trials of case I (0-4; see pnp_scenario.hpp)\n"
    "  bench-pnp  [--case I] [--trials N] [--seed S] [--json]  [--input FILE] [--output FILE]\n"
    "             the robust estimator on every case (default 500 trials, seed 1), or on case I\n"
    "             from a trial file, writing its estimates (pnp_scoring.hpp's file format)\n"
    "  marker-generate --trials N --seed S --sigma PX --output FILE\n"
    "             the square-marker bench scenario's trials at noise PX (see marker_scenario.hpp)\n"
    "  bench-marker [--trials N] [--seed S] [--json]\n"
    "             solve_square_marker, solve_p4p and estimate_absolute_pose (4 px) on its trials,\n"
    "             then a bound (refine_pose from the true pose, plain least squares),\n"
    "             at sigma 0, 0.3 and 1 px (default 5000 each, seed 1), scored by its scorer\n"
    "  bench-track [--sequences N] [--seed S] [--json]\n"
    "  bench-calib [--trials N] [--seed S] [--json] [--distortion none|k1|k1k2|k1k2p1p2|full]\n"
    "             [--principal-point free|fixed] [--aspect fixed|free] [--centre-prior F]\n"
    "             [--distortion-prior F] [--oracle]\n"
    "             calibrate_camera on the calibration scenario's cases (default 50 each, seed 1);\n"
    "             --oracle: beside it the maximum-likelihood fits that know the principal point\n"
    "             and the lens (fitting the focal), the principal point (focal, k1, k2) or\n"
    "             nothing (focal, centre, k1, k2), each started at the truth\n"
    "  calib-generate --case I [--trials N] [--seed S] [options of bench-calib] --output FILE\n"
    "             the calibration scenario's problems of case I (0-3) as calib-run inputs, each\n"
    "             followed by the true camera (9 float64)\n"
    "  calib-score --input FILE --estimates FILE [--json]\n"
    "             another estimator's cameras for a calib-generate file (11 float64 each: ok,\n"
    "             camera 9, ms) scored by the calibration scenario's scorer\n"
    "  calib-run  --input FILE --output FILE\n"
    "             the calibration C ABI (wasm/calibration_wasm.cpp) on one problem (cpp/tools/tools.hpp)\n"
    "  track-generate --sequences N --seed S --sigma PX --output FILE\n"
    "  track-run  --input FILE --output FILE [--corner-sigma PX] [--rotation-noise X]\n"
    "             [--translation-noise X] [--switch-penalty X]\n"
    "             the marker tracker through the wasm C ABI on a track-generate file: per frame\n"
    "             the status, then the marker_track_result layout (wasm/abi.json)\n"
    "\n"
    "datasets: generic, narrow, near-degenerate, wide-depth, extreme-depth, narrow-far (default generic)\n"
    "solver options (accuracy, bench, quaternion, solve): --cubic closed-form|newton,\n"
    "  --quaternion rotation|correspondences, --planes adjugate|eigen,\n"
    "  --refine N (max Newton steps, default 5)\n";

struct Args {
    std::string command;
    std::map<std::string, std::string> values;
    bool json = false;
    bool oracle = false;  // bench-calib --oracle

    bool has(const std::string& k) const { return values.count(k) != 0; }
    std::string get(const std::string& k, const std::string& fallback) const {
        auto it = values.find(k);
        return it == values.end() ? fallback : it->second;
    }
    unsigned long long number(const std::string& k, unsigned long long fallback) const {
        if (!has(k)) return fallback;
        const std::string& s = values.at(k);
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);  // accepts 1e6
        if (end == s.c_str() || *end != '\0' || !(v >= 0) || v > 1e15 || v != std::floor(v))
            fail("--" + k + " needs a non-negative integer, got '" + s + "'");
        return static_cast<unsigned long long>(v);
    }
    double real(const std::string& k, double fallback) const {
        if (!has(k)) return fallback;
        const std::string& s = values.at(k);
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0') fail("--" + k + " needs a number, got '" + s + "'");
        return v;
    }
};

Args parse_args(int argc, char** argv) {
    if (argc < 2) {
        std::fputs(kUsage, stderr);
        std::exit(2);
    }
    Args args;
    args.command = argv[1];
    if (args.command == "--help" || args.command == "-h" || args.command == "help") {
        std::fputs(kUsage, stdout);
        std::exit(0);
    }
    static const char* kValued[] = {"dataset",
                                    "samples",
                                    "seed",
                                    "output",
                                    "input",
                                    "repeat",
                                    "path",
                                    "cubic",
                                    "quaternion",
                                    "refine",
                                    "planes",
                                    "case",
                                    "trials",
                                    "sigma",
                                    "sequences",
                                    "corner-sigma",
                                    "rotation-noise",
                                    "translation-noise",
                                    "switch-penalty",
                                    "distortion",
                                    "principal-point",
                                    "centre-prior",
                                    "estimates",
                                    "aspect",
                                    "distortion-prior"};
    for (int i = 2; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--json") {
            args.json = true;
            continue;
        }
        if (a == "--oracle") {
            args.oracle = true;
            continue;
        }
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        }
        if (a.rfind("--", 0) != 0) fail("unexpected argument '" + a + "'");
        std::string key = a.substr(2), value;
        const auto eq = key.find('=');
        if (eq != std::string::npos) {
            value = key.substr(eq + 1);
            key = key.substr(0, eq);
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            fail("--" + key + " needs a value");
        }
        if (std::find_if(std::begin(kValued), std::end(kValued), [&](const char* k) { return key == k; }) ==
            std::end(kValued))
            fail("unknown option --" + key);
        args.values[key] = value;
    }
    return args;
}

Dataset dataset_of(const Args& args) {
    Dataset d;
    const std::string name = args.get("dataset", "generic");
    if (!parse_dataset(name, &d)) fail("unknown dataset '" + name + "' (expected " + dataset_names() + ")");
    return d;
}

// The value of option --key, given by one of its two names (first, the default, or second);
// any other name fails.
template <class E>
E one_of(const Args& args, const std::string& key, const char* first, E first_value, const char* second,
         E second_value) {
    const std::string name = args.get(key, first);
    if (name == first) return first_value;
    if (name != second) fail("--" + key + " must be " + first + " or " + second);
    return second_value;
}

P3POptions options_of(const Args& args) {
    P3POptions o;
    o.cubic = one_of(args, "cubic", "closed-form", CubicRootMethod::closed_form, "newton", CubicRootMethod::newton);
    o.quaternion = one_of(args, "quaternion", "rotation", QuaternionMethod::from_rotation, "correspondences",
                          QuaternionMethod::from_correspondences);
    o.planes = one_of(args, "planes", "adjugate", PlaneMethod::adjugate, "eigen", PlaneMethod::eigen);
    o.refine_iterations = static_cast<int>(args.number("refine", 5));
    return o;
}

// Source description for JSON output, e.g. "dataset":"generic","seed":1,
std::string source_json(const Args& args) {
    if (args.has("input")) return "\"input\":\"" + args.get("input", "") + "\",";
    return std::string("\"dataset\":\"") + to_string(dataset_of(args)) +
           "\",\"seed\":" + std::to_string(args.number("seed", 1)) + ",";
}

// Runs `fn` on every sample of the input file or of the generated stream, in order.
template <typename Fn>
void for_each_sample(const Args& args, Fn fn) {
    if (args.has("input")) {
        std::vector<Sample> samples;
        std::string error;
        if (!read_dataset_file(args.get("input", ""), &samples, &error)) fail(error);
        for (const Sample& s : samples) fn(s);
        return;
    }
    SampleGenerator gen(dataset_of(args), args.number("seed", 1));
    const unsigned long long n = args.number("samples", 100000);
    for (unsigned long long i = 0; i < n; ++i) fn(gen.next());
}

std::vector<Sample> load_samples(const Args& args) {
    std::vector<Sample> samples;
    if (args.has("input")) {
        std::string error;
        if (!read_dataset_file(args.get("input", ""), &samples, &error)) fail(error);
    } else {
        samples = generate_samples(dataset_of(args), args.number("samples", 100000), args.number("seed", 1));
    }
    if (samples.empty()) fail("no samples");
    return samples;
}

int cmd_generate(const Args& args) {
    if (!args.has("output")) fail("generate needs --output FILE");
    const auto samples = generate_samples(dataset_of(args), args.number("samples", 100000), args.number("seed", 1));
    std::string error;
    if (!write_dataset_file(args.get("output", ""), samples, &error)) fail(error);
    std::fprintf(stderr, "wrote %zu %s samples to %s\n", samples.size(), to_string(dataset_of(args)),
                 args.get("output", "").c_str());
    return 0;
}

int cmd_accuracy(const Args& args) {
    const P3POptions options = options_of(args);
    AccuracyAccumulator acc;
    CameraPose poses[4];
    for_each_sample(args, [&](const Sample& s) {
        const int n = p3p(s.y, s.x, poses, options);
        acc.add(score_sample(s, poses, n));
    });
    const AccuracyReport r = acc.report();
    if (args.json)
        std::printf("%s\n", to_json(r, source_json(args)).c_str());
    else
        std::printf("%s", to_text(r).c_str());
    return 0;
}

// --path single|batch|batch-scalar (solve, bench): p3p() per sample, or a batch call over flat arrays.
std::string path_of(const Args& args) {
    const std::string path = args.get("path", "single");
    if (path != "single" && path != "batch" && path != "batch-scalar") fail("--path: single, batch or batch-scalar");
    if (path != "single" && args.has("cubic") + args.has("planes") + args.has("quaternion") + args.has("refine"))
        fail("the batch paths use the default solver options");
    return path;
}

// Bearings and points of every sample as the batch calls read them (9 doubles each per sample).
void flatten(const std::vector<Sample>& samples, std::vector<double>& y, std::vector<double>& x) {
    y.resize(9 * samples.size()), x.resize(9 * samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i)
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                y[9 * i + 3 * k + c] = samples[i].y[k](c), x[9 * i + 3 * k + c] = samples[i].x[k](c);
}

int cmd_solve(const Args& args) {
    if (!args.has("output")) fail("solve needs --output FILE");
    const P3POptions options = options_of(args);
    const std::string path = path_of(args);
    std::vector<double> out;
    if (path == "single") {
        CameraPose poses[4];
        for_each_sample(args, [&](const Sample& s) {
            const int n = p3p(s.y, s.x, poses, options);
            const std::size_t base = out.size();
            out.resize(base + 1 + 4 * kPoseDoubles, 0.0);
            out[base] = n;
            for (int k = 0; k < n; ++k) encode_pose(poses[k], &out[base + 1 + k * kPoseDoubles]);
        });
    } else {
        const std::vector<Sample> samples = load_samples(args);
        const int n = static_cast<int>(samples.size());
        std::vector<double> y, x, poses(4 * kPoseDoubles * samples.size(), 0.0);
        std::vector<std::uint8_t> counts(samples.size());
        flatten(samples, y, x);
        (path == "batch" ? p3p_batch : p3p_batch_scalar)(y.data(), x.data(), n, poses.data(), counts.data(), nullptr);
        out.assign((1 + 4 * kPoseDoubles) * samples.size(), 0.0);
        for (int i = 0; i < n; ++i) {
            out[(1 + 4 * kPoseDoubles) * i] = counts[i];
            std::copy_n(&poses[4 * kPoseDoubles * i], kPoseDoubles * counts[i], &out[(1 + 4 * kPoseDoubles) * i + 1]);
        }
    }
    const std::string file = args.get("output", "");
    const tools::WriteStatus written = tools::write_float64_file(file, out);
    if (written == tools::WriteStatus::cannot_open) fail("cannot open " + file + " for writing");
    if (written == tools::WriteStatus::write_failed) fail("write to " + file + " failed");
    return 0;
}

int cmd_bench(const Args& args) {
    const P3POptions options = options_of(args);
    const std::vector<Sample> samples = load_samples(args);
    const unsigned long long repeat = std::max<unsigned long long>(1, args.number("repeat", 5));
    const std::string path = path_of(args);
    std::vector<double> pass_ns;
    CameraPose poses[4];
    unsigned long long solutions = 0;
    double sink = 0;
    // The batch paths read flat arrays: built once, outside the timer.
    const int n = static_cast<int>(samples.size());
    std::vector<double> y, x, out;
    std::vector<std::uint8_t> counts;
    if (path != "single") {
        flatten(samples, y, x);
        out.resize(4 * kPoseDoubles * samples.size());
        counts.resize(samples.size());
    }
    for (unsigned long long pass = 0; pass < repeat; ++pass) {
        const auto t0 = std::chrono::steady_clock::now();
        if (path == "single") {
            for (const Sample& s : samples) {
                const int k = p3p(s.y, s.x, poses, options);
                solutions += static_cast<unsigned>(k);
                sink += poses[0].t(0);
            }
        } else {
            solutions += (path == "batch" ? p3p_batch : p3p_batch_scalar)(y.data(), x.data(), n, out.data(),
                                                                          counts.data(), nullptr);
        }
        const auto t1 = std::chrono::steady_clock::now();
        // The batch's checksum reads every problem's first pose back from memory: outside the
        // timer (the single path's reads the pose it just wrote, in cache, inside it).
        if (path != "single")
            for (int i = 0; i < n; ++i) sink += counts[i] ? out[4 * kPoseDoubles * i + 9] : 0.0;
        pass_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                          static_cast<double>(samples.size()));
    }
    std::vector<double> sorted = pass_ns;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double v : pass_ns) mean += v;
    mean /= static_cast<double>(pass_ns.size());
    const double median = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                            : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    if (args.json) {
        std::printf(
            "{%s\"path\":\"%s\",\"isa\":\"%s\",\"samples\":%zu,\"repeat\":%llu,\"mean_ns\":%.2f,\"median_ns\":%.2f,"
            "\"min_ns\":%.2f,"
            "\"max_ns\":%.2f,\"mean_solutions\":%.6f,\"checksum\":%.17g}\n",
            source_json(args).c_str(), path.c_str(), path == "batch" ? p3p_batch_isa() : "scalar", samples.size(),
            repeat, mean, median, sorted.front(), sorted.back(),
            static_cast<double>(solutions) / static_cast<double>(samples.size() * repeat), sink);
    } else {
        std::printf(
            "samples %zu x %llu passes\nmean    %.1f ns/solve\nmedian  %.1f ns\nmin     %.1f ns\n"
            "max     %.1f ns\n",
            samples.size(), repeat, mean, median, sorted.front(), sorted.back());
    }
    return 0;
}

// Angle (radians) between two unit quaternions, insensitive to sign: 2 acos |<p, q>| computed
// stably as 2 atan2(|p - q|, |p + q|) after aligning signs.
double quaternion_angle(Eigen::Vector4d p, const Eigen::Vector4d& q) {
    if (p.dot(q) < 0) p = -p;
    return 2 * std::atan2((p - q).norm(), (p + q).norm());
}

int cmd_quaternion(const Args& args) {
    P3POptions options = options_of(args);
    struct Stat {
        std::vector<double> angles;
        double sum = 0;
    } stats[2];
    CameraPose poses[4];
    unsigned long long closer[2] = {0, 0};
    for_each_sample(args, [&](const Sample& s) {
        const Eigen::Vector4d q_gen = rotation_to_quaternion(s.R);
        double angle_of[2] = {-1, -1};
        for (int m = 0; m < 2; ++m) {
            options.quaternion = m == 0 ? QuaternionMethod::from_rotation : QuaternionMethod::from_correspondences;
            const int n = p3p(s.y, s.x, poses, options);
            int best = -1;
            double best_err = kSuccessThreshold;
            for (int k = 0; k < n; ++k) {
                const double e = pose_error(s, poses[k].R, poses[k].t);
                if (e <= best_err) best_err = e, best = k;
            }
            if (best < 0) continue;  // a failure: no pose to compare
            const double angle = quaternion_angle(poses[best].q, q_gen);
            stats[m].angles.push_back(angle);
            stats[m].sum += angle;
            angle_of[m] = angle;
        }
        if (angle_of[0] >= 0 && angle_of[1] >= 0 && angle_of[0] != angle_of[1])
            ++closer[angle_of[0] < angle_of[1] ? 0 : 1];
    });
    const char* names[2] = {"rotation", "correspondences"};
    std::string json = "{" + source_json(args) + "\"methods\":[";
    for (int m = 0; m < 2; ++m) {
        auto& a = stats[m].angles;
        if (a.empty()) fail("no successful samples");
        std::sort(a.begin(), a.end());
        const double mean = stats[m].sum / static_cast<double>(a.size());
        const double p99 = a[static_cast<std::size_t>(0.99 * static_cast<double>(a.size() - 1))];
        const double max = a.back();
        char buf[256];
        if (args.json) {
            std::snprintf(buf, sizeof buf,
                          "%s{\"name\":\"%s\",\"samples\":%zu,\"mean_rad\":%.3e,\"p99_rad\":%.3e,"
                          "\"max_rad\":%.3e,\"closer\":%llu}",
                          m ? "," : "", names[m], a.size(), mean, p99, max, closer[m]);
            json += buf;
        } else {
            std::printf("%-16s samples %zu  angle to truth: mean %.4e  p99 %.3e  max %.3e rad  closer in %llu\n",
                        names[m], a.size(), mean, p99, max, closer[m]);
        }
    }
    if (args.json) std::printf("%s]}\n", json.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Args args = parse_args(argc, argv);
    if (args.command == "generate") return cmd_generate(args);
    if (args.command == "accuracy") return cmd_accuracy(args);
    if (args.command == "bench") return cmd_bench(args);
    if (args.command == "quaternion") return cmd_quaternion(args);
    if (args.command == "solve") return cmd_solve(args);
    if (args.command == "pnp-generate" || args.command == "bench-pnp") {
        tools::PnPBenchArgs p;
        p.case_index = args.has("case") ? static_cast<int>(args.number("case", 0)) : -1;
        if (p.case_index >= static_cast<int>(pnp_cases().size()))
            fail("--case must be 0.." + std::to_string(pnp_cases().size() - 1));
        p.trials = args.number("trials", 500);
        p.seed = args.number("seed", 1);
        p.input = args.get("input", "");
        p.output = args.get("output", "");
        p.json = args.json;
        return args.command == "bench-pnp" ? tools::bench_pnp(p) : tools::pnp_generate(p);
    }
    if (args.command == "bench-marker") {
        tools::MarkerGenerateArgs m;
        m.trials = args.number("trials", 5000);
        m.seed = args.number("seed", 1);
        return tools::bench_marker(m, args.json);
    }
    if (args.command == "bench-track" || args.command == "track-generate" || args.command == "track-run") {
        tools::TrackArgs t;
        t.sequences = args.number("sequences", args.command == "bench-track" ? 200 : 20);
        t.seed = args.number("seed", 1);
        t.sigma = args.real("sigma", 1);
        t.input = args.get("input", "");
        t.output = args.get("output", "");
        t.corner_sigma = args.real("corner-sigma", -1);
        t.rotation_noise = args.real("rotation-noise", -1);
        t.translation_noise = args.real("translation-noise", -1);
        t.switch_penalty = args.real("switch-penalty", -1);
        if (args.command == "track-run") return tools::track_run(t);
        return args.command == "bench-track" ? tools::bench_track(t, args.json) : tools::track_generate(t);
    }
    if (args.command == "calib-score") {
        if (!args.has("input") || !args.has("estimates")) fail("calib-score needs --input FILE --estimates FILE");
        return tools::calib_score(args.get("input", ""), args.get("estimates", ""), args.json);
    }
    if (args.command == "calib-run") {
        if (!args.has("input") || !args.has("output")) fail("calib-run needs --input FILE --output FILE");
        return tools::calib_run(args.get("input", ""), args.get("output", ""));
    }
    if (args.command == "bench-calib" || args.command == "calib-generate") {
        tools::CalibBenchArgs c;
        c.trials = args.number("trials", 50);
        c.seed = args.number("seed", 1);
        c.json = args.json;
        if (!tools::parse_distortion(args.get("distortion", "k1k2"), &c.options.distortion))
            fail("--distortion must be none, k1, k1k2, k1k2p1p2 or full");
        const std::string pp = args.get("principal-point", "free"), aspect = args.get("aspect", "fixed");
        if ((pp != "fixed" && pp != "free") || (aspect != "fixed" && aspect != "free"))
            fail("--principal-point and --aspect must be fixed or free");
        c.options.fix_principal_point = pp == "fixed";
        c.options.fix_aspect_ratio = aspect == "fixed";
        c.options.principal_point_prior = args.real("centre-prior", c.options.principal_point_prior);
        c.options.distortion_prior = args.real("distortion-prior", c.options.distortion_prior);
        c.oracle = args.oracle;
        if (c.oracle && (args.json || args.command != "bench-calib"))
            fail("--oracle is bench-calib's, and prints a text table only (no --json)");
        if (args.command == "bench-calib") return tools::bench_calib(c);
        const int k = static_cast<int>(args.number("case", 0));
        if (k > 3 || !args.has("output")) fail("calib-generate needs --case 0..3 and --output FILE");
        return tools::calib_generate(c, k, args.get("output", ""));
    }
    if (args.command == "marker-generate") {
        tools::MarkerGenerateArgs m;
        m.trials = args.number("trials", 1000);
        m.seed = args.number("seed", 1);
        m.sigma = args.real("sigma", 0);
        m.output = args.get("output", "");
        return tools::marker_generate(m);
    }
    if (args.command == "robust") {
        if (!args.has("input") || !args.has("output")) fail("robust needs --input FILE --output FILE");
        return tools::cmd_robust(args.get("input", ""), args.get("output", ""));
    }
    fail("unknown command '" + args.command + "'\n" + kUsage);
}
