// libFuzzer harness for the camera calibration (calibration.hpp): calibrate_camera on 0..6 views
// of -1..40 points. The first byte picks raw input (every pixel, point, image size and option
// through fuzz::special_value) or a scene: a calibration scenario problem (eval/calib_scenario.hpp,
// the views cut to at most 6), noise-free or noisy, then hostile edits (special values, a
// point off the plane, a view's points on a line or at one pixel, a view cut below 4 points).
// Invariants: a status in range; anything but ok leaves the default result; ok means a finite
// camera with fx, fy in (0, 100 image sides], deviations >= 0 or +inf (never NaN), one result per
// view with R in SO(3) to 1e-9 and a finite rms, at least one view used, degrees of freedom >= 1;
// bad sizes, options or point counts are never ok; a noise-free unedited scene with the
// maximum-likelihood fit that stopped before its iteration cap comes back exact (ray error below
// 1e-3 px).
#include <cmath>
#include <memory>
#include <vector>

#include "fuzz_input.hpp"
#include "lambdatwist/calibration.hpp"
#include "lambdatwist/eval/calib_scenario.hpp"

using namespace lambdatwist;

namespace {

struct Input {
    std::vector<std::vector<double>> pixels, points;
    double width = 1280, height = 720;
    CalibrationOptions options;
    Camera truth{0, 0, 0, 0};
    bool exact = false;  // a noise-free unedited scene
};

void raw_input(fuzz::Reader& r, Input* in) {
    const int views = r.byte() % 7;
    for (int v = 0; v < views; ++v) {
        const int n = static_cast<int>(r.byte() % 42) - 1;
        const int m = n > 0 ? n : 0;
        in->pixels.emplace_back(2 * m);
        in->points.emplace_back(3 * m);
        for (double& x : in->pixels.back()) x = fuzz::special_value(r);
        for (double& x : in->points.back()) x = r.byte() % 4 ? fuzz::special_value(r) : 0;
        if (n < 0) in->pixels.back().clear(), in->points.back().clear();
    }
    in->width = r.byte() % 4 ? 1280 : fuzz::special_value(r);
    in->height = r.byte() % 4 ? 720 : fuzz::special_value(r);
}

void scene(fuzz::Reader& r, Input* in) {
    const CalibCase c{static_cast<CalibTarget>(r.byte() % 2), 1 + r.byte() % 6, r.byte() % 2 ? 0.0 : 0.5};
    const CalibProblem p = generate_calib_problem(c, r.u64(), r.byte());
    in->truth = p.camera;
    for (const auto& px : p.pixels) {
        in->pixels.push_back(px);
        in->points.push_back(p.points);
    }
    in->exact = c.sigma == 0;
    const int edits = r.byte() % 4;
    for (int e = 0; e < edits && !in->pixels.empty(); ++e) {
        in->exact = false;
        const std::size_t v = r.byte() % in->pixels.size();
        const std::size_t n = in->points[v].size() / 3;
        if (n == 0) continue;  // cut to no points by an earlier edit
        const std::size_t i = r.byte() % n;
        switch (r.byte() % 6) {
            case 0: in->pixels[v][2 * i + r.byte() % 2] = fuzz::special_value(r); break;
            case 1: in->points[v][3 * i + r.byte() % 3] = fuzz::special_value(r); break;
            case 2: in->points[v][3 * i + 2] = 1e-3; break;  // off the plane
            case 3:                                          // every point on one line
                for (std::size_t k = 0; k < n; ++k) in->points[v][3 * k + 1] = 0;
                break;
            case 4:  // every pixel at one place
                for (std::size_t k = 0; k < n; ++k)
                    in->pixels[v][2 * k] = in->pixels[v][0], in->pixels[v][2 * k + 1] = in->pixels[v][1];
                break;
            default:  // below 4 points
                in->pixels[v].resize(2 * (r.byte() % 4));
                in->points[v].resize(in->pixels[v].size() / 2 * 3);
                break;
        }
    }
}

bool rotation(const Eigen::Matrix3d& R) {
    return R.allFinite() && (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-9 &&
           std::fabs(R.determinant() - 1) <= 1e-9;
}

bool camera_finite(const Camera& c) {
    return std::isfinite(c.fx + c.fy + c.cx + c.cy + c.k1 + c.k2 + c.p1 + c.p2 + c.k3);
}

bool deviation_valid(const Camera& s) {
    for (double v : {s.fx, s.fy, s.cx, s.cy, s.k1, s.k2, s.p1, s.p2, s.k3})
        if (!(v >= 0)) return false;  // NaN fails
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    fuzz::Reader r{data, size};
    Input in;
    fuzz::read_raw_or_scene(r, &in, raw_input, scene);
    CalibrationOptions& o = in.options;
    const std::uint8_t flags = r.byte();
    o.fix_aspect_ratio = flags & 1;
    o.fix_principal_point = flags & 2;
    o.reduce_model = !(flags & 4);
    o.distortion = static_cast<DistortionModel>(r.byte() % 6);  // 5: out of range
    o.principal_point_prior = flags & 8 ? fuzz::special_value(r) : flags & 16 ? 0 : 0.02;
    o.outlier_ratio = flags & 32 ? fuzz::special_value(r) : 16;
    o.max_iterations = r.byte() % 40;  // bounded so the fuzzer stays fast; 0 is invalid
    const bool options_valid = o.max_iterations >= 1 && o.outlier_ratio >= 0 && o.principal_point_prior >= 0 &&
                               std::isfinite(o.principal_point_prior) && static_cast<int>(o.distortion) <= 4;

    // Exact-size heap copies: ASan flags any read past a view's points.
    std::vector<std::unique_ptr<double[]>> copies;
    std::vector<CalibrationView> views;
    bool counts_valid = !in.pixels.empty();
    for (std::size_t v = 0; v < in.pixels.size(); ++v) {
        const int n = static_cast<int>(in.points[v].size() / 3);
        copies.emplace_back(new double[2 * n + 1]);
        std::copy(in.pixels[v].begin(), in.pixels[v].end(), copies.back().get());
        const double* px = copies.back().get();
        copies.emplace_back(new double[3 * n + 1]);
        std::copy(in.points[v].begin(), in.points[v].end(), copies.back().get());
        views.push_back({px, copies.back().get(), n});
        counts_valid = counts_valid && n >= 4;
    }
    CalibrationResult res;
    const CalibrationStatus s = calibrate_camera(views, in.width, in.height, o, &res);
    fuzz::check(static_cast<int>(s) >= 0 && static_cast<int>(s) <= 10, "a status in range");
    const bool size_valid = std::isfinite(in.width) && std::isfinite(in.height) && in.width > 0 && in.height > 0;
    if (!options_valid || !counts_valid || !size_valid) fuzz::check(s != CalibrationStatus::ok, "bad input: not ok");
    if (s != CalibrationStatus::ok) {
        fuzz::check(res.views.empty() && res.camera.fx == 0 && res.views_used == 0, "not ok: the default result");
        return 0;
    }
    const double side = std::fmax(in.width, in.height);
    fuzz::check(camera_finite(res.camera), "ok: a finite camera");
    fuzz::check(res.camera.fx > 0 && res.camera.fy > 0 && res.camera.fx <= 100 * side && res.camera.fy <= 100 * side,
                "ok: fx, fy in (0, 100 sides]");
    fuzz::check(deviation_valid(res.stddev), "ok: deviations >= 0 or +inf");
    fuzz::check(res.views.size() == views.size(), "ok: one result per view");
    fuzz::check(res.views_used >= 1 && res.degrees_of_freedom >= 1, "ok: a view used, a degree of freedom");
    fuzz::check(std::isfinite(res.rms) && res.rms >= 0 && std::isfinite(res.sigma), "ok: finite rms and sigma");
    for (const CalibrationViewResult& v : res.views) {
        fuzz::check(rotation(v.pose.R) && v.pose.t.allFinite(), "ok: every view's pose a rotation and finite t");
        fuzz::check(v.rms >= 0 && !std::isnan(v.rms), "ok: every view's rms >= 0");
    }
    // Exact when the fit stopped on its own (before the iteration cap).
    if (in.exact && o.principal_point_prior == 0 && res.iterations < o.max_iterations && o.outlier_ratio > 0 &&
        !o.fix_principal_point && !o.fix_aspect_ratio && static_cast<int>(o.distortion) >= 2 && views.size() >= 3) {
        fuzz::check(ray_error_px(in.truth, res.camera, in.width, in.height) < 1e-3,
                    "a noise-free scene with a free model: the true camera");
    }
    return 0;
}
