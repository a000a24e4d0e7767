// Small steps of Lambda Twist, kept apart so that tests can check each one on its own.
#pragma once

#include <cmath>

#include "vec3.hpp"

namespace lambdatwist::detail {

// Eqs. (5)-(6): D1 = a23 M12 - a12 M23, D2 = a23 M13 - a13 M23, a = (a12, a13, a23),
// b = (b12, b13, b23).
inline void conic_matrices(const double a[3], const double b[3], Mat3& D1, Mat3& D2) {
    const double a12 = a[0], a13 = a[1], a23 = a[2], b12 = b[0], b13 = b[1], b23 = b[2];
    D1 = {{{a23, -a23 * b12, 0}, {-a23 * b12, a23 - a12, a12 * b23}, {0, a12 * b23, -a12}}};
    D2 = {{{a23, 0, -a23 * b13}, {0, -a13, a13 * b23}, {-a23 * b13, a13 * b23, a23 - a13}}};
}

// det(D1 + gamma D2) = -a23 (c[3] gamma^3 + c[2] gamma^2 + c[1] gamma + c[0]): Eq. (10) with
// its c1/c2 swap corrected, expanded symbolically and divided by the common factor -a23.
// s_ij = 1 - b_ij^2.
inline void cubic_coefficients(const double a[3], const double b[3], double c[4]) {
    const double a12 = a[0], a13 = a[1], a23 = a[2], b12 = b[0], b13 = b[1], b23 = b[2];
    const double s12 = 1 - b12 * b12, s13 = 1 - b13 * b13, s23 = 1 - b23 * b23;
    const double t123 = 2 - 2 * b12 * b13 * b23;
    c[3] = a13 * (a23 * s13 - a13 * s23);
    c[2] = a12 * (a23 * s13 - 2 * a13 * s23) + a13 * (a23 * t123 - a13 * s23) - a23 * a23 * s13;
    c[1] = a12 * (a23 * t123 - a12 * s23 - 2 * a13 * s23) + a23 * (a13 * s12 - a23 * s12);
    c[0] = a12 * (a23 * s12 - a12 * s23);
}

// Real roots of A t^2 + 2 B t + C = 0 (A != 0 expected; a root at infinity comes back as
// +-inf). A discriminant B^2 - AC below zero by no more than 1e-12 of its terms is a double
// root moved by rounding: it is returned once. Returns the number of roots (0, 1 or 2).
inline int real_quadratic_roots(double A, double B, double C, double roots[2]) {
    double disc = B * B - A * C;
    if (disc < 0) {
        if (disc < -1e-12 * (B * B + std::fabs(A * C))) return 0;
        disc = 0;
    }
    if (disc == 0) {
        roots[0] = -B / A;
        return 1;
    }
    // No cancellation: q has the sign of -B, and the second root comes from the product C/A.
    const double q = -(B + std::copysign(std::sqrt(disc), B));
    roots[0] = q / A;
    roots[1] = C / q;
    return 2;
}

}  // namespace lambdatwist::detail
