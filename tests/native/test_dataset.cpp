// The data generator follows its protocols, is deterministic, and the file format round-trips.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/p3p.hpp"

using namespace lambdatwist;
using Eigen::Vector3d;

namespace {

const Dataset kAll[] = {Dataset::generic, Dataset::narrow, Dataset::near_degenerate, Dataset::wide_depth,
                        Dataset::extreme_depth};

std::string temp_path(const char* name) { return ::testing::TempDir() + name; }

// Camera coordinates of point i: c = R x + t (y_i is its direction).
Vector3d camera_point(const Sample& s, int i) { return s.R * s.x[i] + s.t; }

}  // namespace

TEST(Dataset, NamesRoundTrip) {
    for (Dataset d : kAll) {
        Dataset parsed;
        ASSERT_TRUE(parse_dataset(to_string(d), &parsed));
        EXPECT_EQ(parsed, d);
    }
    Dataset parsed;
    EXPECT_FALSE(parse_dataset("nope", &parsed));
}

TEST(Dataset, SamesSeedSameBytesAndPrefixStable) {
    for (Dataset d : kAll) {
        const auto a = generate_samples(d, 1000, 42), b = generate_samples(d, 1000, 42);
        const auto prefix = generate_samples(d, 10, 42);
        const auto other = generate_samples(d, 1000, 43);
        std::vector<unsigned char> ba(1000 * kSampleBytes), bb(1000 * kSampleBytes), bo(1000 * kSampleBytes),
            bp(10 * kSampleBytes);
        samples_to_bytes(a.data(), 1000, ba.data());
        samples_to_bytes(b.data(), 1000, bb.data());
        samples_to_bytes(other.data(), 1000, bo.data());
        samples_to_bytes(prefix.data(), 10, bp.data());
        EXPECT_EQ(ba, bb);
        EXPECT_NE(ba, bo);
        EXPECT_EQ(0, std::memcmp(ba.data(), bp.data(), bp.size()));
    }
}

TEST(Dataset, EverySampleIsAnExactConsistentP3PProblem) {
    for (Dataset d : kAll) {
        SCOPED_TRACE(to_string(d));
        SampleGenerator gen(d, 7);
        for (int k = 0; k < 20000; ++k) {
            const Sample s = gen.next();
            EXPECT_LE((s.R.transpose() * s.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 4e-15);
            EXPECT_NEAR(s.R.determinant(), 1, 4e-15);
            for (int i = 0; i < 3; ++i) {
                EXPECT_NEAR(s.y[i].norm(), 1, 1e-15);
                const Vector3d c = camera_point(s, i);
                EXPECT_GT(c(2), 0);
                EXPECT_LE((c.normalized() - s.y[i]).norm(), 1e-13);
            }
            EXPECT_EQ(check_p3p_input(s.y, s.x), P3PStatus::ok);
            if (HasFailure()) return;
        }
    }
}

// Depths and image coordinates follow each protocol (Sect. 4.1 and the variants).
TEST(Dataset, ProtocolRanges) {
    struct Range {
        Dataset d;
        double zmin, zmax;
    };
    for (const Range& r :
         {Range{Dataset::generic, 0.1, 10}, Range{Dataset::narrow, 1, 50}, Range{Dataset::wide_depth, 0.1, 100}}) {
        SCOPED_TRACE(to_string(r.d));
        SampleGenerator gen(r.d, 3);
        double zlo = 1e300, zhi = 0, umax = 0, spread = 0, tsum2 = 0;
        const int n = 20000;
        for (int k = 0; k < n; ++k) {
            const Sample s = gen.next();
            double u[3], v[3];
            for (int i = 0; i < 3; ++i) {
                const Vector3d c = camera_point(s, i);
                zlo = std::min(zlo, c(2)), zhi = std::max(zhi, c(2));
                u[i] = c(0) / c(2), v[i] = c(1) / c(2);
                umax = std::max({umax, std::fabs(u[i]), std::fabs(v[i])});
            }
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) spread = std::max({spread, std::fabs(u[i] - u[j]), std::fabs(v[i] - v[j])});
            tsum2 += s.t.squaredNorm();
        }
        EXPECT_GE(zlo, r.zmin * (1 - 1e-12));
        EXPECT_LE(zhi, r.zmax * (1 + 1e-12));
        EXPECT_LT(zlo, r.zmin + 0.01 * (r.zmax - r.zmin));  // the range is covered
        EXPECT_GT(zhi, r.zmax - 0.01 * (r.zmax - r.zmin));
        EXPECT_NEAR(tsum2 / n, 3.0, 0.1);  // t ~ N(0, I)
        if (r.d == Dataset::narrow) {
            EXPECT_LE(umax, 1 + 0.5 * std::tan(M_PI / 90) + 1e-12);
            EXPECT_LE(spread, std::tan(M_PI / 90) * (1 + 1e-9));  // window of side tan 2 deg
            EXPECT_GT(spread, 0.99 * std::tan(M_PI / 90));
        } else {
            EXPECT_LE(umax, 1 + 1e-12);
            EXPECT_GT(umax, 0.999);
        }
    }
}

TEST(Dataset, NearDegenerateThirdPointIsExactlyOffTheLine) {
    SampleGenerator gen(Dataset::near_degenerate, 5);
    double amin = 1e300, amax = -1e300;
    for (int k = 0; k < 20000; ++k) {
        const Sample s = gen.next();
        const Vector3d d = s.x[1] - s.x[0];
        const Vector3d w = s.x[2] - s.x[0];
        const double along = w.dot(d) / d.squaredNorm();
        const double off = (w - along * d).norm() / d.norm();
        EXPECT_NEAR(off, 1e-3, 1e-9);
        amin = std::min(amin, along), amax = std::max(amax, along);
    }
    EXPECT_GE(amin, -0.5 - 1e-9);
    EXPECT_LE(amax, 1.5 + 1e-9);
    EXPECT_LT(amin, -0.49);
    EXPECT_GT(amax, 1.49);
}

TEST(Dataset, RotationsAreUniform) {
    // For uniform rotations, E[R] = 0 and E[R_ij^2] = 1/3.
    SampleGenerator gen(Dataset::generic, 99);
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero(), sum2 = Eigen::Matrix3d::Zero();
    const int n = 50000;
    for (int k = 0; k < n; ++k) {
        const Sample s = gen.next();
        sum += s.R;
        sum2 += s.R.cwiseProduct(s.R);
    }
    EXPECT_LE((sum / n).cwiseAbs().maxCoeff(), 0.02);
    EXPECT_LE((sum2 / n - Eigen::Matrix3d::Constant(1.0 / 3)).cwiseAbs().maxCoeff(), 0.02);
}

TEST(DatasetFile, RoundTripsAndIsLittleEndianFloat64InTheDocumentedOrder) {
    const auto samples = generate_samples(Dataset::narrow, 1234, 1);
    const std::string path = temp_path("lt_roundtrip.bin");
    std::string error;
    ASSERT_TRUE(write_dataset_file(path, samples, &error)) << error;
    std::vector<Sample> back;
    ASSERT_TRUE(read_dataset_file(path, &back, &error)) << error;
    ASSERT_EQ(back.size(), samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
        double a[kSampleDoubles], b[kSampleDoubles];
        encode_sample(samples[k], a);
        encode_sample(back[k], b);
        EXPECT_EQ(0, std::memcmp(a, b, sizeof a));
    }
    // Byte layout: value 0 is y1.x, 9 is x1.x, 18 is R(0,0), 19 is R(0,1), 29 is t.z.
    std::ifstream f(path, std::ios::binary);
    unsigned char bytes[kSampleBytes];
    f.read(reinterpret_cast<char*>(bytes), kSampleBytes);
    auto value = [&](int idx) {
        std::uint64_t bits = 0;
        for (int b = 0; b < 8; ++b) bits |= static_cast<std::uint64_t>(bytes[8 * idx + b]) << (8 * b);
        double v;
        std::memcpy(&v, &bits, 8);
        return v;
    };
    EXPECT_EQ(value(0), samples[0].y[0](0));
    EXPECT_EQ(value(5), samples[0].y[1](2));
    EXPECT_EQ(value(9), samples[0].x[0](0));
    EXPECT_EQ(value(18), samples[0].R(0, 0));
    EXPECT_EQ(value(19), samples[0].R(0, 1));
    EXPECT_EQ(value(21), samples[0].R(1, 0));
    EXPECT_EQ(value(29), samples[0].t(2));
    std::remove(path.c_str());
}

TEST(DatasetFile, RejectsTruncatedAndMissingFiles) {
    const std::string path = temp_path("lt_truncated.bin");
    {
        std::ofstream f(path, std::ios::binary);
        const char junk[250] = {};
        f.write(junk, sizeof junk);
    }
    std::vector<Sample> out;
    std::string error;
    EXPECT_FALSE(read_dataset_file(path, &out, &error));
    EXPECT_NE(error.find("not a multiple of 240"), std::string::npos) << error;
    EXPECT_FALSE(read_dataset_file(temp_path("lt_does_not_exist.bin"), &out, &error));
    std::remove(path.c_str());
    // An empty file is a valid, empty data set.
    { std::ofstream f(path, std::ios::binary); }
    EXPECT_TRUE(read_dataset_file(path, &out, &error));
    EXPECT_TRUE(out.empty());
    std::remove(path.c_str());
}

// extreme-depth: in every triple two points at depth [0.05, 1] and one 1e4 to 3e4 times as deep
// as the deeper of them, image coordinates within +-1.5, the far point at each index.
TEST(Dataset, ExtremeDepthProtocol) {
    SampleGenerator gen(Dataset::extreme_depth, 3);
    int far_at[3] = {0, 0, 0};
    double umax = 0;
    for (int k = 0; k < 20000; ++k) {
        const Sample s = gen.next();
        double z[3];
        for (int i = 0; i < 3; ++i) {
            const Vector3d c = camera_point(s, i);
            z[i] = c(2);
            umax = std::max({umax, std::fabs(c(0) / c(2)), std::fabs(c(1) / c(2))});
        }
        const int far = static_cast<int>(std::max_element(z, z + 3) - z);
        ++far_at[far];
        double deeper = 0;
        for (int i = 0; i < 3; ++i) {
            if (i == far) continue;
            EXPECT_GE(z[i], 0.05 * (1 - 1e-9));
            EXPECT_LE(z[i], 1.0 * (1 + 1e-9));
            deeper = std::max(deeper, z[i]);
        }
        EXPECT_GE(z[far] / deeper, 1e4 * (1 - 1e-9));
        EXPECT_LE(z[far] / deeper, 3e4 * (1 + 1e-9));
        if (HasFailure()) return;
    }
    EXPECT_LE(umax, 1.5 * (1 + 1e-9));
    EXPECT_GT(umax, 1.45);
    for (int i = 0; i < 3; ++i) EXPECT_GT(far_at[i], 6000) << i;
}
