// The rotation vector between two rotations, log(Ra Rb^T), from + - * / sqrt only, so that native
// and wasm builds agree to the bit (the trackers' innovations and the scorers' angles use it).
#pragma once

#include <cmath>

#include "math/quaternion.hpp"

namespace lambdatwist::detail {

// atan(x) for finite x >= 0: three half-angle reductions, atan x = 2 atan(x / (1 + sqrt(1 + x^2))),
// bring the angle below pi/16 (the argument below 0.2), where the odd series to x^23 is exact to
// below one ulp; x above 1 goes through atan x = pi/2 - atan(1/x) first.
inline double portable_atan_nonneg(double x) {
    constexpr double kHalfPi = 1.57079632679489661923;
    const bool inverted = x > 1;
    double y = inverted ? 1 / x : x;
    for (int k = 0; k < 3; ++k) y = y / (1 + std::sqrt(1 + y * y));
    // 1 / (2k + 1), written out so that no build divides at run time (the same values: both
    // round the quotient correctly).
    constexpr double kInverseOdd[12] = {1.0,      1.0 / 3,  1.0 / 5,  1.0 / 7,  1.0 / 9,  1.0 / 11,
                                        1.0 / 13, 1.0 / 15, 1.0 / 17, 1.0 / 19, 1.0 / 21, 1.0 / 23};
    const double y2 = y * y;
    double s = kInverseOdd[11];
    for (int k = 10; k >= 0; --k) s = kInverseOdd[k] - y2 * s;
    const double a = 8 * y * s;
    return inverted ? kHalfPi - a : a;
}

// w = log(Ra Rb^T): the axis times the angle (in [0, pi]) of the rotation taking Rb to Ra, i.e.
// Ra = Exp([w]x) Rb. Row-major 3x3 inputs.
inline void rotation_log(const double Ra[9], const double Rb[9], double w[3]) {
    M3<double> D;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            D(r, c) = Ra[3 * r] * Rb[3 * c] + Ra[3 * r + 1] * Rb[3 * c + 1] + Ra[3 * r + 2] * Rb[3 * c + 2];
    Q4<double> q = quaternion_from_rotation(D);
    if (q.v[0] < 0)
        for (double& x : q.v) x = -x;
    const double s = std::sqrt(q.v[1] * q.v[1] + q.v[2] * q.v[2] + q.v[3] * q.v[3]);
    // angle = 2 atan(s / w); for small s the factor 2 atan(s/w) / s tends to 2 / w.
    const double f = s > 1e-300 ? 2 * portable_atan_nonneg(s / q.v[0] > 1e300 ? 1e300 : s / q.v[0]) / s : 2 / q.v[0];
    for (int i = 0; i < 3; ++i) w[i] = f * q.v[i + 1];
}

// The angle of Ra Rb^T in radians.
inline double rotation_angle(const double Ra[9], const double Rb[9]) {
    double w[3];
    rotation_log(Ra, Rb, w);
    return std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

}  // namespace lambdatwist::detail
