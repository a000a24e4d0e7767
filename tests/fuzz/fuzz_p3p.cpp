// libFuzzer harness for the P3P solver. The first byte picks the mode:
//  even: the next 144 bytes are the 18 raw doubles (bearings, points): NaN, infinities,
//        denormals, 1e+-300, duplicates... Invariants: at most 4 poses, each finite, R in SO(3)
//        to 1e-9, depths positive; a count > 0 exactly when the status is ok.
//  odd:  the next 8 bytes seed the generic generator: exact, well-conditioned input, where the
//        ground truth must also be among the poses.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <Eigen/Dense>

#include "lambdatwist/dataset.hpp"
#include "lambdatwist/p3p.hpp"
#include "lambdatwist/scoring.hpp"

using namespace lambdatwist;

static void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "invariant violated: %s\n", what);
        std::abort();
    }
}

static void check_poses(const Eigen::Vector3d y[3], const Eigen::Vector3d x[3], const CameraPose* poses, int n,
                        P3PStatus status) {
    check(n >= 0 && n <= 4, "0 <= count <= 4");
    check((n > 0) == (status == P3PStatus::ok), "count > 0 exactly when status is ok");
    for (int k = 0; k < n; ++k) {
        const CameraPose& p = poses[k];
        check(p.R.allFinite() && p.t.allFinite() && p.q.allFinite(), "finite pose");
        check((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "R orthonormal");
        check(std::fabs(p.R.determinant() - 1) <= 1e-9, "det R = 1");
        for (int i = 0; i < 3; ++i) check((p.R * x[i] + p.t).dot(y[i]) > 0, "positive depth");
    }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    CameraPose poses[6];
    // Sentinels past poses[3]: a write there is an out-of-range write.
    poses[4].t = Eigen::Vector3d(12345, 0, 0);
    poses[5].t = Eigen::Vector3d(12345, 0, 0);
    P3PStatus status;
    if ((data[0] & 1) == 0) {
        if (size < 1 + 18 * 8) return 0;
        double v[18];
        std::memcpy(v, data + 1, sizeof v);
        Eigen::Vector3d y[3], x[3];
        for (int i = 0; i < 3; ++i) {
            y[i] = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            x[i] = Eigen::Vector3d(v[9 + 3 * i], v[10 + 3 * i], v[11 + 3 * i]);
        }
        const int n = p3p(y, x, poses, &status);
        Eigen::Vector3d yn[3];
        for (int i = 0; i < 3; ++i) {
            // The solver normalises; so does the depth check (huge bearings scaled first).
            const double m = y[i].cwiseAbs().maxCoeff();
            yn[i] = m > 0 && std::isfinite(m) ? Eigen::Vector3d(y[i] / m).normalized() : y[i];
        }
        if (n > 0) check_poses(yn, x, poses, n, status);
        else check(status != P3PStatus::ok, "status not ok without poses");
    } else {
        if (size < 9) return 0;
        std::uint64_t seed;
        std::memcpy(&seed, data + 1, 8);
        const Sample s = SampleGenerator(Dataset::generic, seed).next();
        const int n = p3p(s.y, s.x, poses, &status);
        check_poses(s.y, s.x, poses, n, status);
        double best = 1e300;
        for (int k = 0; k < n; ++k) best = std::fmin(best, pose_error(s, poses[k].R, poses[k].t));
        check(best <= 1e-6, "ground truth among the poses");
    }
    check(poses[4].t(0) == 12345 && poses[5].t(0) == 12345, "no write past poses[3]");
    return 0;
}
