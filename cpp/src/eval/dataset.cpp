#include "lambdatwist/eval/dataset.hpp"

#include <cmath>
#include <cstring>

#include "lambdatwist/p3p.hpp"
#include "math/portable_math.hpp"
#include "math/vec3.hpp"

namespace lambdatwist {

namespace {

using detail::Mat3;
using detail::Vec3;
using V3 = Vec3;  // explicit scalar arithmetic (vec3.hpp): every platform rounds identically

Mat3 rotation_of_unit_quaternion(double w, double x, double y, double z) {
    return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
             {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
             {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

// Writes a drawn sample (points, bearings, the pose) into s; false for an exactly degenerate
// configuration by the solver's own definition, which the generator then draws again.
bool store(const V3 x[3], const V3 y[3], const Mat3& R, const V3& t, Sample& s) {
    for (int i = 0; i < 3; ++i) {
        s.x[i] = detail::to_eigen(x[i]);
        s.y[i] = detail::to_eigen(y[i]);
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) s.R(r, c) = R(r, c);
    s.t = detail::to_eigen(t);
    return check_p3p_input(s.y, s.x) == P3PStatus::ok;
}

// A sample's pose: a uniform rotation, a normalised isotropic 4D Gaussian (Muller), as in the
// paper's Sect. 4.1, then t a standard normal 3-vector. False (drawn again) where the Gaussian
// is too short to normalise.
bool draw_pose(SampleGenerator& rng, Mat3* R, V3* t) {
    double q[4];
    for (double& c : q) c = rng.normal();
    const double qn2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    if (!(qn2 > 1e-20)) return false;
    const double inv = 1.0 / std::sqrt(qn2);
    *R = rotation_of_unit_quaternion(q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv);
    for (double& c : t->v) c = rng.normal();
    return true;
}

// Moves the third point off the line through the first two: x[2] = x[0] + alpha (x[1] - x[0]),
// alpha uniform in [-0.5, 1.5), plus offset(perp, |perp|^2, |x[1] - x[0]|), perp a Gaussian
// direction's part normal to the line (each dataset scales it with its own rounding); y[2] its
// bearing. False where perp vanishes or the point is behind the camera (the sample is drawn
// again).
template <class Offset>
bool third_point_off_line(SampleGenerator& rng, V3 x[3], V3 y[3], const Mat3& R, const V3& t, Offset offset) {
    const V3 d = x[1] - x[0];
    const double len = std::sqrt(detail::norm2(d));
    const V3 dir = d * (1.0 / len);
    const double alpha = rng.uniform(-0.5, 1.5);
    V3 g;
    for (double& c : g.v) c = rng.normal();
    const V3 perp = g - dir * detail::dot(g, dir);
    const double pn2 = detail::norm2(perp);
    if (!(pn2 > 1e-20)) return false;
    x[2] = (x[0] + d * alpha) + offset(perp, pn2, len);
    const V3 cam = R * x[2] + t;
    if (!(cam.v[2] > 0)) return false;  // behind the camera
    y[2] = detail::normalized(cam);
    return true;
}

// tan(2 degrees): the side of the narrow dataset's image window.
constexpr double kTan2Deg = 0.034920769491747730;

}  // namespace

const char* to_string(Dataset dataset) {
    switch (dataset) {
        case Dataset::generic: return "generic";
        case Dataset::narrow: return "narrow";
        case Dataset::near_degenerate: return "near-degenerate";
        case Dataset::wide_depth: return "wide-depth";
        case Dataset::extreme_depth: return "extreme-depth";
        case Dataset::narrow_far: return "narrow-far";
    }
    return "unknown";
}

const char* dataset_names() { return "generic, narrow, near-degenerate, wide-depth, extreme-depth, narrow-far"; }

bool parse_dataset(const std::string& name, Dataset* dataset) {
    for (int k = 0; k < kDatasetCount; ++k) {
        const Dataset d = static_cast<Dataset>(k);
        if (name == to_string(d)) {
            *dataset = d;
            return true;
        }
    }
    return false;
}

SampleGenerator::SampleGenerator(Dataset dataset, std::uint64_t seed)
    : dataset_(dataset), family_draw_(dataset == Dataset::narrow_far), family_(kNarrowFar), rng_(seed) {}

SampleGenerator::SampleGenerator(const SceneFamily& family, std::uint64_t seed)
    : dataset_(Dataset::generic), family_draw_(true), family_(family), rng_(seed) {}

double SampleGenerator::uniform(double lo, double hi) { return rng_.uniform(lo, hi); }

double SampleGenerator::normal() {  // Marsaglia's polar method
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    double u, v, s;
    do {
        u = uniform(-1, 1);
        v = uniform(-1, 1);
        s = u * u + v * v;
    } while (s >= 1 || s == 0);
    const double f = std::sqrt(-2 * detail::portable_log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
}

bool SampleGenerator::draw(Sample& s) {
    if (family_draw_) return draw_family(s);
    Mat3 R;
    V3 t;
    if (!draw_pose(*this, &R, &t)) return false;

    const bool narrow = dataset_ == Dataset::narrow;
    const double zmin = narrow ? 1.0 : 0.1;
    const double zmax = narrow ? 50.0 : (dataset_ == Dataset::wide_depth ? 100.0 : 10.0);
    double cu = 0, cv = 0;
    if (narrow) {
        cu = uniform(-1, 1);
        cv = uniform(-1, 1);
    }
    V3 x[3], y[3];
    // extreme-depth: two points near the camera and one 1e4 to 3e4 times as deep as the deeper of
    // them (a marker at arm's length and a landmark kilometres away in one minimal sample), in a
    // +-56 degree field of view; the far point's index is drawn too.
    double z_extreme[3] = {0, 0, 0};
    if (dataset_ == Dataset::extreme_depth) {
        const int far = static_cast<int>(detail::min2(uniform(0, 3), 2.0));
        double deeper = 0;
        for (int i = 0; i < 3; ++i)
            if (i != far) deeper = detail::max2(deeper, z_extreme[i] = uniform(0.05, 1.0));
        z_extreme[far] = deeper * uniform(1e4, 3e4);
    }
    for (int i = 0; i < 3; ++i) {
        double u, v;
        if (dataset_ == Dataset::extreme_depth) {
            u = uniform(-1.5, 1.5);
            v = uniform(-1.5, 1.5);
        } else if (narrow) {
            u = cu + uniform(-0.5 * kTan2Deg, 0.5 * kTan2Deg);
            v = cv + uniform(-0.5 * kTan2Deg, 0.5 * kTan2Deg);
        } else {
            u = uniform(-1, 1);
            v = uniform(-1, 1);
        }
        const double z = dataset_ == Dataset::extreme_depth ? z_extreme[i] : uniform(zmin, zmax);
        const V3 yh = {{u, v, 1.0}};
        x[i] = detail::mul_transposed(R, yh * z - t);  // x = R^T (z (u, v, 1) - t)
        y[i] = detail::normalized(yh);
    }

    // x3 = x1 + alpha (x2 - x1) + 1e-3 |x2 - x1| p, p a random unit vector normal to the line.
    const auto near_line = [](const V3& perp, double pn2, double len) {
        return (perp * (1.0 / std::sqrt(pn2))) * (1e-3 * len);
    };
    if (dataset_ == Dataset::near_degenerate && !third_point_off_line(*this, x, y, R, t, near_line)) return false;

    return store(x, y, R, t, s);
}

bool SampleGenerator::draw_family(Sample& s) {
    const SceneFamily& f = family_;
    Mat3 R;
    V3 t;
    if (!draw_pose(*this, &R, &t)) return false;
    const double half = f.window * f.fov, reach = f.fov - half;
    const double cu = uniform(-reach, reach), cv = uniform(-reach, reach);
    const int far = f.far_ratio > 1 ? static_cast<int>(detail::min2(uniform(0, 3), 2.0)) : -1;
    V3 x[3], y[3];
    for (int i = 0; i < 3; ++i) {
        const double u = cu + uniform(-half, half), v = cv + uniform(-half, half);
        double z = uniform(f.z_near, f.z_near * f.depth_ratio);
        if (i == far) z *= f.far_ratio;
        const V3 yh = {{u, v, 1.0}};
        x[i] = detail::mul_transposed(R, yh * z - t);
        y[i] = detail::normalized(yh);
    }
    // As near-degenerate, at line_offset.
    const auto off_line = [&f](const V3& perp, double pn2, double len) {
        return perp * (f.line_offset * len / std::sqrt(pn2));
    };
    if (f.line_offset < 1 && !third_point_off_line(*this, x, y, R, t, off_line)) return false;
    return store(x, y, R, t, s);
}

Sample SampleGenerator::next() {
    Sample s;
    while (!draw(s)) {}
    return s;
}

FourthPointGenerator::FourthPointGenerator(Dataset dataset, std::uint64_t seed)
    : dataset_(dataset), rng_(dataset, seed ^ 0x4f55525448505431ull) {}

void FourthPointGenerator::next(const Sample& s, Eigen::Vector3d* y4, Eigen::Vector3d* x4) {
    double u, v, z;
    if (dataset_ == Dataset::narrow) {
        double cu = 0, cv = 0;
        for (int i = 0; i < 3; ++i) {
            cu += s.y[i](0) / s.y[i](2);
            cv += s.y[i](1) / s.y[i](2);
        }
        u = cu / 3 + rng_.uniform(-0.5 * kTan2Deg, 0.5 * kTan2Deg);
        v = cv / 3 + rng_.uniform(-0.5 * kTan2Deg, 0.5 * kTan2Deg);
        z = rng_.uniform(1.0, 50.0);
    } else if (dataset_ == Dataset::narrow_far) {  // a fourth point of the near window
        double cu = 0, cv = 0;
        for (int i = 0; i < 3; ++i) {
            cu += s.y[i](0) / s.y[i](2);
            cv += s.y[i](1) / s.y[i](2);
        }
        const double half = kNarrowFar.window * kNarrowFar.fov;
        u = cu / 3 + rng_.uniform(-half, half);
        v = cv / 3 + rng_.uniform(-half, half);
        z = rng_.uniform(kNarrowFar.z_near, kNarrowFar.z_near * kNarrowFar.depth_ratio);
    } else if (dataset_ == Dataset::extreme_depth) {  // a fourth near point (the marker's)
        u = rng_.uniform(-1.5, 1.5);
        v = rng_.uniform(-1.5, 1.5);
        z = rng_.uniform(0.05, 1.0);
    } else {
        u = rng_.uniform(-1, 1);
        v = rng_.uniform(-1, 1);
        z = rng_.uniform(0.1, dataset_ == Dataset::wide_depth ? 100.0 : 10.0);
    }
    Mat3 R;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = s.R(r, c);
    const V3 yh = {{u, v, 1.0}};
    *x4 = detail::to_eigen(detail::mul_transposed(R, yh * z - detail::vec3(s.t)));
    *y4 = detail::to_eigen(detail::normalized(yh));
}

std::vector<Sample> generate_samples(Dataset dataset, std::size_t n, std::uint64_t seed) {
    SampleGenerator gen(dataset, seed);
    std::vector<Sample> samples(n);
    for (auto& s : samples) s = gen.next();
    return samples;
}

void encode_sample(const Sample& s, double out[kSampleDoubles]) {
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            out[3 * i + k] = s.y[i](k);
            out[9 + 3 * i + k] = s.x[i](k);
            out[18 + 3 * i + k] = s.R(i, k);
        }
    for (int k = 0; k < 3; ++k) out[27 + k] = s.t(k);
}

Sample decode_sample(const double in[kSampleDoubles]) {
    Sample s;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            s.y[i](k) = in[3 * i + k];
            s.x[i](k) = in[9 + 3 * i + k];
            s.R(i, k) = in[18 + 3 * i + k];
        }
    for (int k = 0; k < 3; ++k) s.t(k) = in[27 + k];
    return s;
}

void samples_to_bytes(const Sample* samples, std::size_t n, unsigned char* out) {
    double values[kSampleDoubles];
    for (std::size_t i = 0; i < n; ++i) {
        encode_sample(samples[i], values);
        for (int k = 0; k < kSampleDoubles; ++k) {
            std::uint64_t bits;
            std::memcpy(&bits, &values[k], 8);
            for (int b = 0; b < 8; ++b) *out++ = static_cast<unsigned char>(bits >> (8 * b));
        }
    }
}

void bytes_to_samples(const unsigned char* in, std::size_t n, Sample* out) {
    double values[kSampleDoubles];
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < kSampleDoubles; ++k) {
            std::uint64_t bits = 0;
            for (int b = 0; b < 8; ++b) bits |= static_cast<std::uint64_t>(*in++) << (8 * b);
            std::memcpy(&values[k], &bits, 8);
        }
        out[i] = decode_sample(values);
    }
}

}  // namespace lambdatwist
