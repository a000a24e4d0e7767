// libFuzzer harness for the robust estimator (robust_pose.hpp): estimate_absolute_pose, its
// bearing variant, refine_pose and solve_p4p on n = -8..63 correspondences. The first byte
// picks raw input (every pixel, point, camera value and option through fuzz::special_value)
// or a scene: a pose, n points in front of a camera (optionally distorted), exact pixels, some
// replaced by outliers, then hostile edits (special values, duplicates, all points on a line).
// Invariants: a status in range; anything but ok leaves num_inliers = 0; ok means a finite
// pose with R in SO(3) to 1e-9, n inlier flags summing to num_inliers >= 4, every flagged point
// within the threshold (recomputed here from the public camera model), a finite score
// <= n threshold^2, iterations <= max_iterations; bad camera or options are never ok; on an
// unedited scene with at most 30 % outliers the true pose comes back (to 1e-6), and refining
// from the truth stays there (without outliers, or with the truncated loss).
#include <memory>
#include <vector>

#include "fuzz_input.hpp"
#include "lambdatwist/robust_pose.hpp"

using namespace lambdatwist;

namespace {

struct Input {
    int n = 0;
    std::vector<double> uv, X, y;  // 2n pixels, 3n points, 3n bearings (of the undistorted pixels)
    Camera camera{500, 500, 320, 240};
    RansacOptions options;
    CameraPose truth;
    bool exact = false;  // unedited scene: truth recoverable
    int outliers = 0;
};

Eigen::Matrix3d rotation(SampleGenerator& g) {
    Eigen::Vector4d q;  // drawn in sequence: the order of a call's arguments is unspecified
    for (int k = 0; k < 4; ++k) q(k) = g.uniform(-1, 1);
    if (q.norm() < 1e-3) q = Eigen::Vector4d(1, 0, 0, 0);
    return quaternion_to_rotation(q.normalized());
}

void bearings_from_pixels(Input* in) {
    in->y.assign(3 * static_cast<std::size_t>(in->n), 0.0);
    for (int i = 0; i < in->n; ++i) {
        double xn = 0, yn = 0;
        undistort(in->camera, (in->uv[2 * i] - in->camera.cx) / in->camera.fx,
                  (in->uv[2 * i + 1] - in->camera.cy) / in->camera.fy, &xn, &yn);
        in->y[3 * i] = xn;
        in->y[3 * i + 1] = yn;
        in->y[3 * i + 2] = 1;
    }
}

void raw_input(fuzz::Reader& r, Input* in) {
    in->n = static_cast<int>(r.byte() % 72) - 8;
    const int m = in->n > 0 ? in->n : 0;
    Camera& c = in->camera;
    for (double* v : {&c.fx, &c.fy, &c.cx, &c.cy, &c.k1, &c.k2, &c.p1, &c.p2, &c.k3}) *v = fuzz::special_value(r);
    in->uv.resize(2 * m);
    in->X.resize(3 * m);
    for (double& v : in->uv) v = fuzz::special_value(r);
    for (double& v : in->X) v = fuzz::special_value(r);
    in->y.resize(3 * m);
    for (double& v : in->y) v = fuzz::special_value(r);
    in->options.threshold = fuzz::special_value(r);
    in->options.confidence = fuzz::special_value(r);
}

// The geometry comes from the generator's stream (well spread, so a clean scene is well
// conditioned); counts, outliers and edits from the fuzz bytes.
void scene(fuzz::Reader& r, Input* in) {
    in->n = 4 + r.byte() % 60;
    SampleGenerator g(Dataset::generic, r.u64());
    Camera& c = in->camera;
    c.fx = 200 + r.byte() * 4;
    c.fy = c.fx * (0.9 + r.byte() / 1280.0);
    if (r.byte() % 2) {  // mild distortion
        c.k1 = (static_cast<int>(r.byte()) - 128) / 1280.0;
        c.p1 = (static_cast<int>(r.byte()) - 128) / 64000.0;
    }
    in->truth.R = rotation(g);
    for (int k = 0; k < 3; ++k) in->truth.t(k) = k < 2 ? g.uniform(-2, 2) : g.uniform(-4, 4);
    in->uv.resize(2 * in->n);
    in->X.resize(3 * in->n);
    const int outlier_percent = r.byte() % 31;
    int outliers = 0;
    bool unusable = false;
    for (int i = 0; i < in->n; ++i) {
        // A pixel in the image and a depth; the world point is where that ray meets the depth.
        const double xn = (g.uniform(0, 640) - c.cx) / c.fx, yn = (g.uniform(0, 480) - c.cy) / c.fy;
        const double depth = g.uniform(1, 17);
        const Eigen::Vector3d Xc(xn * depth, yn * depth, depth);
        const Eigen::Vector3d X = in->truth.R.transpose() * (Xc - in->truth.t);
        for (int k = 0; k < 3; ++k) in->X[3 * i + k] = X(k);
        double uv[2];
        project(c, in->truth, X.data(), uv);
        // The camera model: undistort inverts distort where it says it converged (then the
        // truth stays recoverable); where it does not, the point is unusable.
        const double xd = (uv[0] - c.cx) / c.fx, yd = (uv[1] - c.cy) / c.fy;
        double xu, yu, xr, yr;
        if (undistort(c, xd, yd, &xu, &yu)) {
            distort(c, xu, yu, &xr, &yr);
            fuzz::check(std::fabs(xr - xd) + std::fabs(yr - yd) <= 1e-9 * (1 + std::fabs(xd) + std::fabs(yd)),
                        "undistort inverts distort");
            if (std::fabs(xu - xn) + std::fabs(yu - yn) > 1e-9 * (1 + std::fabs(xn) + std::fabs(yn)))
                unusable = true;  // another preimage
        } else {
            unusable = true;
        }
        const bool outlier = (i * 100) / in->n < outlier_percent && i >= 4;
        if (outlier) ++outliers;
        in->uv[2 * i] = outlier ? uv[0] + 50 + r.byte() : uv[0];
        in->uv[2 * i + 1] = outlier ? uv[1] - 50 - r.byte() : uv[1];
    }
    in->exact = in->n >= 8 && outliers * 10 <= 3 * in->n && !unusable;
    in->outliers = outliers;
    const int edits = r.byte() % 4;
    for (int e = 0; e < edits; ++e) {
        in->exact = false;
        const std::uint8_t op = r.byte();
        const int i = r.byte() % in->n, j = r.byte() % in->n;
        switch (op % 4) {
            case 0: in->uv[2 * i + op / 4 % 2] = fuzz::special_value(r); break;
            case 1: in->X[3 * i + op / 4 % 3] = fuzz::special_value(r); break;
            case 2:
                for (int k = 0; k < 3; ++k) in->X[3 * j + k] = in->X[3 * i + k];
                break;
            default:  // every point on the line through points i and j
                for (int m = 0; m < in->n; ++m)
                    for (int k = 0; k < 3; ++k)
                        in->X[3 * m + k] = in->X[3 * i + k] + (m - i) * 0.125 * (in->X[3 * j + k] - in->X[3 * i + k]);
        }
    }
    bearings_from_pixels(in);
}

// The pixel error of point i under pose p, recomputed here from the public camera model in long
// double (x87: 15-bit exponent). In double, X/Z can overflow where the error itself is small
// (Z = 2e-300 beside Y = -8e8 with fy = 4e-309: Y/Z = -4e308 is beyond the range, fy Y/Z = -1.6),
// and the check would read +inf for a point the estimator rightly flags.
double reprojection_error(const Camera& c, const CameraPose& p, int i, const Input& in, double xu, double yu) {
    using LD = long double;
    const Eigen::Matrix<LD, 3, 1> X(in.X[3 * i], in.X[3 * i + 1], in.X[3 * i + 2]);
    const Eigen::Matrix<LD, 3, 1> Xc = p.R.cast<LD>() * X + p.t.cast<LD>();
    const LD ex = LD(c.fx) * (Xc(0) / Xc(2) - xu), ey = LD(c.fy) * (Xc(1) / Xc(2) - yu);
    return static_cast<double>(std::sqrt(ex * ex + ey * ey));
}

// ransac: estimate_absolute_pose(_bearings), where ok means >= 4 inliers and iterations are
// RANSAC's; refine_pose may return a pose with fewer (its iterations are LM's).
// T: the threshold the call was given (pixels, or radians for the bearing variant).
void check_result(const Input& in, PnPStatus status, const RansacResult& res, bool pixels, bool ransac, double T) {
    fuzz::check(static_cast<int>(status) >= 0 && static_cast<int>(status) <= 6, "status in range");
    if (status != PnPStatus::ok) {
        fuzz::check(res.num_inliers == 0, "no inliers unless ok");
        return;
    }
    const CameraPose& p = res.pose;
    fuzz::check(p.R.allFinite() && p.t.allFinite() && p.q.allFinite(), "finite pose");
    fuzz::check((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "R orthonormal");
    fuzz::check(std::fabs(p.R.determinant() - 1) <= 1e-9, "det R = 1");
    fuzz::check(static_cast<int>(res.inliers.size()) == in.n, "one inlier flag per point");
    int count = 0;
    for (std::uint8_t f : res.inliers) count += f != 0;
    fuzz::check(count == res.num_inliers && (count >= 4 || !ransac), "num_inliers = flags, >= 4 from RANSAC");
    // (A threshold above ~1e154 squares to +inf: then so may the score.)
    fuzz::check(res.score >= 0 && (!std::isfinite(T * T) || res.score <= in.n * T * T * (1 + 1e-12)),
                "score in [0, n T^2]");
    fuzz::check(res.iterations >= 0 && (!ransac || res.iterations <= in.options.max_iterations), "iterations <= max");
    if (!pixels) return;
    const Camera& c = in.camera;
    for (int i = 0; i < in.n; ++i) {
        if (!res.inliers[i]) continue;
        double xu, yu;
        if (!undistort(c, (in.uv[2 * i] - c.cx) / c.fx, (in.uv[2 * i + 1] - c.cy) / c.fy, &xu, &yu)) continue;
        const double e = reprojection_error(c, p, i, in, xu, yu);
        fuzz::check(e <= T * (1 + 1e-6) + 1e-9, "a flagged inlier is within the threshold");
    }
}

double truth_error(const CameraPose& a, const CameraPose& b) {
    return (a.R - b.R).cwiseAbs().sum() + (a.t - b.t).cwiseAbs().sum();
}

bool camera_valid(const Camera& c) {
    return std::isfinite(c.fx) && std::isfinite(c.fy) && c.fx > 0 && c.fy > 0 && std::isfinite(c.cx) &&
           std::isfinite(c.cy) && std::isfinite(c.k1) && std::isfinite(c.k2) && std::isfinite(c.p1) &&
           std::isfinite(c.p2) && std::isfinite(c.k3);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    fuzz::Reader r{data, size};
    Input in;
    const bool is_scene = fuzz::read_raw_or_scene(r, &in, raw_input, scene);
    RansacOptions& o = in.options;
    if (is_scene) o.threshold = 0.5 + r.byte() / 32.0;
    o.max_iterations = r.byte() % 201;  // bounded so the fuzzer stays fast
    o.min_iterations = r.byte() % 8;
    o.seed = r.u64();
    o.loss = static_cast<RobustLoss>(r.byte() % 3);
    o.refine = r.byte() % 4 != 0;
    const bool options_valid = std::isfinite(o.threshold) && o.threshold > 0 && o.confidence > 0 && o.confidence <= 1 &&
                               o.max_iterations >= 1 && o.min_iterations <= o.max_iterations;

    // Exact-size heap copies: ASan flags any read past the n correspondences.
    const std::size_t m = in.n > 0 ? static_cast<std::size_t>(in.n) : 0;
    std::unique_ptr<double[]> uv(new double[2 * m + 1]), X(new double[3 * m + 1]), y(new double[3 * m + 1]);
    std::copy(in.uv.begin(), in.uv.end(), uv.get());
    std::copy(in.X.begin(), in.X.end(), X.get());
    std::copy(in.y.begin(), in.y.end(), y.get());

    RansacResult res;
    const PnPStatus status = estimate_absolute_pose(uv.get(), X.get(), in.n, in.camera, o, &res);
    check_result(in, status, res, true, true, o.threshold);
    if (!camera_valid(in.camera) || !options_valid || in.n < 4)
        fuzz::check(status != PnPStatus::ok, "bad camera, options or n: not ok");
    if (in.exact && options_valid && o.max_iterations >= 50 && o.refine) {
        fuzz::check(status == PnPStatus::ok, "clean scene: ok");
        fuzz::check(truth_error(res.pose, in.truth) <= 1e-6 * (1 + in.truth.t.norm()), "clean scene: the true pose");
    }

    RansacOptions ob = o;
    ob.threshold = o.threshold / in.camera.fx;  // radians, about the same as the pixel threshold
    RansacResult rb;
    const PnPStatus sb = estimate_absolute_pose_bearings(y.get(), X.get(), in.n, ob, &rb);
    check_result(in, sb, rb, false, true, ob.threshold);

    RansacResult rr;
    const PnPStatus sr = refine_pose(uv.get(), X.get(), in.n, in.camera, in.exact ? in.truth : res.pose, o, &rr);
    check_result(in, sr, rr, true, false, o.threshold);
    // (Huber and Cauchy give outliers some weight, so only the truncated loss keeps the truth exactly with outliers.)
    if (in.exact && options_valid && (in.outliers == 0 || o.loss == RobustLoss::truncated))
        fuzz::check(sr == PnPStatus::ok && truth_error(rr.pose, in.truth) <= 1e-6 * (1 + in.truth.t.norm()),
                    "refining the truth stays there");

    if (in.n >= 4) {
        CameraPose p4;
        const PnPStatus s4 = solve_p4p(uv.get(), X.get(), in.camera, &p4);
        fuzz::check(static_cast<int>(s4) >= 0 && static_cast<int>(s4) <= 6, "p4p status in range");
        if (s4 == PnPStatus::ok) {
            fuzz::check(p4.R.allFinite() && p4.t.allFinite(), "p4p pose finite");
            fuzz::check((p4.R.transpose() * p4.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9,
                        "p4p R orthonormal");
        }
    }
    return 0;
}
