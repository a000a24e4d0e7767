// lambdatwist-peers: lambdatwist::p3p beside PoseLib's P3P (Ding et al., CVPR 2023; BSD), for
// measurement only. PoseLib is compiled from a source tree (POSELIB_DIR, cpp/CMakeLists.txt)
// into this tool alone, never into the library or the package.
//
//   bench    --dataset D --samples N --seed S --passes K   interleaved timing (pass k of each
//            solver in turn), medians and their ratio
//   accuracy --dataset D --samples N --seed S              both solvers through the core's scorer
//   search   --seed S --candidates C --samples M            seeded random search over SceneFamily
//            (eval/dataset.hpp) for where lambdatwist does worst against PoseLib
//   solve    --input FILE --output FILE                     PoseLib's poses, in lambdatwist-native
//            solve's layout (per sample the count, then 4 poses of 19 float64; q and centre 0)
// bench and accuracy also take --input FILE (a dataset file) instead of --dataset.
// Options: --json. Every sample goes through the same scorer (lambdatwist/eval/scoring.hpp).
#include <PoseLib/solvers/p3p.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/scoring.hpp"
#include "lambdatwist/p3p.hpp"
#include "lambdatwist/random.hpp"
#include "tools.hpp"

using namespace lambdatwist;

namespace {

const char* kUsage =
    "usage: lambdatwist-peers <command> [options]\n"
    "  bench    [--dataset D] [--samples N] [--seed S] [--passes K] [--json]\n"
    "  accuracy [--dataset D] [--samples N] [--seed S] [--json]\n"
    "  search   [--seed S] [--candidates C] [--samples M] [--json]\n"
    "  solve    --input FILE --output FILE\n"
    "  (bench and accuracy: --input FILE instead of --dataset)\n";

int fail(const std::string& message) {
    std::fprintf(stderr, "lambdatwist-peers: %s\n", message.c_str());
    return 2;
}

struct Args {
    std::string command;
    std::map<std::string, std::string> values;
    bool json = false;
    bool ok = true;
    std::string error;
    unsigned long long number(const std::string& k, unsigned long long fallback) {
        auto it = values.find(k);
        if (it == values.end()) return fallback;
        char* end = nullptr;
        const double v = std::strtod(it->second.c_str(), &end);
        if (end == it->second.c_str() || *end || !(v >= 0) || v > 1e12 || v != std::floor(v)) {
            ok = false, error = "--" + k + " needs a non-negative integer";
            return fallback;
        }
        return static_cast<unsigned long long>(v);
    }
};

// One solver's results on a sample set, scored by the core's scorer.
struct Scored {
    AccuracyReport report;
    std::uint64_t no_solution = 0;
};

struct Problem {
    Eigen::Vector3d y[3], x[3];
    std::vector<Eigen::Vector3d> yv, xv;  // PoseLib's input type, built outside any timer
};

std::vector<Problem> problems_of(const std::vector<Sample>& samples) {
    std::vector<Problem> p(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        for (int k = 0; k < 3; ++k) p[i].y[k] = samples[i].y[k], p[i].x[k] = samples[i].x[k];
        p[i].yv.assign(p[i].y, p[i].y + 3);
        p[i].xv.assign(p[i].x, p[i].x + 3);
    }
    return p;
}

int solve_lambdatwist(const Problem& p, CameraPose poses[4]) { return p3p(p.y, p.x, poses); }

int solve_poselib(const Problem& p, std::vector<poselib::CameraPose>& out, CameraPose poses[4]) {
    poselib::p3p(p.yv, p.xv, &out);
    int n = 0;
    for (const poselib::CameraPose& q : out) {
        if (n == 4) break;
        poses[n].R = q.R();
        poses[n].t = q.t;
        ++n;
    }
    return n;
}

// One solver over every sample through the core's scorer; solve(problem, poses) returns the count.
template <class Solve>
Scored score(const std::vector<Sample>& samples, const std::vector<Problem>& problems, Solve solve) {
    AccuracyAccumulator acc;
    Scored s;
    CameraPose poses[4];
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const int n = solve(problems[i], poses);
        s.no_solution += n == 0;
        acc.add(score_sample(samples[i], poses, n));
    }
    s.report = acc.report();
    return s;
}

Scored score_lambdatwist(const std::vector<Sample>& samples, const std::vector<Problem>& problems) {
    return score(samples, problems, solve_lambdatwist);
}

Scored score_poselib(const std::vector<Sample>& samples, const std::vector<Problem>& problems) {
    std::vector<poselib::CameraPose> out;
    return score(samples, problems, [&](const Problem& p, CameraPose* poses) { return solve_poselib(p, out, poses); });
}

std::string scored_json(const Scored& s) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "{\"failures\":%llu,\"scale_free_failures\":%llu,\"no_solution\":%llu,\"mean_solutions\":%.6f,"
                  "\"duplicates\":%llu,\"invalid\":%llu}",
                  static_cast<unsigned long long>(s.report.failures),
                  static_cast<unsigned long long>(s.report.scale_free_failures),
                  static_cast<unsigned long long>(s.no_solution), s.report.mean_solutions,
                  static_cast<unsigned long long>(s.report.duplicates),
                  static_cast<unsigned long long>(s.report.invalid));
    return buf;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

volatile double g_sink;  // keeps the solves from being optimised away

// ns per solve of one pass over every problem; `checksum` reads one value of each result.
template <class Solve>
double time_pass(const std::vector<Problem>& problems, Solve solve) {
    double checksum = 0;
    CameraPose poses[4];
    const auto t0 = std::chrono::steady_clock::now();
    for (const Problem& p : problems) {
        const int n = solve(p, poses);
        checksum += n > 0 ? poses[0].t(0) : 0.0;
    }
    const auto t1 = std::chrono::steady_clock::now();
    g_sink = checksum;
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(problems.size());
}

// The samples: a dataset file (--input) or the generator.
bool load_samples(Args& a, Dataset d, unsigned long long n, unsigned long long seed, std::vector<Sample>* samples) {
    if (!a.values.count("input")) {
        *samples = generate_samples(d, n, seed);
        return true;
    }
    std::string error;
    if (!read_dataset_file(a.values["input"], samples, &error)) {
        a.ok = false, a.error = error;
        return false;
    }
    if (samples->empty()) a.ok = false, a.error = "no samples in " + a.values["input"];
    return a.ok;
}

int bench(Args& a, Dataset d) {
    const auto n = a.number("samples", 1000000), seed = a.number("seed", 1), passes = a.number("passes", 7);
    if (!a.ok) return fail(a.error);
    if (n == 0 || passes == 0) return fail("--samples and --passes must be positive");
    std::vector<Sample> samples;
    if (!load_samples(a, d, n, seed, &samples)) return fail(a.error);
    const std::vector<Problem> problems = problems_of(samples);
    std::vector<poselib::CameraPose> out;
    std::vector<double> lt, pl;
    for (unsigned long long k = 0; k < passes; ++k) {  // interleaved: a load change hits both alike
        lt.push_back(
            time_pass(problems, [](const Problem& p, CameraPose* poses) { return solve_lambdatwist(p, poses); }));
        pl.push_back(
            time_pass(problems, [&](const Problem& p, CameraPose* poses) { return solve_poselib(p, out, poses); }));
    }
    const double mlt = median(lt), mpl = median(pl);
    double mean_pl = 0;
    for (double v : pl) mean_pl += v / static_cast<double>(pl.size());
    // Also the median of each pass pair's ratio: the machine's speed can change between passes
    // (markedly on a shared VM: docs/benchmarks.md, "Peer tool: lambdatwist-peers"), and the two
    // passes of a pair share its state.
    std::vector<double> pair_ratios;
    for (std::size_t k = 0; k < lt.size(); ++k) pair_ratios.push_back(lt[k] / pl[k]);
    const double paired = median(pair_ratios);
    if (a.json) {
        std::printf(
            "{\"dataset\":\"%s\",\"samples\":%zu,\"seed\":%llu,\"passes\":%llu,"
            "\"lambdatwist_median_ns\":%.2f,\"poselib_median_ns\":%.2f,\"poselib_mean_ns\":%.2f,"
            "\"poselib_min_ns\":%.2f,\"poselib_max_ns\":%.2f,\"ratio\":%.4f,\"paired_ratio\":%.4f}\n",
            a.values.count("input") ? "input" : to_string(d), samples.size(), seed, passes, mlt, mpl, mean_pl,
            *std::min_element(pl.begin(), pl.end()), *std::max_element(pl.begin(), pl.end()), mlt / mpl, paired);
    } else {
        std::printf("%s, %zu samples, %llu interleaved passes\n", to_string(d), samples.size(), passes);
        std::printf("lambdatwist p3p()      median %8.1f ns/solve\n", mlt);
        std::printf("PoseLib p3p (Ding)     median %8.1f ns/solve\n", mpl);
        std::printf("ratio lambdatwist / PoseLib  %.3f (median of the pass pairs' ratios %.3f)\n", mlt / mpl, paired);
    }
    return 0;
}

int accuracy(Args& a, Dataset d) {
    const auto n = a.number("samples", 100000), seed = a.number("seed", 1);
    if (!a.ok) return fail(a.error);
    std::vector<Sample> samples;
    if (!load_samples(a, d, n, seed, &samples)) return fail(a.error);
    const std::vector<Problem> problems = problems_of(samples);
    const Scored lt = score_lambdatwist(samples, problems), pl = score_poselib(samples, problems);
    std::printf("{\"dataset\":\"%s\",\"samples\":%zu,\"seed\":%llu,\"lambdatwist\":%s,\"poselib\":%s}\n",
                a.values.count("input") ? "input" : to_string(d), samples.size(), seed, scored_json(lt).c_str(),
                scored_json(pl).c_str());
    return 0;
}

int solve(Args& a) {
    if (!a.values.count("input") || !a.values.count("output")) return fail("solve needs --input FILE --output FILE");
    std::vector<Sample> samples;
    if (!load_samples(a, Dataset::generic, 0, 0, &samples)) return fail(a.error);
    const std::vector<Problem> problems = problems_of(samples);
    std::vector<double> out(samples.size() * (1 + 4 * kPoseDoubles), 0.0);
    std::vector<poselib::CameraPose> result;
    CameraPose poses[4];
    for (std::size_t i = 0; i < problems.size(); ++i) {
        const int n = solve_poselib(problems[i], result, poses);
        double* o = &out[i * (1 + 4 * kPoseDoubles)];
        o[0] = n;
        for (int k = 0; k < n; ++k) {  // R row-major and t; q and the centre stay 0
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) o[1 + k * kPoseDoubles + 3 * r + c] = poses[k].R(r, c);
            for (int c = 0; c < 3; ++c) o[1 + k * kPoseDoubles + 9 + c] = poses[k].t(c);
        }
    }
    if (tools::write_float64_file(a.values["output"], out) != tools::WriteStatus::ok)
        return fail("cannot write " + a.values["output"]);
    return 0;
}

// Knobs drawn log-uniformly (Xoshiro256, so the search is seeded and reproducible).
SceneFamily random_family(Xoshiro256& rng) {
    auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, rng.uniform(0, 1)); };
    SceneFamily f;
    f.fov = log_uniform(0.02, 1.5);
    f.window = log_uniform(0.02, 1.0);
    f.z_near = log_uniform(0.05, 10.0);
    f.depth_ratio = log_uniform(1.0, 1000.0);
    f.far_ratio = rng.uniform(0, 1) < 0.5 ? 1.0 : log_uniform(1.0, 1e4);
    f.line_offset = rng.uniform(0, 1) < 0.5 ? 1.0 : log_uniform(1e-4, 1.0);
    return f;
}

std::string family_json(const SceneFamily& f) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "{\"fov\":%.17g,\"window\":%.17g,\"z_near\":%.17g,\"depth_ratio\":%.17g,\"far_ratio\":%.17g,"
                  "\"line_offset\":%.17g}",
                  f.fov, f.window, f.z_near, f.depth_ratio, f.far_ratio, f.line_offset);
    return buf;
}

// Lambdatwist's disadvantage on a family: its failures minus PoseLib's on the same samples,
// then (where neither fails, so that the search has a slope to climb) a tenth of
// log10(lambdatwist's p99 pose error / PoseLib's).
struct Trial {
    SceneFamily family;
    Scored lt, pl;
    double score() const {
        const double fails = static_cast<double>(lt.report.failures) - static_cast<double>(pl.report.failures);
        const double p99 = std::log10((lt.report.p99 + 1e-300) / (pl.report.p99 + 1e-300));
        return fails + 0.1 * (std::isfinite(p99) ? p99 : 0.0);
    }
};

Trial run_trial(const SceneFamily& f, std::uint64_t n, std::uint64_t seed) {
    SampleGenerator gen(f, seed);
    std::vector<Sample> samples(n);
    for (Sample& s : samples) s = gen.next();
    const std::vector<Problem> problems = problems_of(samples);
    return {f, score_lambdatwist(samples, problems), score_poselib(samples, problems)};
}

// A perturbation of f in log space (the local phase of the search).
SceneFamily perturb(const SceneFamily& f, Xoshiro256& rng, double step) {
    auto move = [&](double v, double lo, double hi) {
        const double g = std::exp(step * (2 * rng.uniform(0, 1) - 1));
        return std::min(hi, std::max(lo, v * g));
    };
    SceneFamily p = f;
    p.fov = move(f.fov, 0.02, 1.5);
    p.window = move(f.window, 0.02, 1.0);
    p.z_near = move(f.z_near, 0.05, 10.0);
    p.depth_ratio = move(f.depth_ratio, 1.0, 1000.0);
    p.far_ratio = move(f.far_ratio, 1.0, 1e4);
    p.line_offset = move(f.line_offset, 1e-4, 1.0);
    return p;
}

// Random families, then a local search around the best; the score is Trial::score.
int search(Args& a) {
    const auto seed = a.number("seed", 1), candidates = a.number("candidates", 300), n = a.number("samples", 2000);
    if (!a.ok) return fail(a.error);
    Xoshiro256 rng(seed);
    Trial best{};
    bool have = false;
    for (unsigned long long c = 0; c < 2 * candidates; ++c) {
        const bool local = c >= candidates;  // second half: around the best so far
        const SceneFamily f =
            local ? perturb(best.family, rng, 1.0 - 0.9 * (c - candidates) / candidates) : random_family(rng);
        const Trial t = run_trial(f, n, seed + c);
        if (!a.json)
            std::fprintf(stderr, "candidate %llu: lambdatwist %llu, PoseLib %llu failures, score %.3f %s\n", c,
                         static_cast<unsigned long long>(t.lt.report.failures),
                         static_cast<unsigned long long>(t.pl.report.failures), t.score(),
                         family_json(t.family).c_str());
        if (!have || t.score() > best.score()) best = t, have = true;
    }
    std::printf(
        "{\"seed\":%llu,\"candidates\":%llu,\"samples\":%llu,\"score\":%.4f,\"family\":%s,"
        "\"lambdatwist\":%s,\"poselib\":%s}\n",
        seed, 2 * candidates, n, best.score(), family_json(best.family).c_str(), scored_json(best.lt).c_str(),
        scored_json(best.pl).c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return std::fputs(kUsage, stderr), 2;
    Args a;
    a.command = argv[1];
    if (a.command == "--help" || a.command == "-h") return std::fputs(kUsage, stdout), 0;
    for (int i = 2; i < argc; ++i) {
        const std::string s = argv[i];
        if (s == "--json") {
            a.json = true;
            continue;
        }
        if (s.rfind("--", 0) != 0 || i + 1 >= argc) return fail("unexpected argument '" + s + "'");
        const std::string key = s.substr(2);
        if (key != "dataset" && key != "samples" && key != "seed" && key != "passes" && key != "candidates" &&
            key != "input" && key != "output")
            return fail("unknown option " + s);
        a.values[key] = argv[++i];
    }
    Dataset d = Dataset::generic;
    if (a.values.count("dataset") && !parse_dataset(a.values["dataset"], &d))
        return fail("unknown dataset '" + a.values["dataset"] + "' (expected " + dataset_names() + ")");
    if (a.command == "bench") return bench(a, d);
    if (a.command == "accuracy") return accuracy(a, d);
    if (a.command == "search") return search(a);
    if (a.command == "solve") return solve(a);
    return fail("unknown command '" + a.command + "'");
}
