// Plain scalar 3-vectors for the solver's hot path and the data generator. The evaluation order
// of every sum is fixed by this source (not by how a vectorising library groups it), so native
// and wasm builds round identically, and the compiler keeps everything in registers.
#pragma once

#include <Eigen/Core>
#include <cmath>

// The solver is one hot function; its helpers must be inlined into it for the compiler to keep
// the values in registers.
#if defined(__GNUC__) || defined(__clang__)
#define LAMBDATWIST_INLINE inline __attribute__((always_inline))
#else
#define LAMBDATWIST_INLINE inline
#endif

namespace lambdatwist::detail {

struct Vec3 {
    double v[3];
    double operator[](int i) const { return v[i]; }
    double& operator[](int i) { return v[i]; }
};

inline Vec3 vec3(const Eigen::Vector3d& e) { return {{e(0), e(1), e(2)}}; }
inline Eigen::Vector3d to_eigen(const Vec3& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
inline Vec3 operator*(const Vec3& a, double s) { return {{a[0] * s, a[1] * s, a[2] * s}}; }
inline Vec3 operator*(double s, const Vec3& a) { return a * s; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm2(const Vec3& a) { return dot(a, a); }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
inline Vec3 normalized(const Vec3& a) { return a * (1 / std::sqrt(norm2(a))); }

// Row-major 3x3.
struct Mat3 {
    double m[3][3];
    double operator()(int r, int c) const { return m[r][c]; }
    double& operator()(int r, int c) { return m[r][c]; }
};

inline Vec3 operator*(const Mat3& R, const Vec3& x) {
    return {{R(0, 0) * x[0] + R(0, 1) * x[1] + R(0, 2) * x[2], R(1, 0) * x[0] + R(1, 1) * x[1] + R(1, 2) * x[2],
             R(2, 0) * x[0] + R(2, 1) * x[1] + R(2, 2) * x[2]}};
}
inline Vec3 mul_transposed(const Mat3& R, const Vec3& x) {
    return {{R(0, 0) * x[0] + R(1, 0) * x[1] + R(2, 0) * x[2], R(0, 1) * x[0] + R(1, 1) * x[1] + R(2, 1) * x[2],
             R(0, 2) * x[0] + R(1, 2) * x[1] + R(2, 2) * x[2]}};
}

}  // namespace lambdatwist::detail
