// How the scenarios' trial, result and estimate files hold a pose: R (9 values, row-major), then
// t (3). Each call moves the file position past the pose.
#pragma once

#include <Eigen/Core>

namespace lambdatwist::detail {

inline void write_rt(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double*& out) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) *out++ = R(r, c);
    for (int r = 0; r < 3; ++r) *out++ = t(r);
}

inline void read_rt(const double*& in, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) (*R)(r, c) = *in++;
    for (int r = 0; r < 3; ++r) (*t)(r) = *in++;
}

}  // namespace lambdatwist::detail
