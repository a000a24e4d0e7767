// What the wasm modules' C ABI files share.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "abi.hpp"
#include "lambdatwist/pose.hpp"

#define LT_EXPORT extern "C" __attribute__((used, visibility("default")))

namespace lambdatwist::wasm {

// Copies s into out (cap bytes, NUL-terminated; cut to cap - 1 characters, nothing written
// for cap <= 0). Returns the full length: a result >= cap means it was cut.
inline std::int32_t copy_string_out(const std::string& s, char* out, std::int32_t cap) {
    if (cap > 0) {
        const std::size_t n = s.size() < static_cast<std::size_t>(cap) ? s.size() : static_cast<std::size_t>(cap - 1);
        std::memcpy(out, s.data(), n);
        out[n] = 0;
    }
    return static_cast<std::int32_t>(s.size());
}

// The 64-bit seed that JavaScript passes as two 32-bit halves.
inline std::uint64_t seed_of(std::uint32_t lo, std::uint32_t hi) { return (static_cast<std::uint64_t>(hi) << 32) | lo; }

// Writes c in the camera layout.
inline void encode_camera(const Camera& c, double* out) {
    namespace k = c_abi::camera;
    out[k::fx] = c.fx, out[k::fy] = c.fy, out[k::cx] = c.cx, out[k::cy] = c.cy;
    out[k::k1] = c.k1, out[k::k2] = c.k2, out[k::p1] = c.p1, out[k::p2] = c.p2, out[k::k3] = c.k3;
}

// The camera from its layout (encode_camera's inverse).
inline Camera decode_camera(const double* c) {
    namespace k = c_abi::camera;
    return Camera{c[k::fx], c[k::fy], c[k::cx], c[k::cy], c[k::k1], c[k::k2], c[k::p1], c[k::p2], c[k::k3]};
}

// Sets R and t of *pose from a pose in the 19-double layout (the rest is not read).
inline void decode_pose_rt(const double* v, CameraPose* pose) {
    for (int i = 0; i < 9; ++i) pose->R(i / 3, i % 3) = v[i];
    pose->t = Eigen::Vector3d(v[9], v[10], v[11]);
}

// A field of struct S that is a number, a bool or an enum, and its offset in a layout of doubles.
template <class S, class T>
struct FieldAt {
    int at;
    T S::*member;
};

template <class S, class T>
__attribute__((always_inline)) constexpr FieldAt<S, T> field_at(int at, T S::*member) {
    return {at, member};
}

// A field's value as a layout stores it: a bool as 0 or 1, an enum by its value.
template <class T>
__attribute__((always_inline)) constexpr double as_double(T v) {
    if constexpr (std::is_enum_v<T>)
        return static_cast<int>(v);
    else
        return v;
}

// Writes each field of s at its offset in out, as as_double gives it. Always inlined, so that
// each field is one store, as if written out, also in callers compiled for size.
template <class S, class... T>
__attribute__((always_inline)) inline void encode_fields(const S& s, double* out, const FieldAt<S, T>&... fields) {
    ((out[fields.at] = as_double(s.*fields.member)), ...);
}

}  // namespace lambdatwist::wasm
