// The PnP bench scenario: synthetic 2D-3D matches with noise and outliers, generated
// once here for every estimator the bench measures (lambdatwist native and wasm, and the peers,
// which read the trials from a file).
//
// Camera: pinhole 640 x 480, fx = fy = 500, cx = 320, cy = 240, no distortion. Per trial the
// camera centre is at a distance U[2, 8] from the origin in a uniformly random direction
// (planar cases: elevation at least 30 degrees above the plane z = 0), its optical axis through
// the origin, with a uniformly random roll. Points are uniform in [-1, 1]^3 (planar: z = 0),
// kept only if in front of the camera and projecting inside the image; each pixel gets Gaussian
// noise (sigma = 1 px); then exactly round(fraction * n) points, a uniformly random subset, have
// their pixel replaced by a uniform random pixel of the image (the outliers).
//
// Bit-identical on every platform (Random, and only + - * / sqrt); trial k of a case depends
// only on (case, seed, k), not on how many trials are requested.
//
// Trial file format (headerless little-endian float64, 12 + 6 n values per trial):
//   R (9, row-major), t (3) of the true pose (lambda y = R x + t, pixel = K y / y_z),
//   pixels (2 n: u0 v0 u1 v1 ...), points (3 n), inlier mask (n: 1 = true match, 0 = outlier).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/eval/scenario_camera.hpp"

namespace lambdatwist {

constexpr ScenarioCamera kPnPCamera{500, 500, 320, 240, 640, 480};
constexpr double kPnPNoisePixels = 1.0;
constexpr double kPnPMinDistance = 2.0, kPnPMaxDistance = 8.0;
constexpr double kPnPMinElevationSin = 0.5;  // sin(30 deg): planar cameras at least 30 deg above z = 0

struct PnPCase {
    const char* name;
    int points;
    double outlier_fraction;
    bool planar;
};

// The bench's five cases: 50/0%, 100/25%, 100/50%, 200/75%, planar 50/25%.
const std::vector<PnPCase>& pnp_cases();
int pnp_outlier_count(const PnPCase& c);  // round(fraction * n)

struct PnPTrial {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    std::vector<double> pixels;         // 2 n
    std::vector<double> points;         // 3 n
    std::vector<std::uint8_t> inliers;  // n: 1 for a true match
};

// Trial `index` of pnp_cases()[case_index]; case_index must be below pnp_cases().size().
PnPTrial generate_pnp_trial(std::size_t case_index, std::uint64_t seed, std::uint64_t index);

inline int pnp_trial_doubles(int n) { return 12 + 6 * n; }
void encode_pnp_trial(const PnPTrial& trial, double* out);  // pnp_trial_doubles(n) values
PnPTrial decode_pnp_trial(const double* in, int n);

}  // namespace lambdatwist
