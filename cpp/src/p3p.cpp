// Lambda Twist P3P. Notation follows the paper: y_i unit bearings, x_i world points,
// a_ij = |x_i - x_j|^2, b_ij = y_i . y_j, Lambda = (lambda_1, lambda_2, lambda_3).
// Every formula here was re-derived; READING-NOTES.md lists where the printed text differs.
#include "lambdatwist/p3p.hpp"

#include <Eigen/Geometry>
#include <cfloat>
#include <cmath>

#include "cubic.hpp"
#include "eig3x3known0.hpp"
#include "lambda_refine.hpp"

namespace lambdatwist {

using Eigen::Matrix3d;
using Eigen::Vector3d;

const char* to_string(P3PStatus status) {
    switch (status) {
        case P3PStatus::ok: return "ok";
        case P3PStatus::no_solution: return "no_solution";
        case P3PStatus::non_finite_input: return "non_finite_input";
        case P3PStatus::zero_bearing: return "zero_bearing";
        case P3PStatus::parallel_bearings: return "parallel_bearings";
        case P3PStatus::coincident_points: return "coincident_points";
        case P3PStatus::collinear_points: return "collinear_points";
        case P3PStatus::invalid_argument: return "invalid_argument";
    }
    return "unknown";
}

namespace {

// Relative size below which a configuration counts as exactly degenerate: distances between
// points relative to the largest, and the sine of the triangle's angle at x1. Exact data
// rounded to double sits near 1e-16, far below.
constexpr double kDegenerate = 1e-12;
// Bearings whose cosine rounds to within 4 ulp of 1 (angle below ~3e-8 rad) are parallel.
constexpr double kParallelCosine = 1 - 4 * DBL_EPSILON;

bool all_finite(const Vector3d v[3]) {
    for (int i = 0; i < 3; ++i)
        if (!v[i].allFinite()) return false;
    return true;
}

// Validated, normalised problem. World points are rescaled by an exact power of two when their
// squared distances would leave the comfortable range; t is scaled back at the end.
struct Problem {
    Vector3d y[3];
    Vector3d x[3];
    Vector3d e[3];  // x1 - x2, x1 - x3, x2 - x3
    double a[3];    // a12, a13, a23
    double b[3];    // b12, b13, b23
    Vector3d normal;  // e[0] x e[1]: twice the triangle's area, oriented
    double scale = 1.0;  // x_input = scale * x
};

void set_points(Problem& pb) {
    pb.e[0] = pb.x[0] - pb.x[1], pb.e[1] = pb.x[0] - pb.x[2], pb.e[2] = pb.x[1] - pb.x[2];
    for (int k = 0; k < 3; ++k) pb.a[k] = pb.e[k].squaredNorm();
}

// The checks are arranged so that the common case costs a few comparisons: a NaN or an
// infinity anywhere makes one of the range tests below fail, and only then is the input
// examined value by value.
P3PStatus prepare(const Vector3d bearings[3], const Vector3d points[3], Problem& pb) {
    for (int i = 0; i < 3; ++i) {
        const double n2 = bearings[i].squaredNorm();
        if (n2 > DBL_MIN && n2 < DBL_MAX) {
            pb.y[i] = bearings[i] * (1 / std::sqrt(n2));
            continue;
        }
        if (!all_finite(bearings) || !all_finite(points)) return P3PStatus::non_finite_input;
        const double m = bearings[i].cwiseAbs().maxCoeff();  // tiny or huge: rescale first
        if (!(m > 0)) return P3PStatus::zero_bearing;
        pb.y[i] = (bearings[i] / m).normalized();
    }
    for (int i = 0; i < 3; ++i) pb.x[i] = points[i];
    set_points(pb);
    if (!(pb.a[0] < 1e150 && pb.a[1] < 1e150 && pb.a[2] < 1e150 && pb.a[0] + pb.a[1] + pb.a[2] > 1e-150)) {
        if (!all_finite(points)) return P3PStatus::non_finite_input;
        double m = 0;
        for (int i = 0; i < 3; ++i) m = std::fmax(m, pb.x[i].cwiseAbs().maxCoeff());
        if (!(m > 0)) return P3PStatus::coincident_points;
        int e;
        std::frexp(m, &e);
        pb.scale = std::ldexp(1.0, e);
        for (int i = 0; i < 3; ++i) pb.x[i] /= pb.scale;  // exact: a power of two
        set_points(pb);
    }
    pb.b[0] = pb.y[0].dot(pb.y[1]), pb.b[1] = pb.y[0].dot(pb.y[2]), pb.b[2] = pb.y[1].dot(pb.y[2]);
    if (pb.b[0] > kParallelCosine || pb.b[1] > kParallelCosine || pb.b[2] > kParallelCosine)
        return P3PStatus::parallel_bearings;
    const double amax = std::fmax(pb.a[0], std::fmax(pb.a[1], pb.a[2]));
    const double amin = std::fmin(pb.a[0], std::fmin(pb.a[1], pb.a[2]));
    if (!(amin > kDegenerate * kDegenerate * amax)) return P3PStatus::coincident_points;
    pb.normal = pb.e[0].cross(pb.e[1]);
    if (!(pb.normal.squaredNorm() > kDegenerate * kDegenerate * pb.a[0] * pb.a[1])) return P3PStatus::collinear_points;
    return P3PStatus::ok;
}

// Index of the largest |v_k|.
int argmax_abs(const Vector3d& v) {
    const double a0 = std::fabs(v(0)), a1 = std::fabs(v(1)), a2 = std::fabs(v(2));
    return (a0 >= a1 && a0 >= a2) ? 0 : (a1 >= a2 ? 1 : 2);
}

}  // namespace

P3PStatus check_p3p_input(const Vector3d bearings[3], const Vector3d points[3]) {
    Problem pb;
    return prepare(bearings, points, pb);
}

int p3p(const Vector3d bearings[3], const Vector3d points[3], CameraPose poses[4], P3PStatus* status) {
    return p3p(bearings, points, poses, P3POptions(), status);
}

int p3p(const Vector3d bearings[3], const Vector3d points[3], CameraPose poses[4], const P3POptions& options,
        P3PStatus* status) {
    Problem pb;
    const P3PStatus input = prepare(bearings, points, pb);
    if (input != P3PStatus::ok) {
        if (status) *status = input;
        return 0;
    }
    const Vector3d* y = pb.y;
    const double a12 = pb.a[0], a13 = pb.a[1], a23 = pb.a[2];
    const double b12 = pb.b[0], b13 = pb.b[1], b23 = pb.b[2];

    // Eqs. (5)-(6): D1 = a23 M12 - a12 M23, D2 = a23 M13 - a13 M23.
    Matrix3d D1, D2;
    D1 << a23, -a23 * b12, 0, -a23 * b12, a23 - a12, a12 * b23, 0, a12 * b23, -a12;
    D2 << a23, 0, -a23 * b13, 0, -a13, a13 * b23, -a23 * b13, a13 * b23, a23 - a13;

    // Eq. (10), corrected, expanded and divided by the common factor -a23 (only the root is
    // needed). s_ij = 1 - b_ij^2.
    const double s12 = 1 - b12 * b12, s13 = 1 - b13 * b13, s23 = 1 - b23 * b23;
    const double t123 = 2 - 2 * b12 * b13 * b23;
    const double c3 = a13 * (a23 * s13 - a13 * s23);
    const double c2 = a12 * (a23 * s13 - 2 * a13 * s23) + a13 * (a23 * t123 - a13 * s23) - a23 * a23 * s13;
    const double c1 = a12 * (a23 * t123 - a12 * s23 - 2 * a13 * s23) + a23 * (a13 * s12 - a23 * s12);
    const double c0 = a12 * (a23 * s12 - a12 * s23);

    // D0 = D1 + gamma D2, or mu D1 + D2 when |c3| < |c0| (the reversed cubic in mu = 1/gamma is
    // the better conditioned one). The tau quadratic uses whichever of D1, D2 is farther from
    // D0: on the planes of D0, D1 = -gamma D2, so the nearer one nearly vanishes there.
    Matrix3d D0;
    const Matrix3d* Dq;
    auto root = [&](double a, double b, double c) {
        return options.cubic == CubicRootMethod::closed_form ? detail::cubic_root_closed_form(a, b, c)
                                                             : detail::cubic_root_newton(a, b, c);
    };
    if (c3 == 0) {
        D0 = D2, Dq = &D1;
    } else if (c0 == 0) {
        D0 = D1, Dq = &D2;
    } else if (std::fabs(c3) >= std::fabs(c0)) {
        const double inv = 1 / c3;
        const double g = root(c2 * inv, c1 * inv, c0 * inv);
        D0 = D1 + g * D2;
        Dq = std::fabs(g) <= 1 ? &D2 : &D1;
    } else {
        const double inv = 1 / c0;
        const double mu = root(c1 * inv, c2 * inv, c3 * inv);
        D0 = mu * D1 + D2;
        Dq = std::fabs(mu) <= 1 ? &D1 : &D2;
    }
    const Matrix3d& D = *Dq;

    // Sect. 3.5-3.6: D0 = sigma_b v_b v_b^T + sigma_s v_s v_s^T with opposite signs, so
    // Lambda^T D0 Lambda = 0 is the pair of planes n+- . Lambda = 0 with
    // n+- = sqrt|sigma_b| v_b +- sqrt|sigma_s| v_s. (Written symmetrically, this needs no choice
    // of which eigenvalue goes under the division in s = sqrt(-sigma_2 / sigma_1).)
    const detail::Eig3x3Known0 eig = detail::eig3x3known0(D0);
    const bool opposite = (eig.sigma_big > 0) != (eig.sigma_small > 0) && eig.sigma_small != 0;
    const double ratio = opposite ? std::sqrt(eig.sigma_small / -eig.sigma_big) : 0.0;
    const Vector3d normals[2] = {eig.v_big + ratio * eig.v_small, eig.v_big - ratio * eig.v_small};
    const int num_planes = ratio > 0 ? 2 : 1;  // a double plane would give every solution twice

    // Rotation from orthonormal frames (Eqs. 17-21 made exactly orthogonal): the world frame
    // G has the longest edge as first axis and the triangle's normal as third. The camera frame
    // is built from the same edges z_ij = lambda_i y_i - lambda_j y_j = R e_ij, whose lengths
    // |e_ij| and |e_p x e_s| are known here, so no square root is needed per pose.
    const int primary = (a12 >= a13 && a12 >= a23) ? 0 : (a13 >= a23 ? 1 : 2);
    const int secondary = primary == 0 ? 1 : 0;
    // Any two edges span the triangle: |e_p x e_s| = |e12 x e13| for every pair.
    const Vector3d g3 = pb.e[primary].cross(pb.e[secondary]);
    const double inv_len_p = 1 / std::sqrt(pb.a[primary]);
    const double inv_len_n = 1 / std::sqrt(g3.squaredNorm());
    Matrix3d G;
    G.col(0) = pb.e[primary] * inv_len_p;
    G.col(2) = g3 * inv_len_n;
    G.col(1) = G.col(2).cross(G.col(0));
    const Vector3d x_sum = pb.x[0] + pb.x[1] + pb.x[2];

    int count = 0;
    for (int plane = 0; plane < num_planes; ++plane) {
        const Vector3d& n = normals[plane];
        // Solve the plane for its largest coefficient (the paper always takes lambda_1, whose
        // coefficient s e1 - e0 in Eq. 13 can vanish): lambda_i = 1, lambda_j = tau,
        // lambda_k = alpha + beta tau.
        const int k = argmax_abs(n);
        if (n(k) == 0) continue;
        const int i = k == 0 ? 1 : 0, j = k == 2 ? 1 : 2;
        const double alpha = -n(i) / n(k), beta = -n(j) / n(k);
        // (v0 + tau v1)^T D (v0 + tau v1) = A tau^2 + 2 B tau + C with v0 = e_i + alpha e_k,
        // v1 = e_j + beta e_k.
        const double A = D(j, j) + beta * (2 * D(j, k) + beta * D(k, k));
        const double B = D(i, j) + alpha * D(k, j) + beta * (D(i, k) + alpha * D(k, k));
        const double C = D(i, i) + alpha * (2 * D(i, k) + alpha * D(k, k));
        double disc = B * B - A * C;
        if (disc < 0) {
            if (disc < -1e-12 * (B * B + std::fabs(A * C))) continue;  // complex pair
            disc = 0;  // a double root pushed below zero by rounding: keep it, once
        }
        double taus[2];
        int num_taus;
        if (disc == 0) {
            taus[0] = -B / A, num_taus = 1;
        } else {
            const double qq = -(B + std::copysign(std::sqrt(disc), B));
            taus[0] = qq / A, taus[1] = C / qq, num_taus = 2;
        }
        for (int r = 0; r < num_taus; ++r) {
            const double tau = taus[r];
            if (!(tau > 0 && tau < DBL_MAX)) continue;
            Vector3d L;
            L(i) = 1, L(j) = tau, L(k) = alpha + beta * tau;
            if (!(L(k) > 0)) continue;
            // Scale from Eq. (4), all three equations at once: sum_ij |l_i y_i - l_j y_j|^2 = sum a_ij.
            const double q_sum = L(0) * (L(0) - 2 * b12 * L(1)) + L(1) * L(1) + L(0) * (L(0) - 2 * b13 * L(2)) +
                                 L(2) * L(2) + L(1) * (L(1) - 2 * b23 * L(2)) + L(2) * L(2);
            L *= std::sqrt((a12 + a13 + a23) / q_sum);
            const detail::LambdaResidual res = detail::refine_lambda(y, pb.a, L, options.refine_iterations);
            if (!(L(0) > 0 && L(1) > 0 && L(2) > 0)) continue;

            const Vector3d* z[3] = {&res.z12, &res.z13, &res.z23};
            const Vector3d f1 = *z[primary] * inv_len_p;
            const Vector3d f3 = z[primary]->cross(*z[secondary]) * inv_len_n;
            Matrix3d F;
            F.col(0) = f1, F.col(1) = f3.cross(f1), F.col(2) = f3;
            CameraPose& pose = poses[count];
            pose.R.noalias() = F * G.transpose();
            pose.t = (L(0) * y[0] + L(1) * y[1] + L(2) * y[2] - pose.R * x_sum) * (1.0 / 3.0);
            if (!(std::isfinite(pose.R.sum() + pose.t.sum()))) continue;
            bool duplicate = false;
            for (int m = 0; m < count; ++m) duplicate |= (poses[m].R - pose.R).cwiseAbs().sum() <= 1e-6;
            if (duplicate) continue;
            pose.q = options.quaternion == QuaternionMethod::from_rotation
                         ? rotation_to_quaternion(pose.R)
                         : quaternion_from_correspondences(F.col(0), G.col(0), F.col(2), G.col(2));
            pose.t *= pb.scale;
            ++count;
        }
    }
    if (status) *status = count > 0 ? P3PStatus::ok : P3PStatus::no_solution;
    return count;
}

int p3p(const std::vector<Vector3d>& bearings, const std::vector<Vector3d>& points,
        std::vector<CameraPose>* output, P3PStatus* status) {
    output->clear();
    if (bearings.size() != 3 || points.size() != 3) {
        if (status) *status = P3PStatus::invalid_argument;
        return 0;
    }
    CameraPose poses[4];
    const int n = p3p(bearings.data(), points.data(), poses, status);
    output->assign(poses, poses + n);
    return n;
}

}  // namespace lambdatwist
