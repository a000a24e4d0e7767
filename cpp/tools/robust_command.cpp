// lambdatwist-native robust: the robust estimator on problems from a file, for comparing the
// wasm build against the native one.
//
// Input (little-endian float64), per problem: n, fx, fy, cx, cy, k1, k2, p1, p2, k3, threshold,
// confidence, min_iterations, max_iterations, seed, loss (0 truncated, 1 huber, 2 cauchy),
// refine (0/1), then 2n pixels and 3n points.
// Output per problem: status, num_inliers, iterations, refinements, score, the pose (19), then
// n inlier flags (0/1), all float64.
#include <cstdint>
#include <string>
#include <vector>

#include "lambdatwist/robust_pose.hpp"
#include "tools.hpp"

namespace lambdatwist::tools {

int cmd_robust(const std::string& input, const std::string& output) {
    std::vector<double> v;  // a trailing partial value is ignored
    if (!read_float64_file(input, &v)) return error("cannot read " + input);
    std::vector<double> out;
    RansacResult r;
    for (std::size_t at = 0; at + 17 <= v.size();) {
        const int n = static_cast<int>(v[at]);
        const double* h = &v[at];
        if (n < 0 || at + 17 + 5 * static_cast<std::size_t>(n) > v.size())
            return error("truncated problem at value " + std::to_string(at));
        const Camera camera{h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8], h[9]};
        RansacOptions o;
        o.threshold = h[10];
        o.confidence = h[11];
        o.min_iterations = static_cast<int>(h[12]);
        o.max_iterations = static_cast<int>(h[13]);
        o.seed = static_cast<std::uint64_t>(h[14]);
        o.loss = static_cast<RobustLoss>(static_cast<int>(h[15]));
        o.refine = h[16] != 0;
        const double* px = h + 17;
        const PnPStatus s = estimate_absolute_pose(px, px + 2 * n, n, camera, o, &r);
        out.insert(out.end(), {static_cast<double>(s), static_cast<double>(r.num_inliers),
                               static_cast<double>(r.iterations), static_cast<double>(r.refinements), r.score});
        double pose[kPoseDoubles];
        encode_pose(r.pose, pose);
        out.insert(out.end(), pose, pose + kPoseDoubles);
        for (int i = 0; i < n; ++i) out.push_back(i < static_cast<int>(r.inliers.size()) ? r.inliers[i] : 0);
        at += 17 + 5 * static_cast<std::size_t>(n);
    }
    if (write_float64_file(output, out) != WriteStatus::ok) return error("cannot write " + output);
    return 0;
}

}  // namespace lambdatwist::tools
