// libFuzzer harness for the robust estimator. Byte 0 picks the call (estimate_absolute_pose,
// the bearing variant, refine_pose, solve_p4p) and byte 1 the point count (4..35); the rest
// are raw doubles: observations, points, camera, threshold, initial pose (NaN, infinities,
// denormals, 1e+-300, duplicates...). Invariants: a known status; on ok a finite pose with R in
// SO(3), a finite score, an inlier mask of n flags whose sum is num_inliers; on anything else
// num_inliers = 0. Iterations are capped so that one input runs in well under a millisecond.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <Eigen/Dense>

#include "lambdatwist/robust_pose.hpp"

using namespace lambdatwist;

static void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "invariant violated: %s\n", what);
        std::abort();
    }
}

static void check_pose(const CameraPose& p) {
    check(p.R.allFinite() && p.t.allFinite() && p.q.allFinite(), "finite pose");
    check((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "R orthonormal");
    check(std::fabs(p.R.determinant() - 1) <= 1e-9, "det R = 1");
}

static void check_result(PnPStatus s, const RansacResult& r, int n) {
    check(static_cast<int>(s) >= 0 && static_cast<int>(s) <= static_cast<int>(PnPStatus::no_model), "known status");
    check(static_cast<int>(r.inliers.size()) == n, "n inlier flags");
    int count = 0;
    for (std::uint8_t f : r.inliers) {
        check(f <= 1, "flags are 0 or 1");
        count += f;
    }
    check(count == r.num_inliers, "num_inliers = sum of flags");
    if (s != PnPStatus::ok) {
        check(r.num_inliers == 0, "no inliers without a pose");
        return;
    }
    check_pose(r.pose);
    check(std::isfinite(r.score) && r.score >= 0, "finite score");
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    const int mode = data[0] & 3;
    const int n = mode == 3 ? 4 : 4 + data[1] % 32;
    const int dims = mode == 1 ? 3 : 2;
    std::vector<double> v(dims * n + 3 * n + 5 + 12, 0.0);
    std::memcpy(v.data(), data + 2, std::min(size - 2, v.size() * sizeof(double)));
    const double* obs = v.data();
    const double* pts = obs + dims * n;
    const double* extra = pts + 3 * n;
    Camera camera{500, 500, 320, 240};
    if (data[1] & 0x80) camera = Camera{extra[0], extra[1], extra[2], extra[3], extra[4] * 1e-3, 0, 0, 0, 0};
    RansacOptions o;
    o.max_iterations = 50;
    o.loss = static_cast<RobustLoss>((data[0] >> 2) % 3);
    if (data[0] & 0x20) o.threshold = std::fabs(extra[4]);
    RansacResult r;
    PnPStatus s;
    switch (mode) {
        case 0: s = estimate_absolute_pose(obs, pts, n, camera, o, &r); break;
        case 1: s = estimate_absolute_pose_bearings(obs, pts, n, o, &r); break;
        case 2: {
            CameraPose start;
            start.R = Eigen::Quaterniond(extra[5], extra[6], extra[7], extra[8]).normalized().toRotationMatrix();
            start.t = Eigen::Vector3d(extra[9], extra[10], extra[11]);
            s = refine_pose(obs, pts, n, camera, start, o, &r);
            break;
        }
        default: {
            CameraPose p;
            s = solve_p4p(obs, pts, camera, &p);
            check(static_cast<int>(s) >= 0 && static_cast<int>(s) <= static_cast<int>(PnPStatus::no_model), "known status");
            if (s == PnPStatus::ok) check_pose(p);
            return 0;
        }
    }
    check_result(s, r, n);
    return 0;
}
