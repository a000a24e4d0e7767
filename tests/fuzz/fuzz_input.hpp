// Shared by the libFuzzer harnesses: turning fuzz bytes into P3P problems that reach the value
// classes trackers produce (NaN, +-Inf, denormals, 1e+-300, exact and near duplicates, huge
// offsets), and the invariants every returned pose must meet.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <Eigen/Dense>

#include "lambdatwist/eval/dataset.hpp"
#include "lambdatwist/eval/scoring.hpp"
#include "lambdatwist/p3p.hpp"

namespace fuzz {

using lambdatwist::CameraPose;
using lambdatwist::P3PStatus;

inline void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "invariant violated: %s\n", what);
        std::abort();
    }
}

// Reads bytes front to back; past the end it yields zeros, so every input decodes to something.
struct Reader {
    const std::uint8_t* data;
    std::size_t size;
    std::size_t pos = 0;

    std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
    std::uint64_t u64() {
        std::uint64_t v = 0;
        for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(byte()) << (8 * b);
        return v;
    }
    double raw() {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, 8);
        return v;
    }
    bool exhausted() const { return pos >= size; }
};

// For the harnesses with two kinds of input: the next byte picks one. Odd: raw(r, in), any
// values; even: scene(r, in), a consistent problem that the fuzz bytes then edit. True for a
// scene.
template <class Input>
bool read_raw_or_scene(Reader& r, Input* in, void (*raw)(Reader&, Input*), void (*scene)(Reader&, Input*)) {
    if (r.byte() % 2) {
        raw(r, in);
        return false;
    }
    scene(r, in);
    return true;
}

// One value from a class byte: raw bits, or a special a random double almost never is.
inline double special_value(Reader& r) {
    const std::uint8_t c = r.byte();
    constexpr double inf = std::numeric_limits<double>::infinity();
    switch (c % 16) {
        case 0: return r.raw();
        case 1: return std::numeric_limits<double>::quiet_NaN();
        case 2: return inf;
        case 3: return -inf;
        case 4: return std::numeric_limits<double>::denorm_min() * (1 + (c >> 4));
        case 5: return -std::numeric_limits<double>::min() * (c >> 4) / 16;  // subnormal or zero
        case 6: return 1e300 * ((c >> 4) + 1);
        case 7: return -1e300;
        case 8: return 1e-300 * ((c >> 4) - 8);
        case 9: return std::numeric_limits<double>::max();
        case 10: return 0.0;
        case 11: return -0.0;
        case 12: return static_cast<double>((c >> 4) - 8);  // small integers: exact coincidences
        case 13: {  // mantissa byte, then exponent byte: read in sequence (argument order is unspecified)
            const auto mantissa = static_cast<std::int8_t>(r.byte());
            const auto exponent = static_cast<std::int8_t>(r.byte());
            return std::ldexp(static_cast<double>(mantissa), exponent * 8);
        }
        case 14: {  // a signalling NaN with a payload
            const std::uint64_t bits = 0x7ff0000000000001ull | (static_cast<std::uint64_t>(r.byte()) << 40);
            double v;
            std::memcpy(&v, &bits, 8);
            return v;
        }
        default: return std::nextafter(static_cast<double>((c >> 4) - 8), inf);  // one ulp off an integer
    }
}

struct Problem {
    Eigen::Vector3d y[3], x[3];
    bool exact = false;           // unmodified (up to power-of-two bearing scales) generic sample
    lambdatwist::Sample truth{};  // valid when exact
};

inline void load(const double v[18], Problem* p) {
    for (int i = 0; i < 3; ++i) {
        p->y[i] = Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        p->x[i] = Eigen::Vector3d(v[9 + 3 * i], v[10 + 3 * i], v[11 + 3 * i]);
    }
}

// A generated sample, then up to 8 edits that make it hostile.
inline void mutated_sample(Reader& r, Problem* p) {
    const auto dataset = static_cast<lambdatwist::Dataset>(r.byte() % 4);
    const lambdatwist::Sample s = lambdatwist::SampleGenerator(dataset, r.u64()).next();
    for (int i = 0; i < 3; ++i) {
        p->y[i] = s.y[i];
        p->x[i] = s.x[i];
    }
    p->exact = dataset == lambdatwist::Dataset::generic;
    p->truth = s;
    const int edits = r.byte() % 9;
    for (int e = 0; e < edits; ++e) {
        const std::uint8_t op = r.byte(), arg = r.byte();
        const int a = arg % 3, b = (arg / 3) % 3, c = (arg / 9) % 3;
        const int exp10 = static_cast<std::int8_t>(r.byte()) * 300 / 128;  // about -300..300
        if (op % 8 != 7) p->exact = false;
        switch (op % 8) {
            case 0: {
                double* v = (arg % 2 ? p->x : p->y)[a].data();
                v[b] = special_value(r);
                break;
            }
            case 1: p->x[b] = p->x[a]; break;  // coincident points
            case 2: p->y[b] = p->y[a]; break;  // parallel bearings
            case 3:                            // points a few ulps apart
                for (int k = 0; k < 3; ++k) {
                    double v = p->x[a](k);
                    for (int u = 0; u < 1 + (arg >> 5); ++u) v = std::nextafter(v, 1e308);
                    p->x[b](k) = v;
                }
                break;
            case 4:
                for (auto& x : p->x) x *= std::pow(10.0, exp10);
                break;
            case 5:
                for (auto& x : p->x) x += Eigen::Vector3d::Constant(std::pow(10.0, exp10));
                break;
            case 6: {  // collinear, or within rounding of it
                const double t = static_cast<double>(static_cast<std::int8_t>(r.byte())) / 16;
                p->x[c] = p->x[a] + t * (p->x[b] - p->x[a]);
                break;
            }
            default:  // a bearing of any length: an exact power-of-two scale keeps the truth
                p->y[a] = std::ldexp(1.0, exp10 * 5 / 3) * p->y[a];
                if (p->y[a].cwiseAbs().maxCoeff() < 1e-250 || p->y[a].cwiseAbs().maxCoeff() > 1e250) p->exact = false;
        }
    }
}

// The first byte picks the encoding:
//  0: 18 raw doubles (bearings, then points)   1: a generic sample from an 8-byte seed (exact)
//  2: 18 values through special_value          3: a generated sample of any dataset, then edits
inline Problem decode_problem(Reader& r) {
    Problem p;
    double v[18];
    switch (r.byte() % 4) {
        case 0:
            for (double& d : v) d = r.raw();
            load(v, &p);
            break;
        case 1:
            p.truth = lambdatwist::SampleGenerator(lambdatwist::Dataset::generic, r.u64()).next();
            for (int i = 0; i < 3; ++i) {
                p.y[i] = p.truth.y[i];
                p.x[i] = p.truth.x[i];
            }
            p.exact = true;
            break;
        case 2:
            for (double& d : v) d = special_value(r);
            load(v, &p);
            break;
        default: mutated_sample(r, &p);
    }
    return p;
}

// The unit bearings the solver sees (it accepts any non-zero length; huge ones scaled first).
inline Eigen::Vector3d unit(const Eigen::Vector3d& y) {
    const double m = y.cwiseAbs().maxCoeff();
    return m > 0 && std::isfinite(m) ? Eigen::Vector3d(y / m).normalized() : y;
}

// The exact solution of the data nearest the truth, and its pose. The data are the truth's
// bearings and points rounded to double, so the truth solves them only to rounding: where the
// three equations of Eq. (4), r_ij(L) = |l_i y_i - l_j y_j|^2 - |x_i - x_j|^2, have a nearly
// singular Jacobian J (two solutions about to merge, sigma_min(J) / sigma_max(J) down to 1e-8),
// that rounding moves the solutions by ~eps |L| sigma_max / sigma_min, and two distinct
// solutions of the data can lie within 1e-6 of each other. Newton from the truth's depths, in
// long double (x87: 64-bit mantissa, so ~1e-19 of |L| where the solver works at ~1e-16),
// finds the solution of the data the truth stands for.
struct ExactRoot {
    bool converged = false;
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
};

inline ExactRoot exact_root_near_truth(const Problem& p) {
    using LD = long double;
    using V = Eigen::Matrix<LD, 3, 1>;
    V y[3], x[3];
    for (int i = 0; i < 3; ++i) {
        y[i] = unit(p.y[i]).cast<LD>();
        y[i] /= y[i].norm();
        x[i] = p.x[i].cast<LD>();
    }
    const int pair[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    LD a[3];
    for (int k = 0; k < 3; ++k) a[k] = (x[pair[k][0]] - x[pair[k][1]]).squaredNorm();
    V L;
    for (int i = 0; i < 3; ++i) L(i) = (p.truth.R * p.x[i] + p.truth.t).template cast<LD>().norm();
    ExactRoot root;
    for (int it = 0; it < 60; ++it) {
        Eigen::Matrix<LD, 3, 3> J;
        V r;
        J.setZero();
        for (int k = 0; k < 3; ++k) {
            const int i = pair[k][0], j = pair[k][1];
            const V z = L(i) * y[i] - L(j) * y[j];
            r(k) = z.squaredNorm() - a[k];
            J(k, i) = 2 * z.dot(y[i]);
            J(k, j) = -2 * z.dot(y[j]);
        }
        const V step = J.fullPivLu().solve(r);
        if (!step.allFinite()) return root;
        L -= step;
        if (step.norm() <= 1e-17L * L.norm()) {
            root.converged = true;
            break;
        }
    }
    if (!root.converged || !(L.minCoeff() > 0)) return {};
    // The pose that maps x_i to L_i y_i: orthonormal frames of the two triangles.
    V c[3];
    for (int i = 0; i < 3; ++i) c[i] = L(i) * y[i];
    auto frame = [](const V& p0, const V& p1, const V& p2) {
        Eigen::Matrix<LD, 3, 3> F;
        const V u = (p1 - p0).normalized();
        const V w = u.cross(p2 - p0).normalized();
        F << u, w.cross(u), w;
        return F;
    };
    const Eigen::Matrix<LD, 3, 3> R = frame(c[0], c[1], c[2]) * frame(x[0], x[1], x[2]).transpose();
    root.R = R.template cast<double>();
    root.t = (c[0] - R * x[0]).template cast<double>();
    return root;
}

// On exact input: the truth is within 1e-6 of a returned pose; or the data's own solution
// nearest the truth (exact_root_near_truth) is within 1e-6 of the truth and within the
// solver's uniqueness radius (sum |R_a - R_b| <= 1e-6, the paper's rule: poses that close are
// reported once) of a returned pose. `best`: the smallest pose error to the truth.
struct TruthCheck {
    bool held = false;
    double best = std::numeric_limits<double>::infinity();
    double root_error = std::numeric_limits<double>::infinity();     // pose error of the data's solution
    double root_distance = std::numeric_limits<double>::infinity();  // sum |R - R_root| to the nearest pose
};

inline TruthCheck truth_among(const Problem& p, const CameraPose* poses, int n) {
    TruthCheck c;
    for (int k = 0; k < n; ++k) c.best = std::fmin(c.best, lambdatwist::pose_error(p.truth, poses[k].R, poses[k].t));
    if (c.best <= 1e-6) {
        c.held = true;
        return c;
    }
    const ExactRoot root = exact_root_near_truth(p);
    if (!root.converged) return c;
    c.root_error = lambdatwist::pose_error(p.truth, root.R, root.t);
    for (int k = 0; k < n; ++k) c.root_distance = std::fmin(c.root_distance, (poses[k].R - root.R).cwiseAbs().sum());
    c.held = c.root_error <= 1e-6 && c.root_distance <= 1e-6 + 1e-9;
    return c;
}

// At most four poses, each finite, R in SO(3) to 1e-9, every depth positive; a count > 0
// exactly when the status is ok; on exact input the truth among them.
inline void check_result(const Problem& p, const CameraPose* poses, int n, P3PStatus status) {
    check(n >= 0 && n <= 4, "0 <= count <= 4");
    check((n > 0) == (status == P3PStatus::ok), "count > 0 exactly when status is ok");
    check(static_cast<int>(status) >= 0 && static_cast<int>(status) <= 7, "status in range");
    for (int k = 0; k < n; ++k) {
        const CameraPose& q = poses[k];
        check(q.R.allFinite() && q.t.allFinite() && q.q.allFinite(), "finite pose");
        check((q.R.transpose() * q.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9, "R orthonormal");
        check(std::fabs(q.R.determinant() - 1) <= 1e-9, "det R = 1");
        for (int i = 0; i < 3; ++i) check((q.R * p.x[i] + q.t).dot(unit(p.y[i])) > 0, "positive depth");
    }
    if (p.exact) check(truth_among(p, poses, n).held, "ground truth among the poses");
}

}  // namespace fuzz
