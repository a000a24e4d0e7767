#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lambdatwist/eval/marker_scenario.hpp"
#include "lambdatwist/marker.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "tools.hpp"

namespace lambdatwist::tools {

namespace {

// The three lambdatwist rows of the square-marker table, natively: each call timed alone; then
// a bound, not an estimator: least squares on the four noisy corners started from the true pose,
// i.e. the local minimum of the reprojection error nearest the truth. An estimator that ends on
// a least-squares minimum (every row here but POSIT) can have a pose within 5 degrees no more
// often than this row does, unless the other minimum is itself within 5 degrees.
enum class MarkerSolver { square_marker, p4p, ransac, truth_lm };
constexpr int kMarkerSolvers = 4;
constexpr const char* kSolverNames[kMarkerSolvers] = {
    "lambdatwist solve_square_marker (C++)", "lambdatwist solve_p4p (C++)",
    "lambdatwist estimate_absolute_pose, 4 px (C++)", "bound: least squares from the true pose (C++)"};

MarkerResult solve(MarkerSolver which, const MarkerTrial& trial, const double* object) {
    const Camera camera{kMarkerCamera.fx, kMarkerCamera.fy, kMarkerCamera.cx, kMarkerCamera.cy};
    MarkerResult r;
    MarkerPose two[2];
    CameraPose one;
    RansacResult ransac;
    RansacOptions options;
    options.threshold = 4.0;
    CameraPose truth;  // the bound's start, made before the clock starts (the JS row passes R, t)
    if (which == MarkerSolver::truth_lm) {
        truth.R = trial.R;
        truth.t = trial.t;
        truth.q = rotation_to_quaternion(trial.R);
        options.threshold = 1e4;  // truncated loss beyond every corner's error: plain least squares
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (which == MarkerSolver::square_marker) {
        r.count = solve_square_marker(trial.pixels, kMarkerSize, camera, two);
    } else if (which == MarkerSolver::p4p) {
        r.count = solve_p4p(trial.pixels, object, camera, &one) == PnPStatus::ok ? 1 : 0;
    } else if (which == MarkerSolver::ransac) {
        r.count = estimate_absolute_pose(trial.pixels, object, 4, camera, options, &ransac) == PnPStatus::ok ? 1 : 0;
    } else {
        r.count = refine_pose(trial.pixels, object, 4, camera, truth, options, &ransac) == PnPStatus::ok ? 1 : 0;
    }
    const auto t1 = std::chrono::steady_clock::now();
    r.us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    for (int p = 0; p < r.count; ++p) {
        const CameraPose& pose = which == MarkerSolver::square_marker ? two[p].pose
                                 : which == MarkerSolver::p4p         ? one
                                                                      : ransac.pose;  // also truth_lm
        r.R[p] = pose.R;
        r.t[p] = pose.t;
    }
    return r;
}

}  // namespace

int marker_generate(const MarkerGenerateArgs& args) {
    if (args.output.empty()) return error("marker-generate needs --output FILE");
    if (!(args.sigma >= 0) || !std::isfinite(args.sigma)) return error("--sigma needs a finite value >= 0");
    std::vector<double> out(args.trials * kMarkerTrialDoubles);
    for (std::uint64_t k = 0; k < args.trials; ++k)
        encode_marker_trial(generate_marker_trial(args.seed, k, args.sigma), out.data() + k * kMarkerTrialDoubles);
    if (write_float64_file(args.output, out) != WriteStatus::ok) return error("cannot write " + args.output);
    return 0;
}

int bench_marker(const MarkerGenerateArgs& args, bool json) {
    double object[12];
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) object[3 * i + c] = marker_corner(i, kMarkerSize)(c);
    std::string out =
        "{\"seed\":" + std::to_string(args.seed) + ",\"trials\":" + std::to_string(args.trials) + ",\"sigmas\":[";
    for (int s = 0; s < 3; ++s) {
        const double sigma = kMarkerSigmas[s];
        std::vector<MarkerTrial> trials;
        for (std::uint64_t k = 0; k < args.trials; ++k) trials.push_back(generate_marker_trial(args.seed, k, sigma));
        char head[64];
        std::snprintf(head, sizeof head, "%s{\"sigma\":%g,\"rows\":[", s ? "," : "", sigma);
        out += head;
        if (!json) std::printf("sigma = %g px\n", sigma);
        for (int w = 0; w < kMarkerSolvers; ++w) {
            MarkerAccumulator acc;
            for (const MarkerTrial& t : trials)
                acc.add(score_marker_trial(t, solve(static_cast<MarkerSolver>(w), t, object)));
            const MarkerReport r = acc.report();
            const std::string row = to_json(r);
            out += std::string(w ? "," : "") + "{\"name\":\"" + kSolverNames[w] + "\"," + row.substr(1);
            if (!json) {
                std::printf(
                    "  %-48s flip %6.2f%%  1 of 2 %6.2f%%  no pose %5.2f%%  rot p50 %.3f p90 %.3f deg  pos p50 %.3f%%"
                    "  us p50 %.2f mean %.2f\n",
                    kSolverNames[w], 100 * r.flip_rate, 100 * r.within_rate, 100 * r.failure_rate, r.median_rot_deg,
                    r.p90_rot_deg, 100 * r.median_pos_rel, r.median_us, r.mean_us);
            }
        }
        out += "]}";
    }
    if (json) std::printf("%s]}\n", out.c_str());
    return 0;
}

}  // namespace lambdatwist::tools
