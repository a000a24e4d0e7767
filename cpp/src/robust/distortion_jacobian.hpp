// The Jacobian of the Brown-Conrady distortion (robust_pose.hpp's distort) with respect to the
// normalised undistorted point: undistort's Newton steps and the calibration's fit share it.
#pragma once

#include "lambdatwist/robust_pose.hpp"

namespace lambdatwist::detail {

// d(x_d, y_d) / d(x, y) at (x, y): [[j11, j12], [j12, j22]] (the matrix is symmetric).
inline void distortion_jacobian(const Camera& c, double x, double y, double* j11, double* j12, double* j22) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
    const double dradial = c.k1 + r2 * (2 * c.k2 + 3 * r2 * c.k3);  // d radial / d r^2
    *j11 = radial + 2 * x * x * dradial + 2 * c.p1 * y + 6 * c.p2 * x;
    *j12 = 2 * x * y * dradial + 2 * c.p1 * x + 2 * c.p2 * y;
    *j22 = radial + 2 * y * y * dradial + 6 * c.p1 * y + 2 * c.p2 * x;
}

}  // namespace lambdatwist::detail
