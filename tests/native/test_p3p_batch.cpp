// The two-lane batch solver against the scalar one: same counts, statuses and poses, bit for
// bit, on every dataset and on every kind of bad input mixed into a batch.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/p3p.hpp"

using namespace lambdatwist;

namespace {

struct Flat {
    std::vector<double> y, x;
    int n() const { return static_cast<int>(y.size() / 9); }
    void add(const Eigen::Vector3d yy[3], const Eigen::Vector3d xx[3]) {
        for (int i = 0; i < 3; ++i)
            for (int c = 0; c < 3; ++c) y.push_back(yy[i](c)), x.push_back(xx[i](c));
    }
};

struct Result {
    std::vector<double> poses;
    std::vector<std::uint8_t> counts, statuses;
    int total = 0;
};

Result run(const Flat& f, bool batch) {
    Result r;
    const int n = f.n();
    r.poses.assign(4 * kPoseDoubles * n, 0.0);
    r.counts.assign(n, 99);
    r.statuses.assign(n, 99);
    r.total = (batch ? p3p_batch : p3p_batch_scalar)(f.y.data(), f.x.data(), n, r.poses.data(), r.counts.data(),
                                                     r.statuses.data());
    return r;
}

// Number of problems whose output differs in any bit.
int mismatches(const Flat& f) {
    const Result a = run(f, true), b = run(f, false);
    EXPECT_EQ(a.total, b.total);
    int bad = 0;
    for (int i = 0; i < f.n(); ++i) {
        const bool same = a.counts[i] == b.counts[i] && a.statuses[i] == b.statuses[i] &&
                          std::memcmp(&a.poses[4 * kPoseDoubles * i], &b.poses[4 * kPoseDoubles * i],
                                      sizeof(double) * kPoseDoubles * b.counts[i]) == 0;
        bad += !same;
    }
    return bad;
}

}  // namespace

class BatchEqualsScalar : public ::testing::TestWithParam<Dataset> {};

TEST_P(BatchEqualsScalar, BitForBitOn100kSamples) {
    Flat f;
    for (const Sample& s : generate_samples(GetParam(), 100001, 7)) f.add(s.y, s.x);  // odd: a scalar tail
    EXPECT_EQ(mismatches(f), 0);
}

INSTANTIATE_TEST_SUITE_P(Datasets, BatchEqualsScalar,
                         ::testing::Values(Dataset::generic, Dataset::narrow, Dataset::near_degenerate,
                                           Dataset::wide_depth, Dataset::extreme_depth, Dataset::narrow_far),
                         [](const auto& info) {
                             std::string s = to_string(info.param);
                             for (char& c : s)
                                 if (c == '-') c = '_';
                             return s;
                         });

// Every kind of bad problem in every lane position: each variant once in each slot of a group
// of four good ones, then the same batch shifted by 0 to 3 good problems in front, so that each
// bad problem meets every lane of the two-lane (SSE2, wasm) and the four-lane (AVX2) loop,
// with every neighbour arrangement; and whole groups of bad problems, and a ragged tail.
TEST(BatchSolver, BadInputInEveryLane) {
    const auto samples = generate_samples(Dataset::generic, 64, 3);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    constexpr int kVariants = 10, kGroup = 4;
    auto spoil = [&](Sample& s, int variant) {
        switch (variant) {
            case 0: s.y[1](2) = nan; break;
            case 1: s.x[2](0) = inf; break;
            case 2: s.y[0].setZero(); break;
            case 3: s.y[2] = s.y[0]; break;
            case 4: s.x[1] = s.x[0]; break;
            case 5: s.x[2] = 0.25 * s.x[0] + 0.75 * s.x[1]; break;
            case 6: s.y[0] *= 1e-200; break;  // rescaled bearing
            case 7:
                for (auto& x : s.x) x *= 1e160;
                break;  // rescaled points
            case 8:
                for (auto& x : s.x) x = x * 1e-6 + Eigen::Vector3d(1e4, 0, 0);
                break;
            case 9: s.y[1] = -s.y[1]; break;  // no valid pose, likely
        }
    };
    int k = 0;
    auto next = [&] { return samples[k++ % samples.size()]; };
    for (int offset = 0; offset < kGroup; ++offset) {
        SCOPED_TRACE("offset " + std::to_string(offset));
        Flat f;
        std::vector<std::pair<int, int>> bad_at;  // problem index and variant of each bad problem
        for (int g = 0; g < offset; ++g) {
            const Sample s = next();
            f.add(s.y, s.x);
        }
        for (int variant = 0; variant < kVariants; ++variant)
            for (int slot = 0; slot < kGroup; ++slot)
                for (int p = 0; p < kGroup; ++p) {
                    Sample s = next();
                    if (p == slot) spoil(s, variant), bad_at.push_back({f.n(), variant});
                    f.add(s.y, s.x);
                }
        for (int variant = 0; variant < kVariants; ++variant)  // a whole group bad, mixed kinds
            for (int p = 0; p < kGroup; ++p) {
                Sample s = next();
                spoil(s, (variant + p) % kVariants);
                bad_at.push_back({f.n(), (variant + p) % kVariants});
                f.add(s.y, s.x);
            }
        for (int variant = 0; variant < 3; ++variant) {  // a ragged tail: the scalar remainder
            Sample s = next();
            spoil(s, variant);
            bad_at.push_back({f.n(), variant});
            f.add(s.y, s.x);
        }
        EXPECT_EQ(mismatches(f), 0);
        const Result r = run(f, true);
        int lanes_hit[kGroup] = {0, 0, 0, 0};
        for (const auto& [i, variant] : bad_at) {
            ++lanes_hit[i % kGroup];
            // Variants 0-5 are rejected input (no pose); 6-8 rescaled but valid; 9 may have one.
            if (variant <= 5) EXPECT_NE(r.statuses[i], static_cast<std::uint8_t>(P3PStatus::ok)) << i;
            if (variant <= 5) EXPECT_EQ(r.counts[i], 0) << i;
        }
        for (int lane = 0; lane < kGroup; ++lane) EXPECT_GE(lanes_hit[lane], kVariants) << "lane " << lane;
        for (int i = 0; i < f.n(); ++i)
            for (int j = 0; j < kPoseDoubles * r.counts[i]; ++j)
                EXPECT_TRUE(std::isfinite(r.poses[4 * kPoseDoubles * i + j]));
    }
}

// The ISA that p3p_batch runs on: AVX2 where the CPU has it, SSE2 when LAMBDATWIST_FORCE_SSE2=1
// (ctest runs this file's batch tests a second time with it: see tests/native/CMakeLists.txt).
TEST(BatchSolver, IsaFollowsTheCpuAndLAMBDATWIST_FORCE_SSE2) {
    const std::string isa = p3p_batch_isa();
    std::cout << "p3p_batch_isa: " << isa << std::endl;
#if defined(__x86_64__) && !defined(LAMBDATWIST_NO_AVX2) && !defined(__AVX2__)
    const char* force = std::getenv("LAMBDATWIST_FORCE_SSE2");
    if (force && std::string(force) == "1")
        EXPECT_EQ(isa, "sse2");
    else
        EXPECT_EQ(isa, __builtin_cpu_supports("avx2") ? "avx2" : "sse2");
#else
    EXPECT_NE(isa, "");
#endif
}

TEST(BatchSolver, EmptyAndSingle) {
    EXPECT_EQ(p3p_batch(nullptr, nullptr, 0, nullptr, nullptr), 0);
    Flat f;
    const Sample s = generate_samples(Dataset::generic, 1, 5)[0];
    f.add(s.y, s.x);
    EXPECT_EQ(mismatches(f), 0);
}

#include "math/lanes.hpp"

// The lanes' cube root is portable_cbrt(x, 1) bit for bit: every exponent, both ends of the
// normal range, and the lane-by-lane fallback (subnormal, zero, infinite, negative).
TEST(BatchSolver, LaneCubeRootIsTheScalarOne) {
    using namespace lambdatwist::detail;
    std::uint64_t state = 88172645463325252ull;
    auto next = [&] {
        state ^= state << 13, state ^= state >> 7, state ^= state << 17;
        return state;
    };
    int checked = 0;
    for (int e = -1074; e <= 1023; ++e)
        for (int k = 0; k < 8; ++k) {
            const double m = 1 + static_cast<double>(next() >> 12) * 0x1p-52;
            const double a = std::ldexp(m, e), b = std::ldexp(2 - m / 2, e < 1023 ? e : 1022);
            const F2 r = rough_cbrt(F2{a, b});
            const double pa = portable_cbrt(a, 1), pb = portable_cbrt(b, 1);
            const double ra = r[0], rb = r[1];
            EXPECT_EQ(std::memcmp(&ra, &pa, 8), 0) << a;
            EXPECT_EQ(std::memcmp(&rb, &pb, 8), 0) << b;
            checked += 2;
        }
    for (double special : {0.0, -0.0, 1e-310, -8.0, std::numeric_limits<double>::infinity()}) {
        const F2 r = rough_cbrt(F2{special, 27.0});
        const double p = portable_cbrt(special, 1), r0 = r[0];
        EXPECT_EQ(std::memcmp(&r0, &p, 8), 0) << special;
    }
    EXPECT_GT(checked, 30000);
}

#include "p3p/p3p_steps.hpp"

namespace {
// A view of three points from the origin (R = I, t = 0) with a mirror symmetry that makes one
// end coefficient of the cubic exactly zero: c3 (= a13 (a23 s13 - a13 s23)) when a13 = a23 and
// b13 = b23, c0 (= a12 (a23 s12 - a12 s23)) when a12 = a23 and b12 = b23, with a12 the shortest
// edge (the pencil's labelling, p3p.cpp). x -> -x mirrors the pairs exactly in floating point.
// `shift` moves the camera along the mirror plane (y axis), so each copy is another problem.
void mirrored_view(bool c3_zero, double shift, Eigen::Vector3d y[3], Eigen::Vector3d x[3]) {
    if (c3_zero) {
        x[0] = {-1, shift, 5}, x[1] = {1, shift, 5}, x[2] = {0, 3 + shift, 6};
    } else {
        x[0] = {-1, shift, 5}, x[1] = {0, 1 + shift, 6}, x[2] = {1, shift, 5};
    }
    for (int i = 0; i < 3; ++i) y[i] = x[i].normalized();
}
}  // namespace

// The cubic's exactly vanishing end coefficients (p3p.cpp's c3 == 0 and c0 == 0 branches), which
// the lanes handle as selects: in every lane position, among generic problems, the scalar
// solver's poses bit for bit, and the true pose among them.
TEST(BatchSolver, ExactlyVanishingCubicCoefficientInEveryLane) {
    using namespace lambdatwist::detail;
    const auto samples = generate_samples(Dataset::generic, 64, 9);
    for (const bool c3_zero : {true, false}) {
        SCOPED_TRACE(c3_zero ? "c3 = 0" : "c0 = 0");
        Eigen::Vector3d y[3], x[3];
        for (double shift : {0.0, 0.25, -0.5}) {
            mirrored_view(c3_zero, shift, y, x);
            // The construction does what it says: the coefficient is exactly zero.
            double a[3] = {(x[0] - x[1]).squaredNorm(), (x[0] - x[2]).squaredNorm(), (x[1] - x[2]).squaredNorm()};
            double b[3] = {y[0].dot(y[1]), y[0].dot(y[2]), y[1].dot(y[2])};
            ASSERT_LT(a[0], std::min(a[1], a[2]) + (c3_zero ? 0 : 1e-12));  // a12 the (first) shortest
            double c[4];
            cubic_coefficients(a, b, c);
            EXPECT_EQ(c[c3_zero ? 3 : 0], 0.0);
            EXPECT_NE(c[c3_zero ? 0 : 3], 0.0);
        }
        for (int slot = 0; slot < 4; ++slot) {
            Flat f;
            for (int p = 0; p < 8; ++p) {
                if (p % 4 == slot) {
                    mirrored_view(c3_zero, 0.125 * p, y, x);
                    f.add(y, x);
                } else {
                    f.add(samples[p + 8 * slot].y, samples[p + 8 * slot].x);
                }
            }
            EXPECT_EQ(mismatches(f), 0) << "slot " << slot;
            const Result r = run(f, true);
            for (int p = slot; p < 8; p += 4) {
                ASSERT_EQ(r.statuses[p], static_cast<std::uint8_t>(P3PStatus::ok)) << p;
                double best = 1e300;  // the true pose is R = I, t = 0
                for (int k = 0; k < r.counts[p]; ++k) {
                    const double* pose = &r.poses[(4 * p + k) * kPoseDoubles];
                    double d = 0;
                    for (int j = 0; j < 12; ++j) d += std::fabs(pose[j] - (j < 9 && j % 4 == 0 ? 1.0 : 0.0));
                    best = std::min(best, d);
                }
                EXPECT_LT(best, 1e-9) << p;
            }
        }
    }
}
