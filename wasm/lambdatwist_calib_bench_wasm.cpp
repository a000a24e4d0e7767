// The C ABI of the camera-calibration bench scenario and scorer (cpp/include/lambdatwist/eval/
// calib_scenario.hpp): thin wrappers, so that the JS bench generates and scores with the same code
// as lambdatwist-native bench-calib. A problem is written by the scenario's encoder
// (encode_calib_problem) with the default options, as lambdatwist-native calib-generate writes it,
// so that the bench hands the same bytes to its peers. Layouts of the constants, the estimates and
// the per-problem scores as in wasm/abi.json.
#include <cstdint>
#include <vector>

#include "lambdatwist/eval/calib_scenario.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;

namespace {

constexpr int kCases = sizeof(kCalibCases) / sizeof(kCalibCases[0]);
static_assert(c_abi::calib_scenario::cases + kCases * c_abi::calib_case::doubles == c_abi::calib_scenario::doubles,
              "abi.json: calib_scenario's cases");
static_assert(c_abi::calib_estimate::ms == 1 + c_abi::camera::doubles, "abi.json: calib_estimate");

}  // namespace

// The scenario's constants in the calib_scenario layout (its cases in the calib_case layout);
// returns its size.
LT_EXPORT std::int32_t lt_calib_scenario(double* out) {
    namespace s = c_abi::calib_scenario;
    namespace k = c_abi::calib_case;
    out[s::width] = kCalibWidth;
    out[s::height] = kCalibHeight;
    out[s::fail_px] = kCalibFailPx;
    out[s::case_count] = kCases;
    for (int i = 0; i < kCases; ++i) {
        const CalibCase& c = kCalibCases[i];
        double* v = out + s::cases + i * k::doubles;
        v[k::target] = static_cast<int>(c.target);
        v[k::views] = c.views;
        v[k::sigma] = c.sigma;
        v[k::points] = static_cast<double>(generate_calib_problem(c, 0, 0).points.size() / 3);
    }
    return s::doubles;
}

// Doubles of one problem of `views` views of a target of `points` points, as lt_calib_generate
// writes it.
LT_EXPORT std::int32_t lt_calib_problem_doubles(std::int32_t views, std::int32_t points) {
    return static_cast<std::int32_t>(calib_problem_doubles(views, points));
}

// Problems first .. first + count - 1 of the case (target 0 marker or 1 chessboard, views >= 1,
// noise sigma px) into out, one after the other. 0 or -1.
LT_EXPORT std::int32_t lt_calib_generate(std::int32_t target, std::int32_t views, double sigma, std::uint32_t seed_lo,
                                         std::uint32_t seed_hi, std::uint32_t first, std::int32_t count, double* out) {
    if (count < 0 || views < 1 || views > 1000 || !(sigma >= 0) || (target != 0 && target != 1)) return -1;
    const CalibCase c{static_cast<CalibTarget>(target), views, sigma};
    const std::uint64_t seed = wasm::seed_of(seed_lo, seed_hi);
    const CalibrationOptions defaults;
    for (std::int32_t i = 0; i < count; ++i) {
        const CalibProblem p = generate_calib_problem(c, seed, first + static_cast<std::uint64_t>(i));
        encode_calib_problem(p, defaults, out);
        out += calib_problem_doubles(views, static_cast<int>(p.points.size() / 3));
    }
    return 0;
}

// Scores count estimates (calib_estimate layout) against the problems they were made from (as
// lt_calib_generate writes them, `doubles` in all) with the core's scorer: per problem the
// calib_score layout into per_trial, the report's JSON into out (cap bytes, NUL-terminated).
// Returns the JSON's full length, or -1 if the problems do not match count and doubles.
LT_EXPORT std::int32_t lt_calib_score(const double* problems, std::int32_t doubles, const double* estimates,
                                      std::int32_t count, double* per_trial, char* out, std::int32_t cap) {
    namespace e = c_abi::calib_estimate;
    namespace s = c_abi::calib_score;
    CalibAccumulator acc;
    std::int64_t o = 0;
    for (std::int32_t i = 0; i < count; ++i) {
        if (o + 3 > doubles) return -1;
        const double* v = problems + o;
        const double views = v[2];
        if (!(views >= 0 && views <= 1000) || o + 3 + views > doubles) return -1;
        double total = 0;
        for (int k = 0; k < static_cast<int>(views); ++k) total += v[3 + k];
        if (!(total >= 0 && total <= 1e7)) return -1;
        o += 3 + static_cast<std::int64_t>(views) + c_abi::calibration_options::doubles +
             5 * static_cast<std::int64_t>(total) + c_abi::camera::doubles;
        if (o > doubles) return -1;
        CalibProblem p;
        p.width = v[0];
        p.height = v[1];
        p.camera = wasm::decode_camera(problems + o - c_abi::camera::doubles);
        const double* est = estimates + static_cast<std::int64_t>(i) * e::doubles;
        const CalibTrialScore score =
            score_calibration(p, est[e::ok] != 0, wasm::decode_camera(est + e::camera), est[e::focal_sd], est[e::ms]);
        acc.add(score);
        double* r = per_trial + static_cast<std::int64_t>(i) * s::doubles;
        r[s::focal_rel] = score.focal_rel;
        r[s::ray_px] = score.ray_px;
        r[s::failed] = score.failed;
        r[s::within_2sd] = score.within_2sd;
    }
    if (o != doubles) return -1;
    return wasm::copy_string_out(to_json(acc.report()), out, cap);
}
