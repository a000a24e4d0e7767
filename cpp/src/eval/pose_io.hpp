// How the scenarios' trial, result, estimate and frame files hold a pose: R (9 values, row-major),
// then t (3). Each call moves the file position past what it wrote or read.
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

// A pose, then a square marker's four corner pixels (u0 v0 .. u3 v3): the marker trial's block
// and the tracking frame's.
inline void write_pose_corners(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double (&corners)[8],
                               double*& out) {
    write_rt(R, t, out);
    for (double c : corners) *out++ = c;
}

inline void read_pose_corners(const double*& in, Eigen::Matrix3d* R, Eigen::Vector3d* t, double (&corners)[8]) {
    read_rt(in, R, t);
    for (double& c : corners) c = *in++;
}

}  // namespace lambdatwist::detail
