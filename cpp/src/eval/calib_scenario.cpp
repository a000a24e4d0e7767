#include "lambdatwist/eval/calib_scenario.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "wasm/abi.hpp"  // the camera layout of the encoding
#include "wasm/calibration_abi.hpp"
#include "eval/report_format.hpp"
#include "eval/scenario_random.hpp"

namespace lambdatwist {

namespace {

using detail::random_angle;
using detail::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kCalibStream = 24;  // + target: apart from the other scenarios' streams
constexpr double kCos15 = 0.96592582628906829, kCos60 = 0.5;
constexpr double kMarkerSide = 0.1, kSquare = 0.025;
constexpr int kBoardCols = 9, kBoardRows = 6;

std::vector<double> target_points(CalibTarget target) {
    std::vector<double> p;
    if (target == CalibTarget::marker) {
        const double h = kMarkerSide / 2;
        const double sign[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
        for (const auto& s : sign) p.insert(p.end(), {s[0] * h, s[1] * h, 0});
        return p;
    }
    for (int r = 0; r < kBoardRows; ++r)
        for (int c = 0; c < kBoardCols; ++c)
            p.insert(p.end(), {(c - (kBoardCols - 1) / 2.0) * kSquare, (r - (kBoardRows - 1) / 2.0) * kSquare, 0});
    return p;
}

// The distortion is monotone, with a slope above 0.2, from the centre out to 1.2 times the
// normalised radius of the image's farthest corner.
bool does_not_fold(const Camera& c, double width, double height) {
    const double dx = std::fmax(c.cx, width - c.cx), dy = std::fmax(c.cy, height - c.cy);
    const double rd_max = 1.2 * std::sqrt(dx * dx + dy * dy) / c.fx;
    for (double r = 0; r <= 5 * rd_max; r += 0.01 * rd_max) {
        const double r2 = r * r;
        if (!(1 + 3 * c.k1 * r2 + 5 * c.k2 * r2 * r2 > 0.2)) return false;
        if (r * (1 + c.k1 * r2 + c.k2 * r2 * r2) >= rd_max) return true;
    }
    return false;
}

Camera draw_camera(SampleGenerator& rng) {
    Camera c{0, 0, 0, 0};
    c.fx = c.fy = rng.uniform(550, 1500);
    for (;;) {
        const double ox = rng.uniform(-25, 25), oy = rng.uniform(-25, 25);
        if (ox * ox + oy * oy < 625) {
            c.cx = kCalibWidth / 2 + ox;
            c.cy = kCalibHeight / 2 + oy;
            break;
        }
    }
    do {
        c.k1 = rng.uniform(-0.35, 0.15);
        c.k2 = rng.uniform(-0.15, 0.15);
    } while (!does_not_fold(c, kCalibWidth, kCalibHeight));
    return c;
}

// A unit 2-vector (cos, sin) of an angle uniform in [15, 60] degrees: a uniform angle of the
// circle, kept when it falls in that arc.
void random_tilt(SampleGenerator& rng, double* c, double* s) {
    do random_angle(rng, c, s);
    while (!(*s >= 0 && *c >= kCos60 && *c <= kCos15));
}

// One draw of a view's geometry; false if a point is behind the camera or outside the image.
bool draw_view(SampleGenerator& rng, const Camera& cam, const std::vector<double>& points, CameraPose* pose,
               std::vector<double>* pixels) {
    const double distance = rng.uniform(0.25, 0.9);
    const double u0 = rng.uniform(0, kCalibWidth), v0 = rng.uniform(0, kCalibHeight);
    const Vec3 ray = detail::normalized(Vec3{{(u0 - cam.cx) / cam.fx, (v0 - cam.cy) / cam.fy, 1.0}});
    const detail::TargetFrame f = detail::draw_target_frame(rng, ray, distance, random_tilt);
    f.pose(&pose->R, &pose->t);
    const int n = static_cast<int>(points.size() / 3);
    pixels->resize(2 * n);
    for (int i = 0; i < n; ++i) {
        double* uv = pixels->data() + 2 * i;
        if (!project(cam, *pose, points.data() + 3 * i, uv)) return false;
        if (!(uv[0] >= 0 && uv[0] < kCalibWidth && uv[1] >= 0 && uv[1] < kCalibHeight)) return false;
    }
    return true;
}

}  // namespace

CalibProblem generate_calib_problem(const CalibCase& c, std::uint64_t seed, std::uint64_t index) {
    SampleGenerator rng(Dataset::generic,
                        detail::trial_seed(kCalibStream + static_cast<std::uint64_t>(c.target), seed, index));
    CalibProblem p;
    p.camera = draw_camera(rng);
    p.points = target_points(c.target);
    p.poses.resize(c.views);
    p.pixels.resize(c.views);
    for (int v = 0; v < c.views; ++v) {
        while (!draw_view(rng, p.camera, p.points, &p.poses[v], &p.pixels[v])) {}
        p.poses[v].q = rotation_to_quaternion(p.poses[v].R);
    }
    for (auto& view : p.pixels)
        for (double& x : view) x += c.sigma * rng.normal();
    return p;
}

std::vector<CalibrationView> calib_views(const CalibProblem& p) {
    std::vector<CalibrationView> views;
    const int n = static_cast<int>(p.points.size() / 3);
    for (const auto& px : p.pixels) views.push_back({px.data(), p.points.data(), n});
    return views;
}

std::size_t calib_problem_doubles(int views, int points) {
    return 3 + static_cast<std::size_t>(views) * (1 + 5 * static_cast<std::size_t>(points)) +
           c_abi::calibration_options::doubles + c_abi::camera::doubles;
}

void encode_calib_problem(const CalibProblem& p, const CalibrationOptions& c, double* out) {
    namespace k = c_abi::camera;
    const std::size_t n = p.points.size() / 3, views = p.pixels.size();
    *out++ = p.width;
    *out++ = p.height;
    *out++ = static_cast<double>(views);
    for (std::size_t v = 0; v < views; ++v) *out++ = static_cast<double>(n);
    wasm::encode_calibration_options(c, out);
    out += c_abi::calibration_options::doubles;
    for (const auto& px : p.pixels)
        for (double x : px) *out++ = x;
    for (std::size_t v = 0; v < views; ++v)
        for (double x : p.points) *out++ = x;
    const Camera& t = p.camera;
    out[k::fx] = t.fx, out[k::fy] = t.fy, out[k::cx] = t.cx, out[k::cy] = t.cy;
    out[k::k1] = t.k1, out[k::k2] = t.k2, out[k::p1] = t.p1, out[k::p2] = t.p2, out[k::k3] = t.k3;
}

double ray_error_px(const Camera& truth, const Camera& est, double width, double height) {
    constexpr int kCols = 16, kRows = 9;
    std::vector<Eigen::Vector3d> a, b;
    for (int r = 0; r < kRows; ++r) {
        for (int c = 0; c < kCols; ++c) {
            const double u = width * (0.1 + 0.8 * c / (kCols - 1)), v = height * (0.1 + 0.8 * r / (kRows - 1));
            double xt, yt, xe, ye;
            if (!undistort(truth, (u - truth.cx) / truth.fx, (v - truth.cy) / truth.fy, &xt, &yt)) return kInf;
            if (!undistort(est, (u - est.cx) / est.fx, (v - est.cy) / est.fy, &xe, &ye)) return kInf;
            a.push_back(Eigen::Vector3d(xt, yt, 1).normalized());
            b.push_back(Eigen::Vector3d(xe, ye, 1).normalized());
        }
    }
    // The rotation R that best maps b onto a (Kabsch).
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < a.size(); ++i) M += a[i] * b[i].transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Eigen::Vector3d rb = R * b[i];
        sum += std::atan2(a[i].cross(rb).norm(), a[i].dot(rb));
    }
    const double e = sum / static_cast<double>(a.size()) * truth.fx;
    return std::isfinite(e) ? e : kInf;
}

CalibTrialScore score_calibration(const CalibProblem& p, bool has_camera, const Camera& est, double focal_sd,
                                  double ms) {
    CalibTrialScore s;
    s.ms = ms;
    s.focal_rel = s.ray_px = kInf;
    const bool valid = has_camera && est.fx > 0 && est.fy > 0 && std::isfinite(est.fx + est.fy + est.cx + est.cy) &&
                       std::isfinite(est.k1 + est.k2 + est.p1 + est.p2 + est.k3);
    if (!valid) return s;
    s.focal_rel = std::fabs((est.fx + est.fy) / 2 - p.camera.fx) / p.camera.fx;
    s.ray_px = ray_error_px(p.camera, est, p.width, p.height);
    s.failed = !(s.ray_px <= kCalibFailPx);
    s.within_2sd = std::fabs(est.fx - p.camera.fx) <= 2 * focal_sd;
    return s;
}

void summarize(const std::vector<CalibTrialScore>& scores, CalibReport* report) {
    CalibReport& r = *report;
    std::vector<double> focal, ray, ms;
    for (const CalibTrialScore& s : scores) {
        r.failures += s.failed;
        r.within_2sd += s.within_2sd;
        focal.push_back(s.focal_rel);
        ray.push_back(s.ray_px);
        ms.push_back(s.ms);
    }
    detail::median_p90(focal, &r.median_focal_rel, &r.p90_focal_rel);
    detail::median_p90(ray, &r.median_ray_px, &r.p90_ray_px);
    r.median_ms = detail::nearest_rank_percentile(ms, 0.5);
}

std::string to_json(const CalibReport& r) {
    return detail::json_report(
        {LT_JSON_FIELD(r, trials), LT_JSON_FIELD(r, failures), LT_JSON_FIELD(r, within_2sd)},
        {LT_JSON_FIELD(r, median_focal_rel), LT_JSON_FIELD(r, p90_focal_rel), LT_JSON_FIELD(r, median_ray_px),
         LT_JSON_FIELD(r, p90_ray_px), LT_JSON_FIELD(r, median_ms)});
}

}  // namespace lambdatwist
