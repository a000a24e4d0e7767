// A quick synthetic scene for the robust-estimator tests (the benchmark has its own generator):
// a 640x480 camera (fx = fy = 500) at distance [2, 8] from the origin looking at it, points in
// [-1, 1]^3 (or z = 0) that project into the image, Gaussian pixel noise, and a random subset
// of pixels replaced by uniform ones.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "lambdatwist/robust_pose.hpp"
#include "random_draws.hpp"

namespace robust_test {

struct Scene {
    lambdatwist::Camera camera{500, 500, 320, 240};
    lambdatwist::CameraPose truth;
    std::vector<double> pixels, points;  // 2n, 3n
    std::vector<std::uint8_t> outlier;   // 1 where the pixel was replaced
};

inline lambdatwist::CameraPose look_at_origin(std::mt19937_64& rng, bool planar) {
    std::uniform_real_distribution<double> U(-1, 1);
    Eigen::Vector3d dir;
    do {
        // z drawn first (random_draws.hpp): the order gcc gave the former
        // Vector3d(U(rng), U(rng), U(rng)), which the scenes' figures (e.g. 72 RANSAC
        // iterations) come from.
        dir = test_draws::draw3(U, rng).reverse();
    } while (dir.norm() > 1 || dir.norm() < 1e-3 || (planar && dir.normalized().z() < 0.5));
    const Eigen::Vector3d C = dir.normalized() * (2 + 3 * (U(rng) + 1));
    const Eigen::Vector3d z = -C.normalized();
    Eigen::Vector3d x = z.unitOrthogonal();
    const double roll = M_PI * U(rng);
    x = Eigen::AngleAxisd(roll, z) * x;
    const Eigen::Vector3d y = z.cross(x);
    lambdatwist::CameraPose pose;
    pose.R.row(0) = x;
    pose.R.row(1) = y;
    pose.R.row(2) = z;
    pose.t = -pose.R * C;
    pose.q = lambdatwist::rotation_to_quaternion(pose.R);
    return pose;
}

inline Scene make_scene(std::uint64_t seed, int n, double outlier_ratio, double noise_px, bool planar = false,
                        const lambdatwist::Camera& camera = {500, 500, 320, 240}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    std::normal_distribution<double> N(0, 1);
    Scene s;
    s.camera = camera;
    s.truth = look_at_origin(rng, planar);
    while (static_cast<int>(s.points.size()) < 3 * n) {
        const double X[3] = {U(rng), U(rng), planar ? 0.0 : U(rng)};
        double uv[2];
        if (!lambdatwist::project(camera, s.truth, X, uv)) continue;
        if (uv[0] < 0 || uv[0] > 640 || uv[1] < 0 || uv[1] > 480) continue;
        s.points.insert(s.points.end(), X, X + 3);
        s.pixels.push_back(uv[0] + noise_px * N(rng));
        s.pixels.push_back(uv[1] + noise_px * N(rng));
    }
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    s.outlier.assign(n, 0);
    const int outliers = static_cast<int>(std::lround(outlier_ratio * n));
    for (int j = 0; j < outliers; ++j) {
        const int i = order[j];
        s.outlier[i] = 1;
        s.pixels[2 * i] = 320 * (U(rng) + 1);
        s.pixels[2 * i + 1] = 240 * (U(rng) + 1);
    }
    return s;
}

}  // namespace robust_test
