// Plain scalar 3-vectors for the solver's hot path and the data generator. The evaluation order
// of every sum is fixed by this source (not by how a vectorising library groups it), so native
// and wasm builds round identically, and the compiler keeps everything in registers.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "math/lanes.hpp"

// The solver is one hot function; its helpers must be inlined into it for the compiler to keep
// the values in registers.
#if defined(__GNUC__) || defined(__clang__)
#define LAMBDATWIST_INLINE inline __attribute__((always_inline))
#else
#define LAMBDATWIST_INLINE inline
#endif
#if defined(__GNUC__)
#define LAMBDATWIST_NOINLINE __attribute__((noinline))
#else
#define LAMBDATWIST_NOINLINE
#endif
// Code that runs once per call or on rare input, beside hot code in the same file: kept out of
// line, and small where the compiler can be told so (clang's minsize; the wasm build).
#if defined(__clang__)
#define LAMBDATWIST_COLD __attribute__((noinline, minsize))
#elif defined(__GNUC__)
#define LAMBDATWIST_COLD __attribute__((noinline))
#else
#define LAMBDATWIST_COLD
#endif

namespace lambdatwist::detail {

using std::copysign;
using std::fabs;
using std::isfinite;
using std::sqrt;

// T is double (the scalar solver) or F2 (two lanes, lanes.hpp): one definition of every
// formula serves both.
template <class T>
struct V3 {
    T v[3];
    LAMBDATWIST_INLINE T operator[](int i) const { return v[i]; }
    LAMBDATWIST_INLINE T& operator[](int i) { return v[i]; }
};
using Vec3 = V3<double>;

inline Vec3 vec3(const Eigen::Vector3d& e) { return {{e(0), e(1), e(2)}}; }
inline Eigen::Vector3d to_eigen(const Vec3& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

template <class T>
LAMBDATWIST_INLINE V3<T> operator+(const V3<T>& a, const V3<T>& b) {
    return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}};
}
template <class T>
LAMBDATWIST_INLINE V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
}
template <class T, class S>
LAMBDATWIST_INLINE V3<T> operator*(const V3<T>& a, S s) {
    return {{a[0] * s, a[1] * s, a[2] * s}};
}
template <class T>
LAMBDATWIST_INLINE V3<T> operator*(double s, const V3<T>& a) {
    return a * s;
}
template <class T>
LAMBDATWIST_INLINE T dot(const V3<T>& a, const V3<T>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
template <class T>
LAMBDATWIST_INLINE T norm2(const V3<T>& a) {
    return dot(a, a);
}
template <class T>
LAMBDATWIST_INLINE V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
template <class T>
LAMBDATWIST_INLINE V3<T> normalized(const V3<T>& a) {
    return a * (1 / sqrt(norm2(a)));
}

// c as a T: T{} is zero for double and for a vector type, and adding a scalar broadcasts it.
template <class T>
LAMBDATWIST_INLINE T broadcast(double c) {
    return T{} + c;
}

// m ? a : b without a branch; the two-lane overloads (M2 masks) are in lanes.hpp.
LAMBDATWIST_INLINE double select(bool m, double a, double b) { return m ? a : b; }
// The mask operations of lanes.hpp for one lane (a bool), so that a step written for lanes also
// compiles at T = double: lnot, not ~, since ~ of a bool is an int that is never zero.
LAMBDATWIST_INLINE bool any(bool m) { return m; }
LAMBDATWIST_INLINE bool all(bool m) { return m; }
LAMBDATWIST_INLINE bool lnot(bool m) { return !m; }
template <class Mask, class T>
LAMBDATWIST_INLINE V3<T> select(Mask m, const V3<T>& a, const V3<T>& b) {
    return {{select(m, a[0], b[0]), select(m, a[1], b[1]), select(m, a[2], b[2])}};
}

// Branch-free choices for the scalar solver. Which of three values is the largest is data,
// and a branch on it is mispredicted about as often as not, at a cost that is a sizeable share
// of a solve (docs/benchmarks.md, "P3P solver: speed"). pick(c, a, b) is c ? a : b as a mask, so
// the compiler emits no jump; max2/min2 are the maxsd/minsd forms.
LAMBDATWIST_INLINE int pick(bool c, int a, int b) { return b ^ ((a ^ b) & -static_cast<int>(c)); }
LAMBDATWIST_INLINE double max2(double a, double b) { return a > b ? a : b; }
LAMBDATWIST_INLINE double min2(double a, double b) { return a < b ? a : b; }
// v0 >= v1 ? (v0 >= v2 ? 0 : 2) : (v1 >= v2 ? 1 : 2), exactly (NaN included).
LAMBDATWIST_INLINE int index_of_max3(double v0, double v1, double v2) {
    return pick(v0 >= v1, pick(v0 >= v2, 0, 2), pick(v1 >= v2, 1, 2));
}
// (v0 >= v1 && v0 >= v2) ? 0 : (v1 >= v2 ? 1 : 2), exactly (NaN included).
LAMBDATWIST_INLINE int index_of_first_max3(double v0, double v1, double v2) {
    return pick((v0 >= v1) & (v0 >= v2), 0, pick(v1 >= v2, 1, 2));
}

// Row-major 3x3.
template <class T>
struct M3 {
    T m[3][3];
    LAMBDATWIST_INLINE T operator()(int r, int c) const { return m[r][c]; }
    LAMBDATWIST_INLINE T& operator()(int r, int c) { return m[r][c]; }
};
using Mat3 = M3<double>;

template <class T>
LAMBDATWIST_INLINE V3<T> operator*(const M3<T>& R, const V3<T>& x) {
    return {{R(0, 0) * x[0] + R(0, 1) * x[1] + R(0, 2) * x[2], R(1, 0) * x[0] + R(1, 1) * x[1] + R(1, 2) * x[2],
             R(2, 0) * x[0] + R(2, 1) * x[1] + R(2, 2) * x[2]}};
}
template <class T>
LAMBDATWIST_INLINE V3<T> mul_transposed(const M3<T>& R, const V3<T>& x) {
    return {{R(0, 0) * x[0] + R(1, 0) * x[1] + R(2, 0) * x[2], R(0, 1) * x[0] + R(1, 1) * x[1] + R(2, 1) * x[2],
             R(0, 2) * x[0] + R(1, 2) * x[1] + R(2, 2) * x[2]}};
}

}  // namespace lambdatwist::detail
