#include "robust/point_loops.hpp"

#include <cmath>

#include "math/lanes.hpp"
#include "math/portable_math.hpp"

namespace lambdatwist::detail {

double robust_cost(RobustLoss loss, double e2, double T) {
    switch (loss) {
        case RobustLoss::truncated: return e2 < T ? e2 : T;
        case RobustLoss::huber: return e2 <= T ? e2 : 2 * std::sqrt(e2 * T) - T;
        case RobustLoss::cauchy: {
            // log(1 + x) by its series while 1 + x would round x away (near convergence).
            const double x = e2 / T;
            return T * (x < 1e-4 ? x * (1 - x * (0.5 - x * (1.0 / 3 - 0.25 * x))) : portable_log(1 + x));
        }
    }
    return e2;
}

double robust_weight(RobustLoss loss, double e2, double T) {
    switch (loss) {
        case RobustLoss::truncated: return e2 < T ? 1 : 0;
        case RobustLoss::huber: return e2 <= T ? 1 : std::sqrt(T / e2);
        case RobustLoss::cauchy: return 1 / (1 + e2 / T);
    }
    return 1;
}

double msac_score(const PnPProblem& pb, const PoseRt& P, double T, double stop_above, int* inliers) {
    double score = 0;
    int count = 0;
    for (const Correspondence& k : pb.pts) {
        const double e2 = squared_error(k, P, pb.s1, pb.s2);
        if (e2 < T) {
            score += e2;
            ++count;
        } else {
            score += T;
        }
        if (score > stop_above) break;
    }
    *inliers = count;
    return score;
}

int mark_inliers(const PnPProblem& pb, const PoseRt& P, double T, std::uint8_t* active) {
    int count = 0;
    const int n = pb.size();
    for (int i = 0; i < n; ++i) {
        active[i] = squared_error(pb.pts[i], P, pb.s1, pb.s2) < T;
        count += active[i];
    }
    return count;
}

double total_cost(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T, const std::uint8_t* active) {
    const double behind = robust_cost(loss, 1e4 * T, T);
    double cost = 0;
    const int n = pb.size();
    for (int i = 0; i < n; ++i) {
        if (active && !active[i]) continue;
        const Correspondence& k = pb.pts[i];
        const double e2 = squared_error(k, P, pb.s1, pb.s2);
        cost += std::isfinite(e2) ? robust_cost(loss, e2, T) : behind;
    }
    return cost;
}

// Each point's two error rows in the two lanes of F2 (error_rows), and the sums of J^T J and
// J^T r over the points in them, each lane on its own; the lanes are added at the end. Every build does the same operations in the same order, so every build gets the same bits.
void normal_equations(const PnPProblem& pb, const PoseRt& P, RobustLoss loss, double T, const std::uint8_t* active,
                      double H[36], double g[6]) {
    F2 h[21], gl[6];  // the upper triangle, row by row
    for (F2& x : h) x = splat(0);
    for (F2& x : gl) x = splat(0);
    const F2 s = F2{pb.s1, pb.s2};
    const int n = pb.size();
    for (int i = 0; i < n; ++i) {
        if (active && !active[i]) continue;
        F2 r, J[6];
        if (!error_rows(pb.pts[i], P, s, &r, J)) continue;  // not in front of the camera
        const double wt = robust_weight(loss, r[0] * r[0] + r[1] * r[1], T);
        if (wt == 0) continue;
        const F2 w = splat(wt);
        for (int a = 0, m = 0; a < 6; ++a) {
            const F2 ja = w * J[a];
            gl[a] += ja * r;
            for (int b = a; b < 6; ++b) h[m++] += ja * J[b];
        }
    }
    for (int a = 0, m = 0; a < 6; ++a) {
        g[a] = gl[a][0] + gl[a][1];
        for (int b = a; b < 6; ++b, ++m) H[6 * a + b] = h[m][0] + h[m][1];
    }
}

}  // namespace lambdatwist::detail
