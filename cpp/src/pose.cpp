#include <cmath>

#include "lambdatwist/pose.hpp"
#include "math/quaternion.hpp"

namespace lambdatwist {

void encode_pose(const CameraPose& pose, double out[kPoseDoubles]) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out[3 * r + c] = pose.R(r, c);
    const Eigen::Vector3d center = pose.center();
    for (int k = 0; k < 3; ++k) {
        out[9 + k] = pose.t(k);
        out[16 + k] = center(k);
    }
    for (int k = 0; k < 4; ++k) out[12 + k] = pose.q(k);
}

Eigen::Matrix3d quaternion_to_rotation(const Eigen::Vector4d& q) {
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    Eigen::Matrix3d R;
    R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
    return R;
}

static Eigen::Vector4d canonical(Eigen::Vector4d q) {
    const double n = q.norm();
    if (n > 0) q /= n;
    if (q(0) < 0) q = -q;
    return q;
}

// The solver's formula (math/quaternion.hpp), then normalised: R need not be orthonormal here.
Eigen::Vector4d rotation_to_quaternion(const Eigen::Matrix3d& R) {
    detail::Mat3 M;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) M(r, c) = R(r, c);
    const detail::Q4<double> q = detail::quaternion_from_rotation(M);
    return canonical(Eigen::Vector4d(q.v[0], q.v[1], q.v[2], q.v[3]));
}

// a = q b q* is linear in q:  a q - q b = Z q = 0  with  d = a - b,  s = a + b,
//   Z = [ 0  -d^T ]        (scalar part:  -d.v = 0,
//       [ d  [s]x ]         vector part:  w d + s x v = 0).
// Z is skew-symmetric of rank 2, so K = Z1^T Z1 + Z2^T Z2 = -(Z1^2 + Z2^2) is positive
// semi-definite with the one-dimensional null space q. For a rank-3 symmetric K the adjugate
// is c q q^T (c > 0), so q is the column of adj(K) with the largest diagonal entry.
static Eigen::Matrix4d skew_constraint(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d d = a - b, s = a + b;
    Eigen::Matrix4d Z;
    Z << 0, -d(0), -d(1), -d(2),  //
        d(0), 0, -s(2), s(1),     //
        d(1), s(2), 0, -s(0),     //
        d(2), -s(1), s(0), 0;
    return Z;
}

static double cofactor(const Eigen::Matrix4d& K, int row, int col) {
    int r[3], c[3];
    for (int i = 0, k = 0; i < 4; ++i)
        if (i != row) r[k++] = i;
    for (int j = 0, k = 0; j < 4; ++j)
        if (j != col) c[k++] = j;
    const double det = K(r[0], c[0]) * (K(r[1], c[1]) * K(r[2], c[2]) - K(r[1], c[2]) * K(r[2], c[1])) -
                       K(r[0], c[1]) * (K(r[1], c[0]) * K(r[2], c[2]) - K(r[1], c[2]) * K(r[2], c[0])) +
                       K(r[0], c[2]) * (K(r[1], c[0]) * K(r[2], c[1]) - K(r[1], c[1]) * K(r[2], c[0]));
    return ((row + col) & 1) ? -det : det;
}

Eigen::Vector4d quaternion_from_correspondences(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                                const Eigen::Vector3d& a2, const Eigen::Vector3d& b2) {
    const Eigen::Matrix4d Z1 = skew_constraint(a1, b1), Z2 = skew_constraint(a2, b2);
    const Eigen::Matrix4d K = -(Z1 * Z1 + Z2 * Z2);
    int best = 0;
    double best_value = -1;
    for (int i = 0; i < 4; ++i) {
        const double v = cofactor(K, i, i);
        if (v > best_value) best_value = v, best = i;
    }
    Eigen::Vector4d q;
    for (int j = 0; j < 4; ++j) q(j) = j == best ? best_value : cofactor(K, best, j);
    return canonical(q);
}

}  // namespace lambdatwist
