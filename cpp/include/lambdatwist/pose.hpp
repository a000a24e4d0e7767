// The pose type shared by every solver and tool in lambdatwist.
//
// Convention (used everywhere in the project): lambda * y = R * x + t, with x a world point,
// y the unit bearing of x in the camera, lambda > 0 its distance from the camera centre.
// q is the unit quaternion of R, stored w first (w, x, y, z), with w >= 0.
#pragma once

#include <Eigen/Core>

namespace lambdatwist {

struct CameraPose {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z

    // Camera centre in world coordinates: R c + t = 0.
    Eigen::Vector3d center() const { return -R.transpose() * t; }
};

// Flat layout of a pose used by every binding and file here: R (9, row-major), t (3),
// q (4, w first), camera centre (3).
constexpr int kPoseDoubles = 19;
void encode_pose(const CameraPose& pose, double out[kPoseDoubles]);

// Rotation matrix of a unit quaternion (w, x, y, z).
Eigen::Matrix3d quaternion_to_rotation(const Eigen::Vector4d& q);

// Unit quaternion (w >= 0) of a rotation matrix, by Shepperd's method: the largest of
// 1 + tr(R) and 1 + 2 R_ii - tr(R) under the one square root, so no branch loses precision.
Eigen::Vector4d rotation_to_quaternion(const Eigen::Matrix3d& R);

// Unit quaternion (w >= 0) q with a_i = R(q) b_i for two pairs of unit vectors with equal
// angles, found as the null vector of K = Z1^T Z1 + Z2^T Z2 (paper, Appendix A.2).
Eigen::Vector4d quaternion_from_correspondences(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                                const Eigen::Vector3d& a2, const Eigen::Vector3d& b2);

}  // namespace lambdatwist
