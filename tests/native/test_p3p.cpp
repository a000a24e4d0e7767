// The solver end to end: every pose reproduces its input, the truth is found, and bad input
// yields zero poses with the right status and no stray writes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/scoring.hpp"
#include "lambdatwist/p3p.hpp"
#include "random_draws.hpp"
#include "special_values.hpp"

using namespace lambdatwist;
using Eigen::Vector3d;

namespace {

// Residual of Eq. (1) for one pose, relative: max_i |v_i - (v_i . y_i) y_i| / |v_i|, v_i = R x_i + t.
double reprojection_residual(const CameraPose& p, const Vector3d y[3], const Vector3d x[3], bool* in_front) {
    double worst = 0;
    *in_front = true;
    for (int i = 0; i < 3; ++i) {
        const Vector3d v = p.R * x[i] + p.t;
        const Vector3d yn = y[i].normalized();
        const double lambda = v.dot(yn);
        *in_front = *in_front && lambda > 0;
        worst = std::max(worst, (v - lambda * yn).norm() / v.norm());
    }
    return worst;
}

void expect_valid_pose(const CameraPose& p, const Vector3d y[3], const Vector3d x[3]) {
    bool in_front;
    EXPECT_LE(reprojection_residual(p, y, x, &in_front), 1e-9);
    EXPECT_TRUE(in_front);
    EXPECT_LE((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(p.R.determinant(), 1, 1e-9);
    EXPECT_NEAR(p.q.norm(), 1, 1e-12);
    EXPECT_GE(p.q(0), 0);
    EXPECT_LE((quaternion_to_rotation(p.q) - p.R).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE((p.center() + p.R.transpose() * p.t).norm(), 1e-9 * (1 + p.t.norm()));
}

// A simple well-conditioned problem: camera at the origin looking down +z.
void simple_problem(Vector3d y[3], Vector3d x[3]) {
    x[0] = Vector3d(0, 0, 5), x[1] = Vector3d(1, 0, 6), x[2] = Vector3d(0, 1, 4);
    for (int i = 0; i < 3; ++i) y[i] = x[i].normalized();
}

// The next sample of a dataset's stream, solved by p3p with the default options.
struct Solved {
    Sample sample;
    CameraPose poses[4];
    P3PStatus status;
    int n;
};

Solved solve_next(SampleGenerator& gen) {
    Solved got;
    got.sample = gen.next();
    got.n = p3p(got.sample.y, got.sample.x, got.poses, &got.status);
    return got;
}

}  // namespace

// Generic, wide-depth and narrow data: every pose meets the 1e-9 bound. Near-degenerate data (a
// third point 1e-3 off the line) is ill-conditioned: the rotation about the long edge is only
// as good as the data's rounding allows, so there the bound holds for all but a small fraction
// of poses (measured: 3 of 4e5, worst 1.3e-8), and 1e-6 for all.
TEST(P3P, EveryPoseReproducesItsInputOnEveryDataset) {
    struct Case {
        Dataset d;
        double max_fraction_over;  // of poses with residual above 1e-9
        double worst;
    };
    for (const Case& c :
         {Case{Dataset::generic, 0, 1e-9}, Case{Dataset::wide_depth, 0, 1e-9}, Case{Dataset::narrow, 0, 1e-9},
          Case{Dataset::near_degenerate, 1e-4, 1e-6}, Case{Dataset::extreme_depth, 1e-3, 1e-6}}) {
        SCOPED_TRACE(to_string(c.d));
        SampleGenerator gen(c.d, 11);
        int total = 0, over = 0;
        for (int s = 0; s < 50000; ++s) {
            const Solved got = solve_next(gen);
            ASSERT_LE(got.n, 4);
            EXPECT_EQ(got.status, got.n > 0 ? P3PStatus::ok : P3PStatus::no_solution);
            for (int k = 0; k < got.n; ++k) {
                const CameraPose& p = got.poses[k];
                bool in_front;
                const double r = reprojection_residual(p, got.sample.y, got.sample.x, &in_front);
                EXPECT_TRUE(in_front);
                EXPECT_LE(r, c.worst);
                over += r > 1e-9;
                EXPECT_LE((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
                EXPECT_NEAR(p.R.determinant(), 1, 1e-9);
                EXPECT_NEAR(p.q.norm(), 1, 1e-12);
            }
            total += got.n;
            if (HasFailure()) return;
        }
        EXPECT_GT(total, 50000);
        EXPECT_LE(over, c.max_fraction_over * total) << over << " of " << total;
    }
}

TEST(P3P, RecoversTheGroundTruthOn100kGenericSamples) {
    SampleGenerator gen(Dataset::generic, 2024);
    AccuracyAccumulator acc;
    CameraPose poses[4];
    for (int s = 0; s < 100000; ++s) {
        const Sample sample = gen.next();
        acc.add(score_sample(sample, poses, p3p(sample.y, sample.x, poses)));
    }
    const AccuracyReport r = acc.report();
    EXPECT_LE(r.failures, 1u);
    EXPECT_EQ(r.duplicates, 0u);
    EXPECT_EQ(r.invalid, 0u);
    EXPECT_NEAR(r.mean_solutions, 1.69, 0.03);
    EXPECT_LT(r.p99, 1e-10);
}

// Exact, valid input (the generator keeps only triples whose true pose puts every point in
// front) always has a pose: no_solution there is a lost root. 10^5 samples of every dataset.
TEST(P3P, NeverNoSolutionOnExactInputOfAnyDataset) {
    for (int d = 0; d < kDatasetCount; ++d) {
        const Dataset dataset = static_cast<Dataset>(d);
        SCOPED_TRACE(to_string(dataset));
        SampleGenerator gen(dataset, 1);
        int lost = 0, scale_free_failures = 0;
        for (int s = 0; s < 100000; ++s) {
            const Solved got = solve_next(gen);
            if (got.n == 0 || got.status != P3PStatus::ok) {
                if (++lost <= 3) ADD_FAILURE() << "sample " << s << ": " << to_string(got.status);
            }
            scale_free_failures += !score_sample(got.sample, got.poses, got.n).scale_free;
        }
        EXPECT_EQ(lost, 0);
        // Measured at seed 1: 0 per 10^5 on every dataset but narrow-far (74 per 10^6, against
        // PoseLib's 3,192) and extreme-depth (6 per 10^6).
        EXPECT_LE(scale_free_failures, dataset == Dataset::narrow_far ? 12 : 2);
    }
}

// Triples that an earlier solver lost (no_solution, or the true pose off by 1e-4; the last six
// 1e-6 rad off), by dataset, seed 1 and index: each cause had its own fix (p3p.cpp's relabel and
// tau-quadratic bound, lambda_refine.hpp's relative residuals, fold split, floor-relative
// convergence, the slow path for depths spanning 1e3 (wide_spread) and its two-step look-ahead).
TEST(P3P, RegressionTriplesFindTheirTruePose) {
    struct Case {
        Dataset d;
        int index;
    };
    for (const Case& c :
         {Case{Dataset::near_degenerate, 94208}, Case{Dataset::near_degenerate, 128698},
          Case{Dataset::near_degenerate, 150309}, Case{Dataset::near_degenerate, 267778}, Case{Dataset::narrow, 831895},
          Case{Dataset::extreme_depth, 241603}, Case{Dataset::extreme_depth, 287271},
          Case{Dataset::extreme_depth, 301236}, Case{Dataset::extreme_depth, 857669},
          Case{Dataset::extreme_depth, 977528}, Case{Dataset::extreme_depth, 341559}, Case{Dataset::narrow_far, 19784},
          Case{Dataset::narrow_far, 44209}}) {
        SCOPED_TRACE(std::string(to_string(c.d)) + " " + std::to_string(c.index));
        SampleGenerator gen(c.d, 1);
        for (int s = 0; s < c.index; ++s) gen.next();
        const Sample sample = gen.next();
        CameraPose poses[4];
        P3PStatus status;
        const int n = p3p(sample.y, sample.x, poses, &status);
        ASSERT_GT(n, 0) << to_string(status);
        const SampleScore score = score_sample(sample, poses, n);
        EXPECT_TRUE(score.scale_free);
        EXPECT_LE(score.error, kSuccessThreshold);
        // The batch path returns the same poses (it shares the fixes).
        double y9[9], x9[9], out[4 * kPoseDoubles];
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) y9[3 * i + k] = sample.y[i](k), x9[3 * i + k] = sample.x[i](k);
        std::uint8_t count;
        p3p_batch(y9, x9, 1, out, &count);
        EXPECT_EQ(count, n);
    }
}

// A far point opposite the shortest edge, as x1, x2 or x3: the relabelling makes the order of
// the correspondences irrelevant (the first-found bug: x1 far lost 7 % of such triples).
TEST(P3P, FarPointInEveryPosition) {
    SampleGenerator gen(Dataset::extreme_depth, 5);
    int lost[3] = {0, 0, 0};
    for (int s = 0; s < 20000; ++s) {
        const Sample sample = gen.next();
        for (int rot = 0; rot < 3; ++rot) {
            Vector3d y[3], x[3];
            for (int i = 0; i < 3; ++i) y[i] = sample.y[(i + rot) % 3], x[i] = sample.x[(i + rot) % 3];
            CameraPose poses[4];
            const int n = p3p(y, x, poses);
            lost[rot] += !score_sample(sample, poses, n).scale_free;
        }
    }
    for (int rot = 0; rot < 3; ++rot) EXPECT_LE(lost[rot], 1) << "rotation " << rot;
}

TEST(P3P, EveryMethodChoiceGivesTheSamePoses) {
    SampleGenerator gen(Dataset::generic, 5);
    CameraPose a[4], b[4];
    P3POptions newton;  // every non-default choice at once
    newton.cubic = CubicRootMethod::newton;
    newton.quaternion = QuaternionMethod::from_correspondences;
    newton.planes = PlaneMethod::eigen;
    for (int s = 0; s < 20000; ++s) {
        const Sample sample = gen.next();
        const int na = p3p(sample.y, sample.x, a);
        const int nb = p3p(sample.y, sample.x, b, newton);
        ASSERT_EQ(na, nb);
        for (int k = 0; k < na; ++k) {
            // Matched by rotation (the order may differ when the roots differ).
            int best = 0;
            for (int m = 1; m < nb; ++m)
                if ((b[m].R - a[k].R).norm() < (b[best].R - a[k].R).norm()) best = m;
            EXPECT_LE((b[best].R - a[k].R).cwiseAbs().maxCoeff(), 1e-8);
            EXPECT_LE((b[best].q - a[k].q).cwiseAbs().maxCoeff(), 1e-8);
        }
    }
}

TEST(P3P, BearingLengthAndWorldScaleDoNotMatter) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    CameraPose ref[4];
    const int n = p3p(y, x, ref);
    ASSERT_GE(n, 1);
    for (double world_scale : {1e-200, 1e-9, 1e9, 1e200}) {
        Vector3d ys[3], xs[3];
        for (int i = 0; i < 3; ++i) {
            ys[i] = y[i] * (i + 1) * 1e-100;  // any positive length
            xs[i] = x[i] * world_scale;
        }
        CameraPose poses[4];
        P3PStatus status;
        ASSERT_EQ(p3p(ys, xs, poses, &status), n) << world_scale;
        EXPECT_EQ(status, P3PStatus::ok);
        // The same poses, in any order: the problem has two equal edges (a12 = a13), and the
        // scaled copies' rounding may break that tie the other way (the solver relabels the
        // points so that the shortest edge is x1 x2), which reorders the solutions.
        for (int k = 0; k < n; ++k) {
            double best = INFINITY;
            for (int m = 0; m < n; ++m)
                best = std::fmin(best, std::fmax((poses[k].R - ref[m].R).cwiseAbs().maxCoeff(),
                                                 (poses[k].t / world_scale - ref[m].t).cwiseAbs().maxCoeff()));
            EXPECT_LE(best, 1e-12) << world_scale << " pose " << k;
        }
    }
}

TEST(P3P, FindsTheTruthOfASimpleProblem) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    CameraPose poses[4];
    const int n = p3p(y, x, poses);
    bool found = false;
    for (int k = 0; k < n; ++k)
        found |= (poses[k].R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-12 &&
                 poses[k].t.cwiseAbs().maxCoeff() < 1e-12;
    EXPECT_TRUE(found);
}

// Degenerate and non-finite input: zero poses, the right status, nothing written past poses[3]
// and nothing at all written for rejected input.
class BadInput : public ::testing::Test {
protected:
    CameraPose poses[6];
    unsigned char before[sizeof(CameraPose) * 6];

    void SetUp() override { std::memcpy(before, static_cast<void*>(poses), sizeof before); }
    void expect(const Vector3d y[3], const Vector3d x[3], P3PStatus expected) {
        P3PStatus status = P3PStatus::ok;
        EXPECT_EQ(p3p(y, x, poses, &status), 0);
        EXPECT_EQ(status, expected) << to_string(status);
        EXPECT_EQ(std::memcmp(before, static_cast<void*>(poses), sizeof before), 0);
        EXPECT_EQ(check_p3p_input(y, x), expected);
    }
};

TEST_F(BadInput, CollinearWorldPoints) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    x[2] = x[0] + 0.37 * (x[1] - x[0]);
    expect(y, x, P3PStatus::collinear_points);
    x[2] = x[0] + 1e-14 * Vector3d(0, 1, 0) + 2.0 * (x[1] - x[0]);  // 1e-14 relative: still degenerate
    expect(y, x, P3PStatus::collinear_points);
}

TEST_F(BadInput, CoincidentWorldPoints) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    x[1] = x[0];
    expect(y, x, P3PStatus::coincident_points);
    for (auto& p : x) p = Vector3d(1, 2, 3);
    expect(y, x, P3PStatus::coincident_points);
    for (auto& p : x) p = Vector3d::Zero();
    expect(y, x, P3PStatus::coincident_points);
}

TEST_F(BadInput, ParallelBearings) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    y[2] = 3.0 * y[0];
    expect(y, x, P3PStatus::parallel_bearings);
}

TEST_F(BadInput, ZeroBearing) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    for (int i = 0; i < 3; ++i) {
        Vector3d yz[3] = {y[0], y[1], y[2]};
        yz[i] = Vector3d::Zero();
        expect(yz, x, P3PStatus::zero_bearing);
    }
}

TEST_F(BadInput, NonFiniteValueInAnyCoordinate) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    for (double bad : {kNaN, kInf, -kInf}) {
        for (int v = 0; v < 18; ++v) {
            Vector3d yb[3] = {y[0], y[1], y[2]}, xb[3] = {x[0], x[1], x[2]};
            (v < 9 ? yb[v / 3] : xb[(v - 9) / 3])(v % 3) = bad;
            expect(yb, xb, P3PStatus::non_finite_input);
        }
    }
}

TEST(P3P, HugeFiniteValuesGiveFinitePosesOrNone) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    x[0](0) = 1.7e308;  // differences overflow: the solver rescales
    CameraPose poses[4];
    P3PStatus status;
    const int n = p3p(y, x, poses, &status);
    for (int k = 0; k < n; ++k) {
        EXPECT_TRUE(poses[k].R.allFinite());
        EXPECT_TRUE(poses[k].t.allFinite());
    }
    EXPECT_NE(status, P3PStatus::non_finite_input);
}

TEST(P3P, StatusIsNoSolutionExactlyWhenValidInputHasNoPose) {
    // Random bearings and points: many have no pose with all points in front.
    std::mt19937_64 rng(9);
    std::normal_distribution<double> N(0, 1);
    int none = 0, some = 0;
    CameraPose poses[4];
    for (int s = 0; s < 20000; ++s) {
        Vector3d y[3], x[3];
        for (int i = 0; i < 3; ++i) {
            y[i] = test_draws::draw3(N, rng);
            x[i] = test_draws::draw3(N, rng);
        }
        P3PStatus status;
        const int n = p3p(y, x, poses, &status);
        ASSERT_EQ(status, n > 0 ? P3PStatus::ok : P3PStatus::no_solution);
        for (int k = 0; k < n; ++k) expect_valid_pose(poses[k], y, x);
        (n ? some : none)++;
    }
    EXPECT_GT(none, 1000);
    EXPECT_GT(some, 1000);
}

TEST(P3P, VectorOverloadChecksSizes) {
    Vector3d y[3], x[3];
    simple_problem(y, x);
    std::vector<CameraPose> out(7);
    P3PStatus status;
    EXPECT_EQ(p3p(std::vector<Vector3d>(y, y + 2), std::vector<Vector3d>(x, x + 3), &out, &status), 0);
    EXPECT_EQ(status, P3PStatus::invalid_argument);
    EXPECT_TRUE(out.empty());
    const int n = p3p(std::vector<Vector3d>(y, y + 3), std::vector<Vector3d>(x, x + 3), &out, &status);
    EXPECT_GE(n, 1);
    EXPECT_EQ(out.size(), static_cast<std::size_t>(n));
}

TEST(P3P, StatusNamesAreDistinct) {
    std::set<std::string> names;
    for (int s = 0; s <= 7; ++s) names.insert(to_string(static_cast<P3PStatus>(s)));
    EXPECT_EQ(names.size(), 8u);
}

// Each P3POptions field alone against the defaults, on 20,000 samples: where it must change
// the output (some bits differ, or accuracy drops), and where it must not (the same poses to
// rounding, or bit for bit). An option the solver ignored would fail the first half.
namespace {

struct OptionComparison {
    int samples = 0;
    int count_differs = 0;         // problems with another number of poses
    int bits_differ = 0;           // problems with any bit of R, t or q different
    int rt_bits_differ = 0;        // problems with any bit of R or t different
    double max_rt = 0, max_q = 0;  // largest |difference| after matching poses by rotation
    std::size_t failures_default = 0, failures_option = 0;
};

OptionComparison compare_with_defaults(const P3POptions& options, Dataset dataset, int samples = 20000) {
    OptionComparison c;
    SampleGenerator gen(dataset, 5);
    AccuracyAccumulator acc_default, acc_option;
    CameraPose a[4], b[4];
    for (int s = 0; s < samples; ++s) {
        const Sample sample = gen.next();
        const int na = p3p(sample.y, sample.x, a);
        const int nb = p3p(sample.y, sample.x, b, options);
        acc_default.add(score_sample(sample, a, na));
        acc_option.add(score_sample(sample, b, nb));
        ++c.samples;
        if (na != nb) {
            ++c.count_differs;
            continue;
        }
        bool bits = false, rt_bits = false;
        for (int k = 0; k < na; ++k) {
            rt_bits |= std::memcmp(a[k].R.data(), b[k].R.data(), 9 * sizeof(double)) != 0 ||
                       std::memcmp(a[k].t.data(), b[k].t.data(), 3 * sizeof(double)) != 0;
            bits |= rt_bits || std::memcmp(a[k].q.data(), b[k].q.data(), 4 * sizeof(double)) != 0;
            // Matched by rotation (the order may differ when the roots differ).
            int best = 0;
            for (int m = 1; m < nb; ++m)
                if ((b[m].R - a[k].R).norm() < (b[best].R - a[k].R).norm()) best = m;
            c.max_rt = std::max({c.max_rt, (b[best].R - a[k].R).cwiseAbs().maxCoeff(),
                                 (b[best].t - a[k].t).cwiseAbs().maxCoeff() / (1 + a[k].t.norm())});
            c.max_q = std::max(c.max_q, (b[best].q - a[k].q).cwiseAbs().maxCoeff());
        }
        c.bits_differ += bits;
        c.rt_bits_differ += rt_bits;
    }
    c.failures_default = acc_default.report().failures;
    c.failures_option = acc_option.report().failures;
    return c;
}

}  // namespace

TEST(P3POptionsEach, PlanesEigenGivesTheSamePosesThroughOtherArithmetic) {
    P3POptions o;
    o.planes = PlaneMethod::eigen;
    const OptionComparison c = compare_with_defaults(o, Dataset::generic);
    EXPECT_EQ(c.count_differs, 0);
    EXPECT_LE(c.max_rt, 1e-8);                 // must not change: the same poses
    EXPECT_GT(c.bits_differ, c.samples / 10);  // must change: computed another way (measured 91 %)
}

TEST(P3POptionsEach, CubicNewtonGivesTheSamePosesThroughOtherArithmetic) {
    P3POptions o;
    o.cubic = CubicRootMethod::newton;
    const OptionComparison c = compare_with_defaults(o, Dataset::generic);
    EXPECT_EQ(c.count_differs, 0);
    EXPECT_LE(c.max_rt, 1e-8);
    EXPECT_GT(c.bits_differ, c.samples / 100);  // measured 13 %: only the root's last bits move
}

TEST(P3POptionsEach, QuaternionFromCorrespondencesChangesOnlyQ) {
    P3POptions o;
    o.quaternion = QuaternionMethod::from_correspondences;
    const OptionComparison c = compare_with_defaults(o, Dataset::generic);
    EXPECT_EQ(c.count_differs, 0);
    EXPECT_EQ(c.rt_bits_differ, 0);  // must not change: R and t bit for bit
    EXPECT_LE(c.max_q, 1e-12);
    EXPECT_GT(c.bits_differ, c.samples / 2);  // must change: q's last bits (measured ~100 %)
}

TEST(P3POptionsEach, RefineIterationsZeroLosesAccuracyAndMoreThanNeededChangeNothing) {
    P3POptions none;
    none.refine_iterations = 0;
    const OptionComparison c0 = compare_with_defaults(none, Dataset::near_degenerate);
    // Must change: without Newton (and so without the slow path) the roots keep their
    // closed-form error: measured 564 failures in 20,000 near-degenerate samples against 3.
    EXPECT_GT(c0.failures_option, 10 * (c0.failures_default + 1))
        << c0.failures_option << " vs " << c0.failures_default;
    EXPECT_GT(c0.rt_bits_differ, c0.samples / 2);
    P3POptions one;
    one.refine_iterations = 1;
    EXPECT_GT(compare_with_defaults(one, Dataset::narrow).rt_bits_differ, 0);  // measured 208 of 20,000
    // Must not change: the steps stop once converged, so a larger budget gives the default's
    // bits (generic and narrow samples converge within 3 steps, near-degenerate within 4).
    for (int k : {10, 50}) {
        P3POptions more;
        more.refine_iterations = k;
        for (Dataset d : {Dataset::generic, Dataset::narrow, Dataset::near_degenerate}) {
            const OptionComparison c = compare_with_defaults(more, d);
            EXPECT_EQ(c.count_differs, 0) << k << " " << to_string(d);
            EXPECT_EQ(c.bits_differ, 0) << k << " " << to_string(d);
        }
    }
}
