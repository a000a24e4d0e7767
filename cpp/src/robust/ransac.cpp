// LO-RANSAC around Lambda Twist P3P: minimal samples of 3 plus a fourth point that every
// candidate must fit before full MSAC scoring, an adaptive iteration count from the best
// inlier ratio, robust LM on each new best (local optimisation) and a final one.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "lambdatwist/p3p.hpp"
#include "lambdatwist/random.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "math/portable_math.hpp"
#include "p3p/p3p_rt.hpp"
#include "planar/planar.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/point_loops.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist {

namespace {

using detail::Correspondence;
using detail::PnPProblem;
using detail::PoseRt;

constexpr int kLocalIterations = 10;    // LM iterations of one local optimisation
constexpr int kFinalIterations = 50;    // of the final refinement
constexpr int kSmallN = 6;              // up to this many points, the least-squares fallback always runs
constexpr int kFallbackSeeds = 4;       // P3P candidates the fallback refines
constexpr int kSmallNIterations = 100;  // up to kSmallN points, at most this many minimal samples

// The few candidates of lowest MSAC score, kept sorted (ties keep the earlier one).
struct Seeds {
    PoseRt pose[kFallbackSeeds];
    double score[kFallbackSeeds];
    int count = 0;
    double worst() const { return count < kFallbackSeeds ? std::numeric_limits<double>::infinity() : score[count - 1]; }
    void offer(const PoseRt& P, double s) {
        if (!(s < worst())) return;
        int i = count < kFallbackSeeds ? count++ : count - 1;
        for (; i > 0 && s < score[i - 1]; --i) {
            pose[i] = pose[i - 1];
            score[i] = score[i - 1];
        }
        pose[i] = P;
        score[i] = s;
    }
};

// Iterations needed to draw, with probability `confidence`, one sample whose 3 points and
// fourth check point are all inliers, at inlier ratio w.
int iterations_needed(double w, double confidence, int max_iterations) {
    const double w4 = w * w * w * w;
    if (w4 >= 1) return 0;
    if (confidence >= 1 || w4 <= 0) return max_iterations;
    const double k = detail::portable_log(1 - confidence) / detail::portable_log(1 - w4);
    return k >= max_iterations ? max_iterations : static_cast<int>(std::ceil(k));
}

void draw_sample(Xoshiro256& rng, std::uint32_t n, int idx[4]) {
    for (int j = 0; j < 4; ++j) {
        bool fresh;
        do {
            idx[j] = static_cast<int>(rng.below(n));
            fresh = true;
            for (int m = 0; m < j; ++m) fresh = fresh && idx[m] != idx[j];
        } while (!fresh);
    }
}

// The bearings and points of three correspondences, as p3p_rt reads them.
void gather(const Correspondence& k0, const Correspondence& k1, const Correspondence& k2, double y9[9], double x9[9]) {
    const Correspondence* k[3] = {&k0, &k1, &k2};
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) y9[3 * i + c] = k[i]->y[c], x9[3 * i + c] = k[i]->X[c];
}

// Minimal samples drawn and solved two at a time (p3p_rt_pair: two problems per SIMD vector),
// handed out one at a time. The generator is used for nothing else, so drawing the next sample
// early changes no result; at most one sample is solved and not used, when the loop ends.
struct SamplePairs {
    int idx[2][4];
    PoseRt poses[2][4];
    int counts[2];
    int next = 2;
    // Sample k's indices and candidates; m its number of candidates.
    void take(Xoshiro256& rng, const PnPProblem& pb, const int*& idx_out, PoseRt*& poses_out, int& m) {
        if (next == 2) {
            double y9[2][9], x9[2][9];
            for (int k = 0; k < 2; ++k) {
                draw_sample(rng, static_cast<std::uint32_t>(pb.size()), idx[k]);
                gather(pb.pts[idx[k][0]], pb.pts[idx[k][1]], pb.pts[idx[k][2]], y9[k], x9[k]);
            }
            detail::p3p_rt_pair(y9, x9, poses, counts);
            next = 0;
        }
        idx_out = idx[next], poses_out = poses[next], m = counts[next];
        ++next;
    }
};

LAMBDATWIST_COLD void fill_result(const PnPProblem& pb, const PoseRt& P, double T, RansacResult* result) {
    const int n = pb.size();
    result->pose = detail::to_camera_pose(P);
    const PoseRt Q = detail::to_rt(result->pose);  // score the pose as returned
    result->inliers.clear();
    result->inliers.resize(n);
    int count = 0;
    double score = 0;
    for (int i = 0; i < n; ++i) {
        const double e2 = detail::squared_error(pb.pts[i], Q, pb.s1, pb.s2);
        if (e2 < T) {
            result->inliers[i] = 1;
            ++count;
            score += e2;
        } else {
            score += T;
        }
    }
    result->num_inliers = count;
    result->score = score;
}

LAMBDATWIST_COLD void clear(RansacResult* result, int n) {
    result->pose = CameraPose();
    result->inliers.clear();
    result->inliers.resize(n > 0 ? n : 0);
    result->num_inliers = result->iterations = result->refinements = 0;
    result->score = 0;
}

// Least-squares LM on all points from the best seeds (for n <= kSmallN the P3P candidates of
// every triple, else those kept during sampling) and, for n = 4, the solve_p4p pose; each
// replaces *best if its MSAC score is lower with 4 or more inliers. Returns the LM runs.
LAMBDATWIST_COLD int least_squares_fallback(const PnPProblem& pb, double T, Seeds seeds, PoseRt* best,
                                            double* best_score) {
    const int n = pb.size();
    int runs = 0;
    auto consider = [&](const PoseRt& P) {
        if (!(detail::all_finite(P.R, 9) && detail::all_finite(P.t, 3))) return;
        int inliers;
        const double score = detail::msac_score(pb, P, T, *best_score, &inliers);
        if (score < *best_score && inliers >= 4) {
            *best = P;
            *best_score = score;
        }
    };
    // n = 4: solve_p4p's pose (P3P on the triples, both planar branches, LM on all four) is the
    // least-squares fit; LM from the triples' candidates as well would only add time.
    if (n > 4 && n <= kSmallN) {
        seeds = Seeds();
        // Every triple, two at a time (p3p_rt_pair), offered in their order.
        double y9[2][9], x9[2][9];
        PoseRt poses[2][4];
        int counts[2], pending = 0;
        auto flush = [&] {
            if (pending == 1) std::copy(y9[0], y9[0] + 9, y9[1]), std::copy(x9[0], x9[0] + 9, x9[1]);
            detail::p3p_rt_pair(y9, x9, poses, counts);
            for (int q = 0; q < pending; ++q)
                for (int c = 0; c < counts[q]; ++c) {
                    int unused;
                    seeds.offer(poses[q][c], detail::msac_score(pb, poses[q][c], T, seeds.worst(), &unused));
                }
            pending = 0;
        };
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j)
                for (int k = j + 1; k < n; ++k) {
                    gather(pb.pts[i], pb.pts[j], pb.pts[k], y9[pending], x9[pending]);
                    if (++pending == 2) flush();
                }
        if (pending) flush();
    }
    if (n == 4) {
        PoseRt P;
        int p4p_runs = 0;
        const bool found = detail::p4p_best(pb, &P, &p4p_runs);
        runs += p4p_runs;
        if (found) consider(detail::to_rt(detail::to_camera_pose(P)));
    }
    for (int s = 0; s < seeds.count; ++s) {
        PoseRt P = seeds.pose[s];
        detail::least_squares_lm(pb, &P);
        ++runs;
        consider(P);
    }
    return runs;
}

// LO and the final refinement run on the inliers of the model they start from, so that even
// the Huber and Cauchy losses see no gross outliers.
PnPStatus ransac(PnPProblem& pb, const RansacOptions& o, RansacResult* result) {
    const int n = pb.size();
    const double T = o.threshold * o.threshold;
    const detail::LMSettings local{kLocalIterations, o.threshold, o.loss};
    Xoshiro256 rng(o.seed);
    pb.active.resize(n);
    PoseRt best{};
    double best_score = std::numeric_limits<double>::infinity();
    int needed = o.max_iterations, iterations = 0, refinements = 0;
    SamplePairs samples;
    Seeds seeds;
    // Up to kSmallN points the fallback below tries every triple anyway: sampling more than
    // kSmallNIterations minimal samples there (all max_iterations when none passes the fourth-point
    // test, as on 4 noisy marker corners: milliseconds per call) adds nothing.
    const int cap =
        n <= kSmallN ? std::min(o.max_iterations, std::max(o.min_iterations, kSmallNIterations)) : o.max_iterations;
    for (; iterations < cap && (iterations < o.min_iterations || iterations < needed); ++iterations) {
        const int* idx;
        PoseRt* poses;
        int m;
        samples.take(rng, pb, idx, poses, m);
        for (int c = 0; c < m; ++c) {
            PoseRt& P = poses[c];  // each candidate once: refined in place
            // While there is no model (and n is above kSmallN, where the fallback draws its own
            // seeds), remember the best-scoring candidates for the least-squares fallback.
            const bool track = n > kSmallN && !std::isfinite(best_score);
            if (!(detail::squared_error(pb.pts[idx[3]], P, pb.s1, pb.s2) < T)) {  // the fourth point
                if (track) {
                    int unused;
                    seeds.offer(P, detail::msac_score(pb, P, T, seeds.worst(), &unused));
                }
                continue;
            }
            int inliers;
            double score = detail::msac_score(pb, P, T, best_score, &inliers);
            // A model needs 4 inliers (no_model otherwise): a sample can hold a point that is
            // never an inlier (one that cannot be undistorted), leaving only 3.
            if (!(score < best_score) || inliers < 4) {
                if (track) seeds.offer(P, score);
                continue;
            }
            if (o.refine) {  // local optimisation: keep it only if it scores better
                PoseRt L = P;
                detail::mark_inliers(pb, P, T, pb.active.data());
                detail::robust_lm(pb, local, &L, pb.active.data());
                ++refinements;
                int lo_inliers;
                const double lo_score = detail::msac_score(pb, L, T, score, &lo_inliers);
                if (lo_score < score && lo_inliers >= 4) {
                    P = L;
                    score = lo_score;
                    inliers = lo_inliers;
                }
            }
            best = P;
            best_score = score;
            needed = iterations_needed(static_cast<double>(inliers) / n, o.confidence, o.max_iterations);
        }
    }
    result->iterations = iterations;
    // Few points, or no hypothesis passed: minimal samples fit 3 points exactly and may predict
    // every other one beyond the threshold (4 noisy marker corners), while a least-squares fit
    // of all points fits them all. Score such fits too.
    if (o.refine && (n <= kSmallN || !std::isfinite(best_score)))
        refinements += least_squares_fallback(pb, T, seeds, &best, &best_score);
    if (!std::isfinite(best_score)) {
        result->refinements = refinements;
        return PnPStatus::no_model;
    }
    if (o.refine) {
        PoseRt F = best;
        detail::mark_inliers(pb, best, T, pb.active.data());
        detail::robust_lm(pb, {kFinalIterations, o.threshold, o.loss}, &F, pb.active.data());
        ++refinements;
        int inliers;
        if (detail::msac_score(pb, F, T, best_score, &inliers) < best_score && inliers >= 4) best = F;
    }
    fill_result(pb, best, T, result);
    if (result->num_inliers < 4) {  // the returned (re-orthonormalised) pose lost one to rounding
        clear(result, n);
        result->iterations = iterations;
        result->refinements = refinements;
        return PnPStatus::no_model;
    }
    result->refinements = refinements;
    return PnPStatus::ok;
}

// One problem buffer per thread, reused across calls: no allocation after the first call of a
// given size.
PnPProblem& scratch_problem() {
    LAMBDATWIST_SCRATCH PnPProblem problem;
    return problem;
}

// Options, then the input (prepare fills the problem), then RANSAC.
template <class Prepare>
PnPStatus checked_ransac(int n, const RansacOptions& options, RansacResult* result, Prepare prepare) {
    if (!result) return PnPStatus::invalid_argument;
    clear(result, n);
    PnPStatus s = detail::check_options(options);
    if (s != PnPStatus::ok) return s;
    PnPProblem& pb = scratch_problem();
    if ((s = prepare(&pb)) != PnPStatus::ok) return s;
    return ransac(pb, options, result);
}

}  // namespace

PnPStatus estimate_absolute_pose(const double* points2d, const double* points3d, int n, const Camera& camera,
                                 const RansacOptions& options, RansacResult* result) {
    return checked_ransac(n, options, result,
                          [&](PnPProblem* pb) { return detail::prepare_pixels(points2d, points3d, n, camera, pb); });
}

PnPStatus estimate_absolute_pose_bearings(const double* bearings, const double* points3d, int n,
                                          const RansacOptions& options, RansacResult* result) {
    return checked_ransac(n, options, result,
                          [&](PnPProblem* pb) { return detail::prepare_bearings(bearings, points3d, n, pb); });
}

LAMBDATWIST_COLD PnPStatus refine_pose(const double* points2d, const double* points3d, int n, const Camera& camera,
                                       const CameraPose& initial, const RansacOptions& options, RansacResult* result) {
    if (!result) return PnPStatus::invalid_argument;
    clear(result, n);
    PnPStatus s = detail::check_options(options);
    if (s != PnPStatus::ok) return s;
    if (!initial.R.allFinite() || !initial.t.allFinite()) return PnPStatus::non_finite_input;
    // The initial rotation must be one (to 1e-6), else the manifold update is meaningless.
    const Eigen::Matrix3d& R = initial.R;
    const double det = R.col(0).dot(R.col(1).cross(R.col(2)));
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && det > 0))
        return PnPStatus::invalid_argument;
    PnPProblem& pb = scratch_problem();
    if ((s = detail::prepare_pixels(points2d, points3d, n, camera, &pb)) != PnPStatus::ok) return s;
    PoseRt P = detail::to_rt(initial);
    const double T = options.threshold * options.threshold;
    result->iterations = detail::robust_lm(pb, {kFinalIterations, options.threshold, options.loss}, &P);
    result->refinements = 1;
    fill_result(pb, P, T, result);
    return PnPStatus::ok;
}

}  // namespace lambdatwist
