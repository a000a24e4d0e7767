// One real root of a monic cubic  f(x) = x^3 + a x^2 + b x + c.
//
// Lambda Twist needs a single real root gamma of det(D1 + gamma D2) (Sect. 3.4). For data
// from a real pose every real root gives a real pair of planes, so any root works in exact
// arithmetic; numerically, the best conditioned root is the one with the largest |f'|. Of
// three real roots r1 < r2 < r3, |f'(r2)| is always the smallest, and between r1 and r3 the
// one on the far side of the inflection point x_i = -a/3 from f(x_i)'s sign is the more
// isolated. When there is one real root it lies on that same side. So both methods below
// return "the extreme root on the side opposite to sign(f(x_i))", and are interchangeable.
//
// With x = x_i + sign * u the problem becomes the rightmost root u* >= 0 of the depressed
//   h(u) = u^3 + p u - Q,   p = b - a^2/3,   Q = |f(x_i)|,
// which is convex on [0, inf) with h'(u*) >= 0: Newton from any start above u* decreases
// monotonically to u*, and stops on its own when rounding makes h(u) <= 0.
#pragma once

#include <cmath>

#include "math/portable_math.hpp"
#include "math/vec3.hpp"

namespace lambdatwist::detail {

// T is double, or F2 for two cubics at once (lanes.hpp): the same operations either way.
template <class T>
struct DepressedCubicT {
    T xi;    // inflection point
    T sign;  // root = xi + sign * u
    T p, Q;
};
using DepressedCubic = DepressedCubicT<double>;

template <class T>
LAMBDATWIST_INLINE DepressedCubicT<T> depress_cubic(T a, T b, T c) {
    DepressedCubicT<T> d;
    d.xi = a * (-1.0 / 3);  // a multiplication, not a division, on the solve's critical path
    d.p = b + a * d.xi;     // b - a^2/3
    const T fxi = ((d.xi + a) * d.xi + b) * d.xi + c;
    d.sign = select(fxi > 0, broadcast<T>(-1.0), broadcast<T>(1.0));
    d.Q = fabs(fxi);
    return d;
}

// Monotone Newton on h from u > u*; stops when h(u) <= 0 (rounding reached) or the step is
// no longer positive. Bounded: at most `max_iter` steps.
inline double newton_from_above(double u, double p, double Q, int max_iter) {
    for (int i = 0; i < max_iter; ++i) {
        const double u2 = u * u;
        const double h = (u2 + p) * u - Q;
        if (!(h > 0)) break;
        const double dh = 3.0 * u2 + p;
        const double step = h / dh;
        if (!(step > 0)) break;
        u -= step;
    }
    return u;
}

// One Newton step on the original cubic removes the cancellation in xi + sign * u.
template <class T>
LAMBDATWIST_INLINE T polish_cubic_root(T x, T a, T b, T c) {
    const T f = ((x + a) * x + b) * x + c;
    const T df = (3.0 * x + 2.0 * a) * x + b;
    const T x1 = x - f / df;
    return select((df != 0) & isfinite(x1), x1, x);
}

// One cube root to ~1e-14 (one Halley step): each lane on its own, the function is scalar.
LAMBDATWIST_INLINE double rough_cbrt(double x) { return portable_cbrt(x, 1); }

// u* when h has one real root (disc = (Q/2)^2 + (p/3)^3 > 0): u = A - p/(3A) with
// A^3 = X = Q/2 + sqrt(disc) > 0 (no cancellation in X). p/(3A) = p A^2 / (3X), with 1/X
// computed beside the cube root rather than after it. The 1e-14 of the one-step cube root, and
// the cancellation in u when p > 0, are removed by the Newton polish on f.
template <class T>
LAMBDATWIST_INLINE T depressed_root_one_real(T half_Q, T p3, T disc) {
    const T X = half_Q + sqrt(disc);
    const T inv_X = 1 / X;
    const T A = rough_cbrt(X);
    return A - p3 * (A * A) * inv_X;
}

// u* when h has three real roots (p < 0): with s = sqrt(-p/3), u = s w where w in [sqrt3, 2]
// is the largest root of w^3 - 3w - 2k, k = Q / (2 s^3) in [0, 1], i.e. w = 2 cos(acos(k)/3):
// smooth on [0, 1], so a least-squares quartic gives it to 1e-5, and one Halley step on h to
// about 1e-15.
template <class T>
LAMBDATWIST_INLINE T depressed_root_three_real(T p, T Q, T p3) {
    const T s = sqrt(-p3);
    T k = Q / (2 * s * -p3);
    k = select(k < 1, k, broadcast<T>(1.0));
    const T w =
        1.7320678527873914 +
        k * (0.332773022238355 + k * (-0.0918063665726829 + k * (0.03515171465800565 - 0.008200853483444508 * k)));
    const T u = s * w;
    const T h = (u * u + p) * u - Q, dh = 3 * u * u + p, ddh = 6 * u;
    const T den = 2 * dh * dh - h * ddh;
    return select(den != 0, u - 2 * h * dh / den, u);
}

// The root by the closed forms (T = double, or per lane): each case computed only where an
// `active` lane needs it, and a lane takes its own case's value.
template <class T, class Mk>
LAMBDATWIST_INLINE T cubic_root_closed_form(T a, T b, T c, Mk active) {
    const DepressedCubicT<T> d = depress_cubic(a, b, c);
    const T p3 = d.p * (1.0 / 3);
    const T half_Q = 0.5 * d.Q;
    const T disc = half_Q * half_Q + p3 * p3 * p3;
    const Mk one_real = disc > 0;
    T u1{}, u3{};
    if (any(one_real & active)) u1 = depressed_root_one_real(half_Q, p3, disc);
    if (any(lnot(one_real) & active)) u3 = depressed_root_three_real(d.p, d.Q, p3);
    const T u = select(one_real, u1, u3);
    return polish_cubic_root(d.xi + d.sign * u, a, b, c);
}
inline double cubic_root_closed_form(double a, double b, double c) { return cubic_root_closed_form(a, b, c, true); }

inline double cubic_root_newton(double a, double b, double c) {
    const DepressedCubic d = depress_cubic(a, b, c);
    // Upper bounds on u*: cbrt(Q) when p >= 0; sqrt(-p) + cbrt(Q) when p < 0, since with
    // s = sqrt(-p), k = cbrt(Q): h(s + k) = 2 s^2 k + 3 s k^2 >= 0.
    double u0 = portable_cbrt(d.Q);
    if (d.p < 0) u0 += std::sqrt(-d.p);
    const double u = newton_from_above(u0, d.p, d.Q, 60);
    return polish_cubic_root(d.xi + d.sign * u, a, b, c);
}

}  // namespace lambdatwist::detail
