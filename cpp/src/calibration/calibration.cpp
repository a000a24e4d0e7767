// calibrate_camera (calibration.hpp): input checks, the model, the closed-form start, the fit,
// the rejection of a bad view, and the deviations.
#include "lambdatwist/calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "calibration/calibration_internal.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist {

const char* to_string(CalibrationStatus status) {
    switch (status) {
        case CalibrationStatus::ok: return "ok";
        case CalibrationStatus::no_views: return "no_views";
        case CalibrationStatus::too_few_points: return "too_few_points";
        case CalibrationStatus::non_finite_input: return "non_finite_input";
        case CalibrationStatus::non_planar_points: return "non_planar_points";
        case CalibrationStatus::degenerate_points: return "degenerate_points";
        case CalibrationStatus::invalid_image_size: return "invalid_image_size";
        case CalibrationStatus::invalid_argument: return "invalid_argument";
        case CalibrationStatus::underdetermined: return "underdetermined";
        case CalibrationStatus::degenerate_views: return "degenerate_views";
        case CalibrationStatus::no_convergence: return "no_convergence";
    }
    return "unknown";
}

namespace {

using detail::PoseRt;
constexpr double kInf = std::numeric_limits<double>::infinity();

CalibrationStatus check_view(const CalibrationView& view) {
    if (view.n < 4 || !view.pixels || !view.points) return CalibrationStatus::too_few_points;
    if (!detail::all_finite(view.pixels, 2L * view.n) || !detail::all_finite(view.points, 3L * view.n))
        return CalibrationStatus::non_finite_input;
    double extent = 0;
    for (int i = 0; i < view.n; ++i)
        extent = std::fmax(extent, std::fmax(std::fabs(view.points[3 * i]), std::fabs(view.points[3 * i + 1])));
    for (int i = 0; i < view.n; ++i)
        if (!(std::fabs(view.points[3 * i + 2]) <= 1e-12 * extent)) return CalibrationStatus::non_planar_points;
    return CalibrationStatus::ok;
}

// The free intrinsics of the options and a distortion model.
std::vector<int> model_params(const CalibrationOptions& o, DistortionModel d) {
    std::vector<int> p;
    if (o.fix_aspect_ratio) {
        p.push_back(detail::kF);
    } else {
        p.push_back(detail::kFx);
        p.push_back(detail::kFy);
    }
    if (!o.fix_principal_point) {
        p.push_back(detail::kCx);
        p.push_back(detail::kCy);
    }
    const int level = static_cast<int>(d);
    if (level >= 1) p.push_back(detail::kK1);
    if (level >= 2) p.push_back(detail::kK2);
    if (level >= 3) p.push_back(detail::kP1), p.push_back(detail::kP2);
    if (level >= 4) p.push_back(detail::kK3);
    return p;
}

int residual_count(const std::vector<CalibrationView>& views) {
    int n = 0;
    for (const CalibrationView& v : views) n += 2 * v.n;
    return n;
}

// The median (the upper middle value of an even count) by insertion sort: a few dozen values
// at most, and std::nth_element's code would cost the wasm module more than the sort.
double median(std::vector<double> v) {
    for (std::size_t i = 1; i < v.size(); ++i)
        for (std::size_t j = i; j > 0 && v[j] < v[j - 1]; --j) std::swap(v[j], v[j - 1]);
    return v[v.size() / 2];
}

// The candidate outlier, or -1: the view whose sum of squares per degree of freedom (2n - 6) is
// largest, when it exceeds a quarter of `ratio` times the median view's (and a floor far below
// any pixel noise, so that rounding on exact data never counts). Only a candidate: the drop is
// confirmed by refitting without it (calibrate_camera).
int outlier_candidate(const std::vector<CalibrationView>& views, const Camera& c, const std::vector<PoseRt>& poses,
                      double ratio) {
    const int nv = static_cast<int>(views.size());
    std::vector<double> e(nv);
    for (int v = 0; v < nv; ++v) e[v] = detail::view_cost(views[v], c, poses[v]) / std::max(2 * views[v].n - 6, 1);
    const double typical = std::fmax(median(e), 1e-6);
    const int worst = static_cast<int>(std::max_element(e.begin(), e.end()) - e.begin());
    return e[worst] > 0.25 * ratio * typical ? worst : -1;
}

double total_view_cost(const std::vector<CalibrationView>& views, const Camera& c, const std::vector<PoseRt>& poses) {
    double cost = 0;
    for (std::size_t v = 0; v < views.size(); ++v) cost += detail::view_cost(views[v], c, poses[v]);
    return cost;
}

// The last start: the median of the focals that single views give (centred principal point,
// square pixels), for when the views together give none (strong distortion bends the
// homographies away from any one pinhole camera); false if no view gives one.
bool median_view_focal(const std::vector<Eigen::Matrix3d>& H, double width, double height, Camera* camera) {
    std::vector<double> focals;
    for (const Eigen::Matrix3d& h : H) {
        Camera c{0, 0, 0, 0};
        if (detail::closed_form_intrinsics({h}, width, height, true, true, &c)) focals.push_back(c.fx);
    }
    if (focals.empty()) return false;
    const double f = median(focals);
    *camera = Camera{f, f, width / 2, height / 2};
    return true;
}

CameraPose to_pose(const PoseRt& P) { return detail::to_camera_pose(P); }

// The residuals' standard deviation at a fit of m intrinsics: sqrt of the views' sum of squares
// over its degrees of freedom.
double noise_sigma(const std::vector<CalibrationView>& views, int m, const Camera& camera,
                   const std::vector<PoseRt>& poses) {
    const int dof = residual_count(views) - m - 6 * static_cast<int>(views.size());
    return std::sqrt(total_view_cost(views, camera, poses) / dof);
}

// The deviations of the intrinsics at a fit: sigma sqrt of the diagonal of (J'J)^-1 (+inf where
// J'J is singular), sigma the residuals' deviation (noise_sigma, into *sigma).
Camera deviations(const std::vector<CalibrationView>& views, const std::vector<int>& params,
                  const detail::CentrePrior& prior, const Camera& camera, const std::vector<PoseRt>& poses,
                  double* sigma) {
    const int m = static_cast<int>(params.size());
    *sigma = noise_sigma(views, m, camera, poses);
    double inverse[detail::kMaxParams * detail::kMaxParams];
    const bool determined = detail::intrinsic_information_inverse(views, params, prior, camera, poses, inverse);
    Camera sd{0, 0, 0, 0};
    for (int j = 0; j < m; ++j) {
        const double s = determined ? *sigma * std::sqrt(inverse[(m + 1) * j]) : kInf;
        switch (params[j]) {
            case detail::kF: sd.fx = sd.fy = s; break;
            case detail::kFx: sd.fx = s; break;
            case detail::kFy: sd.fy = s; break;
            case detail::kCx: sd.cx = s; break;
            case detail::kCy: sd.cy = s; break;
            case detail::kK1: sd.k1 = s; break;
            case detail::kK2: sd.k2 = s; break;
            case detail::kP1: sd.p1 = s; break;
            case detail::kP2: sd.p2 = s; break;
            default: sd.k3 = s; break;
        }
    }
    return sd;
}

}  // namespace

CalibrationStatus calibrate_camera(const std::vector<CalibrationView>& views, double width, double height,
                                   const CalibrationOptions& options, CalibrationResult* result) {
    *result = CalibrationResult();
    if (!(std::isfinite(width) && std::isfinite(height) && width > 0 && height > 0))
        return CalibrationStatus::invalid_image_size;
    if (!(options.max_iterations >= 1 && options.outlier_ratio >= 0 && options.principal_point_prior >= 0 &&
          std::isfinite(options.principal_point_prior) && options.distortion_prior >= 0) ||
        static_cast<int>(options.distortion) < 0 || static_cast<int>(options.distortion) > 4)
        return CalibrationStatus::invalid_argument;
    if (views.empty()) return CalibrationStatus::no_views;
    for (const CalibrationView& v : views) {
        const CalibrationStatus s = check_view(v);
        if (s != CalibrationStatus::ok) return s;
    }
    const int nv = static_cast<int>(views.size());
    std::vector<Eigen::Matrix3d> H(nv);
    for (int v = 0; v < nv; ++v)
        if (!detail::fit_homography(views[v], &H[v])) return CalibrationStatus::degenerate_points;

    // The model: the principal point fixed with fewer than 3 views, distortion terms dropped from
    // the end while the fit has no degree of freedom.
    CalibrationOptions model_options = options;
    if (options.reduce_model && nv < 3) model_options.fix_principal_point = true;
    DistortionModel model = options.distortion;
    std::vector<int> params = model_params(model_options, model);
    const int residuals = residual_count(views);
    while (residuals - static_cast<int>(params.size()) - 6 * nv < 1 && options.reduce_model &&
           model != DistortionModel::none) {
        model = static_cast<DistortionModel>(static_cast<int>(model) - 1);
        params = model_params(model_options, model);
    }
    if (residuals - static_cast<int>(params.size()) - 6 * nv < 1) return CalibrationStatus::underdetermined;

    detail::CentrePrior prior{width / 2, height / 2, 0};  // none in the first fit

    // The starts: the model's closed form (when its principal point is in the image), the
    // centred, square-pixel one, which one tilted view determines, and the median of single
    // views' focals (what is left when strong distortion bends the homographies away from any
    // one pinhole camera); with a radial term, the centred one again with a wide-angle lens's
    // barrel (k1 drawing the image's corner in by a fifth of its radius). The fit from each, the
    // lowest cost kept: four-point views leave a pinhole start far enough off for a local minimum
    // now and then, most of all under strong barrel distortion.
    std::vector<Camera> starts;
    Camera start{0, 0, 0, 0}, centred{0, 0, 0, 0};
    if (detail::closed_form_intrinsics(H, width, height, model_options.fix_aspect_ratio,
                                       model_options.fix_principal_point, &start) &&
        start.cx >= 0 && start.cx <= width && start.cy >= 0 && start.cy <= height)
        starts.push_back(start);
    const bool centred_model = model_options.fix_aspect_ratio && model_options.fix_principal_point;
    const bool has_centred = detail::closed_form_intrinsics(H, width, height, true, true, &centred);
    if (has_centred && (!centred_model || starts.empty())) starts.push_back(centred);
    if (median_view_focal(H, width, height, &start)) starts.push_back(start);
    if (starts.empty()) return CalibrationStatus::degenerate_views;
    if (has_centred && model != DistortionModel::none) {
        centred.k1 = -0.2 * 4 * centred.fx * centred.fx / (width * width + height * height);
        starts.push_back(centred);
    }
    Camera camera{0, 0, 0, 0};
    std::vector<PoseRt> poses;
    int iterations = 0;
    double best = kInf;
    for (Camera c : starts) {
        if (model_options.fix_principal_point) c.cx = width / 2, c.cy = height / 2;
        std::vector<PoseRt> p(nv);
        for (int v = 0; v < nv; ++v) p[v] = detail::pose_from_homography(H[v], c);
        const int it = detail::fit_calibration(views, params, prior, options.max_iterations, &c, &p);
        const double cost = total_view_cost(views, c, p) + detail::prior_cost(params, prior, c);
        if (cost < best || poses.empty()) best = cost, camera = c, poses = std::move(p), iterations = it;
    }

    // The priors (calibration.hpp) on a free principal point and on the radial terms, from the
    // maximum-likelihood fit. The cost is the pixels' sum of squares, not divided by the noise's
    // variance, so a prior's residual is its offset over its deviation times the noise's deviation
    // (sigma, from that fit): the prior then weighs against the views as a Gaussian of that
    // deviation does against pixels of that noise, the same at any noise level (and nothing on
    // exact data).
    const double prior_sd = options.principal_point_prior * std::fmax(width, height);
    const double sigma = noise_sigma(views, static_cast<int>(params.size()), camera, poses);
    if (!model_options.fix_principal_point && prior_sd > 0 && std::isfinite(sigma)) {
        prior.inv_sd = sigma / prior_sd;
        prior.rc2 = (width * width + height * height) / 4 / (camera.fx * camera.fx);
        if (options.distortion_prior > 0) prior.k_inv_sd = sigma / options.distortion_prior;
        iterations = detail::fit_calibration(views, params, prior, options.max_iterations, &camera, &poses);
    }

    // While a view is an outlier (at most a quarter of them, 3 or more views left to compare)
    // that view dropped and the rest refitted.
    std::vector<int> used(nv);
    for (int v = 0; v < nv; ++v) used[v] = v;
    std::vector<CalibrationView> fit_views = views;
    const int max_drops = nv / 4;
    const int m0 = static_cast<int>(params.size());
    for (int drops = 0; drops < max_drops && options.outlier_ratio > 0 && fit_views.size() >= 4; ++drops) {
        const int worst = outlier_candidate(fit_views, camera, poses, options.outlier_ratio);
        if (worst < 0) break;
        // Refitted without it, the rest's residuals must fall by more than outlier_ratio times
        // what a good view's own residuals (2n - 6 degrees of freedom) would account for, at the
        // noise level of the rest: a bad view is far beyond the rest's noise, a good view with
        // few degrees of freedom (a four-point view) is not.
        std::vector<CalibrationView> rest = fit_views;
        std::vector<PoseRt> rest_poses = poses;
        rest.erase(rest.begin() + worst);
        rest_poses.erase(rest_poses.begin() + worst);
        const int dof = residual_count(rest) - m0 - 6 * static_cast<int>(rest.size());
        if (dof < 1) break;
        Camera rest_camera = camera;
        const int rest_iterations =
            detail::fit_calibration(rest, params, prior, options.max_iterations, &rest_camera, &rest_poses);
        const double all_cost = total_view_cost(fit_views, camera, poses);
        const double rest_cost = total_view_cost(rest, rest_camera, rest_poses);
        const double rest_sigma2 = std::fmax(rest_cost / dof, 1e-12);
        const int view_dof = std::max(2 * fit_views[worst].n - 6, 1);
        if (!(all_cost - rest_cost > options.outlier_ratio * view_dof * rest_sigma2)) break;
        fit_views = std::move(rest);
        poses = std::move(rest_poses);
        camera = rest_camera;
        iterations = rest_iterations;
        used.erase(used.begin() + worst);
    }

    // The result: every used view's pose and rms, the dropped views' poses fitted alone.
    const int nu = static_cast<int>(used.size());
    double total = 0;
    int points = 0;
    result->views.assign(nv, CalibrationViewResult());
    for (int k = 0; k < nu; ++k) {
        const double cost = detail::view_cost(fit_views[k], camera, poses[k]);
        if (!std::isfinite(cost) || !(camera.fx > 0 && camera.fy > 0))
            return *result = CalibrationResult(), CalibrationStatus::no_convergence;
        CalibrationViewResult& r = result->views[used[k]];
        r.pose = to_pose(poses[k]);
        r.rms = std::sqrt(cost / fit_views[k].n);
        total += cost;
        points += fit_views[k].n;
    }
    for (int v = 0, k = 0; v < nv; ++v) {
        if (k < nu && used[k] == v) {
            ++k;
            continue;
        }
        std::vector<CalibrationView> one{views[v]};
        std::vector<PoseRt> pose{detail::pose_from_homography(H[v], camera)};
        detail::fit_calibration(one, {}, prior, options.max_iterations, &camera, &pose);
        CalibrationViewResult& r = result->views[v];
        r.pose = to_pose(pose[0]);
        r.rms = std::sqrt(detail::view_cost(one[0], camera, pose[0]) / views[v].n);
        r.used = false;
    }
    // A focal above 100 image sides (a field of view below 0.6 degrees) is the orthographic limit
    // that views without perspective (frontal ones) drift to, where f and the distances trade.
    const double side = std::fmax(width, height);
    if (!(camera.fx <= 100 * side && camera.fy <= 100 * side))
        return *result = CalibrationResult(), CalibrationStatus::degenerate_views;
    const int m = static_cast<int>(params.size());
    const int dof = 2 * points - m - 6 * nu;
    result->camera = camera;
    result->distortion = model;
    result->principal_point_estimated = !model_options.fix_principal_point;
    result->rms = std::sqrt(total / points);
    result->degrees_of_freedom = dof;
    result->iterations = iterations;
    result->views_used = nu;

    // The deviations: sigma^2 (J'J)^-1 on the intrinsics; +inf where J'J is singular.
    result->stddev = deviations(fit_views, params, prior, camera, poses, &result->sigma);
    return CalibrationStatus::ok;
}

}  // namespace lambdatwist
