// One build's p3p() for the in-process comparison (scripts/ab-native.sh): compiled once against
// each tree, its functions named by AB_PREFIX, so that both builds link into one program.
#include <Eigen/Core>
#include <cstdint>

#include "lambdatwist/p3p.hpp"

#define AB_CAT2(a, b) a##b
#define AB_CAT(a, b) AB_CAT2(a, b)

// One pass of p3p() over n problems; the sum keeps the calls from being optimised away.
double AB_CAT(AB_PREFIX, _pass)(const Eigen::Vector3d* y, const Eigen::Vector3d* x, int n) {
    lambdatwist::CameraPose poses[4];
    lambdatwist::P3PStatus status;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const int count = lambdatwist::p3p(y + 3 * i, x + 3 * i, poses, &status);
        sum += count + (count ? poses[0].t[0] : 0.0);
    }
    return sum;
}

// Every problem's count and poses (R row-major, t, q: 16 values a pose, 4 slots a problem).
void AB_CAT(AB_PREFIX, _solve)(const Eigen::Vector3d* y, const Eigen::Vector3d* x, int n, int* counts, double* poses) {
    for (int i = 0; i < n; ++i) {
        lambdatwist::CameraPose p[4];
        counts[i] = lambdatwist::p3p(y + 3 * i, x + 3 * i, p);
        for (int k = 0; k < counts[i]; ++k) {
            double* o = poses + (4 * i + k) * 16;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) o[3 * r + c] = p[k].R(r, c);
            for (int c = 0; c < 3; ++c) o[9 + c] = p[k].t[c];
            for (int c = 0; c < 4; ++c) o[12 + c] = p[k].q[c];
        }
    }
}

// One pass of p3p_batch() over the same n problems (flat: 9 bearings and 9 point coordinates a
// problem; poses and counts as p3p_batch writes them).
double AB_CAT(AB_PREFIX, _batch_pass)(const double* y, const double* x, int n, double* poses, std::uint8_t* counts) {
    return lambdatwist::p3p_batch(y, x, n, poses, counts, nullptr);
}
