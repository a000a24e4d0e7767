#include "lambdatwist/eval/pnp_scenario.hpp"

#include <algorithm>
#include <cmath>

#include "eval/pose_io.hpp"
#include "eval/scenario_random.hpp"

namespace lambdatwist {

namespace {

using detail::random_angle;
using detail::random_direction;
using detail::Vec3;

// Uniform on the spherical cap z >= zmin (Archimedes: z is uniform on the cap).
Vec3 random_cap_direction(SampleGenerator& rng, double zmin) {
    const double z = rng.uniform(zmin, 1.0);
    double c, s;
    random_angle(rng, &c, &s);
    const double r = std::sqrt(1 - z * z);
    return {{r * c, r * s, z}};
}

}  // namespace

const std::vector<PnPCase>& pnp_cases() {
    static const std::vector<PnPCase> cases = {
        {"50 pts, 0% outliers", 50, 0.0, false},         {"100 pts, 25% outliers", 100, 0.25, false},
        {"100 pts, 50% outliers", 100, 0.5, false},      {"200 pts, 75% outliers", 200, 0.75, false},
        {"planar 50 pts, 25% outliers", 50, 0.25, true},
    };
    return cases;
}

int pnp_outlier_count(const PnPCase& c) { return static_cast<int>(std::lround(c.outlier_fraction * c.points)); }

PnPTrial generate_pnp_trial(std::size_t case_index, std::uint64_t seed, std::uint64_t index) {
    const PnPCase& c = pnp_cases()[case_index];
    // The data sets' stream and Gaussian (xoshiro256**, Marsaglia), used as a plain source here.
    SampleGenerator rng(Dataset::generic, detail::trial_seed(case_index, seed, index));
    const ScenarioCamera& cam = kPnPCamera;

    // Camera centre, optical axis towards the origin, random roll about it.
    const double distance = rng.uniform(kPnPMinDistance, kPnPMaxDistance);
    const Vec3 dir = c.planar ? random_cap_direction(rng, kPnPMinElevationSin) : random_direction(rng);
    const Vec3 centre = dir * distance;
    const Vec3 axis = dir * -1.0;
    const Vec3 helper = std::fabs(axis[2]) < 0.9 ? Vec3{{0, 0, 1}} : Vec3{{1, 0, 0}};
    const Vec3 x0 = detail::normalized(detail::cross(helper, axis));
    const Vec3 y0 = detail::cross(axis, x0);
    double cr, sr;
    random_angle(rng, &cr, &sr);
    const Vec3 xc = x0 * cr + y0 * sr;
    const Vec3 yc = detail::cross(axis, xc);  // rows x, y, z: right-handed, det +1
    const Vec3 rows[3] = {xc, yc, axis};

    PnPTrial trial;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) trial.R(r, k) = rows[r][k];
    for (int r = 0; r < 3; ++r) trial.t(r) = -detail::dot(rows[r], centre);

    const int n = c.points;
    trial.pixels.resize(2 * n);
    trial.points.resize(3 * n);
    trial.inliers.assign(n, 1);
    for (int i = 0; i < n; ++i) {
        for (;;) {  // rejection: in front of the camera and inside the image
            const Vec3 X = {{rng.uniform(-1, 1), rng.uniform(-1, 1), c.planar ? 0.0 : rng.uniform(-1, 1)}};
            const Vec3 Xc = {{detail::dot(rows[0], X) + trial.t(0), detail::dot(rows[1], X) + trial.t(1),
                              detail::dot(rows[2], X) + trial.t(2)}};
            if (!(Xc[2] > 0)) continue;
            const double u = cam.fx * (Xc[0] / Xc[2]) + cam.cx;
            const double v = cam.fy * (Xc[1] / Xc[2]) + cam.cy;
            if (!(u >= 0 && u < cam.width && v >= 0 && v < cam.height)) continue;
            for (int k = 0; k < 3; ++k) trial.points[3 * i + k] = X[k];
            trial.pixels[2 * i] = u + kPnPNoisePixels * rng.normal();
            trial.pixels[2 * i + 1] = v + kPnPNoisePixels * rng.normal();
            break;
        }
    }
    // Exactly round(fraction n) outliers: the first m of a partial Fisher-Yates shuffle.
    const int m = pnp_outlier_count(c);
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = 0; i < m; ++i) {
        const int j = std::min(n - 1, i + static_cast<int>(rng.uniform(0, n - i)));
        std::swap(order[i], order[j]);
        const int k = order[i];
        trial.inliers[k] = 0;
        trial.pixels[2 * k] = rng.uniform(0, cam.width);
        trial.pixels[2 * k + 1] = rng.uniform(0, cam.height);
    }
    return trial;
}

void encode_pnp_trial(const PnPTrial& trial, double* out) {
    const int n = static_cast<int>(trial.inliers.size());
    detail::write_rt(trial.R, trial.t, out);
    for (int i = 0; i < 2 * n; ++i) *out++ = trial.pixels[i];
    for (int i = 0; i < 3 * n; ++i) *out++ = trial.points[i];
    for (int i = 0; i < n; ++i) *out++ = trial.inliers[i];
}

PnPTrial decode_pnp_trial(const double* in, int n) {
    PnPTrial trial;
    detail::read_rt(in, &trial.R, &trial.t);
    trial.pixels.assign(in, in + 2 * n);
    in += 2 * n;
    trial.points.assign(in, in + 3 * n);
    in += 3 * n;
    trial.inliers.resize(n);
    for (int i = 0; i < n; ++i) trial.inliers[i] = in[i] != 0;
    return trial;
}

}  // namespace lambdatwist
