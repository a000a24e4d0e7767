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

// Relative size below which a configuration counts as exactly degenerate: sines of angles
// between bearings, distances between points relative to the largest, and the sine of the
// triangle's angle at x1. Exact data rounded to double sits near 1e-16, far below.
constexpr double kDegenerate = 1e-12;

bool all_finite(const Vector3d v[3]) {
    // One sum per vector: inf - inf and NaN both propagate to a non-finite result, and the
    // products by zero keep overflow out of the sum of finite values.
    double s = 0;
    for (int i = 0; i < 3; ++i) s += 0 * v[i](0) + 0 * v[i](1) + 0 * v[i](2);
    return s == 0;
}

// Unit bearing, robust to lengths whose square under- or overflows.
bool normalize_bearing(const Vector3d& y, Vector3d& out) {
    const double n2 = y.squaredNorm();
    if (n2 > DBL_MIN && n2 < DBL_MAX) {
        out = y / std::sqrt(n2);
        return true;
    }
    const double m = y.cwiseAbs().maxCoeff();
    if (!(m > 0)) return false;
    const Vector3d s = y / m;
    out = s / s.norm();
    return true;
}

// Validated, normalised problem. World points are rescaled by an exact power of two when
// their squared distances would leave the normal range; t is scaled back at the end.
struct Problem {
    Vector3d y[3];
    Vector3d x[3];
    double a12, a13, a23;
    double scale = 1.0;  // x_input = scale * x
};

P3PStatus prepare(const Vector3d bearings[3], const Vector3d points[3], Problem& pb) {
    if (!all_finite(bearings) || !all_finite(points)) return P3PStatus::non_finite_input;
    for (int i = 0; i < 3; ++i)
        if (!normalize_bearing(bearings[i], pb.y[i])) return P3PStatus::zero_bearing;
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (pb.y[i].dot(pb.y[j]) > 0 && pb.y[i].cross(pb.y[j]).squaredNorm() <= kDegenerate * kDegenerate)
                return P3PStatus::parallel_bearings;

    for (int i = 0; i < 3; ++i) pb.x[i] = points[i];
    Vector3d e12 = pb.x[0] - pb.x[1], e13 = pb.x[0] - pb.x[2], e23 = pb.x[1] - pb.x[2];
    pb.a12 = e12.squaredNorm(), pb.a13 = e13.squaredNorm(), pb.a23 = e23.squaredNorm();
    double amax = std::fmax(pb.a12, std::fmax(pb.a13, pb.a23));
    if (!(amax < 1e150 && amax > 1e-150)) {
        double m = 0;
        for (int i = 0; i < 3; ++i) m = std::fmax(m, pb.x[i].cwiseAbs().maxCoeff());
        if (!(m > 0)) return P3PStatus::coincident_points;
        int e;
        std::frexp(m, &e);
        pb.scale = std::ldexp(1.0, e);
        for (int i = 0; i < 3; ++i) pb.x[i] /= pb.scale;  // exact: a power of two
        e12 = pb.x[0] - pb.x[1], e13 = pb.x[0] - pb.x[2], e23 = pb.x[1] - pb.x[2];
        pb.a12 = e12.squaredNorm(), pb.a13 = e13.squaredNorm(), pb.a23 = e23.squaredNorm();
        amax = std::fmax(pb.a12, std::fmax(pb.a13, pb.a23));
    }
    const double amin = std::fmin(pb.a12, std::fmin(pb.a13, pb.a23));
    if (!(amin > kDegenerate * kDegenerate * amax)) return P3PStatus::coincident_points;
    if (!(e12.cross(e13).squaredNorm() > kDegenerate * kDegenerate * pb.a12 * pb.a13))
        return P3PStatus::collinear_points;
    return P3PStatus::ok;
}

// Orthonormal frame (columns) whose first axis is u and whose third is normal to u and v.
Matrix3d frame(const Vector3d& u, const Vector3d& v) {
    Matrix3d F;
    F.col(0) = u.normalized();
    F.col(2) = u.cross(v).normalized();
    F.col(1) = F.col(2).cross(F.col(0));
    return F;
}

double l1_distance(const Matrix3d& A, const Matrix3d& B) { return (A - B).cwiseAbs().sum(); }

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
    const Vector3d* x = pb.x;
    const double a12 = pb.a12, a13 = pb.a13, a23 = pb.a23;
    const double b12 = y[0].dot(y[1]), b13 = y[0].dot(y[2]), b23 = y[1].dot(y[2]);

    // Eqs. (5)-(6): D1 = a23 M12 - a12 M23, D2 = a23 M13 - a13 M23.
    Matrix3d D1, D2;
    D1 << a23, -a23 * b12, 0, -a23 * b12, a23 - a12, a12 * b23, 0, a12 * b23, -a12;
    D2 << a23, 0, -a23 * b13, 0, -a13, a13 * b23, -a23 * b13, a13 * b23, a23 - a13;

    // Eq. (10), corrected, expanded and divided by the common factor -a23 (the root is all we
    // need). s_ij = 1 - b_ij^2.
    const double s12 = 1 - b12 * b12, s13 = 1 - b13 * b13, s23 = 1 - b23 * b23;
    const double b123 = 2 * b12 * b13 * b23;
    const double c3 = a13 * (a23 * s13 - a13 * s23);
    const double c2 = -2 * a12 * a13 * s23 + a12 * a23 * s13 - a13 * a13 * s23 + a13 * a23 * (2 - b123) -
                      a23 * a23 * s13;
    const double c1 = -a12 * a12 * s23 - 2 * a12 * a13 * s23 + a12 * a23 * (2 - b123) + a13 * a23 * s12 -
                      a23 * a23 * s12;
    const double c0 = a12 * (a23 * s12 - a12 * s23);

    // D0 = D1 + gamma D2, or mu D1 + D2 when |c3| < |c0| (the reversed cubic in mu = 1/gamma
    // is the better conditioned one). The tau quadratic uses whichever of D1, D2 is farther
    // from D0: on the planes of D0, D1 = -gamma D2, so the other one would be ~0 there.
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
        const double g = root(c2 / c3, c1 / c3, c0 / c3);
        D0 = D1 + g * D2;
        Dq = std::fabs(g) <= 1 ? &D2 : &D1;
    } else {
        const double mu = root(c1 / c0, c2 / c0, c3 / c0);
        D0 = mu * D1 + D2;
        Dq = std::fabs(mu) <= 1 ? &D1 : &D2;
    }

    // Sect. 3.5-3.6: D0 = sigma_b v_b v_b^T + sigma_s v_s v_s^T with opposite signs, so
    // Lambda^T D0 Lambda = 0 is the pair of planes n+- . Lambda = 0 with
    // n+- = sqrt|sigma_b| v_b +- sqrt|sigma_s| v_s. (Written symmetrically, this needs no choice
    // of which eigenvalue goes under the division in s = sqrt(-sigma_2 / sigma_1).)
    const detail::Eig3x3Known0 eig = detail::eig3x3known0(D0);
    const double sb = std::sqrt(std::fabs(eig.sigma_big));
    const bool opposite = (eig.sigma_big > 0) != (eig.sigma_small > 0) && eig.sigma_small != 0;
    const double ss = opposite ? std::sqrt(std::fabs(eig.sigma_small)) : 0.0;
    Vector3d normals[2] = {sb * eig.v_big + ss * eig.v_small, sb * eig.v_big - ss * eig.v_small};
    const int num_planes = ss > 0 ? 2 : 1;  // a double plane would give every solution twice

    // World frame for the rotation, from the longest edge and the triangle's normal.
    const Vector3d e[3] = {x[0] - x[1], x[0] - x[2], x[1] - x[2]};
    const int primary = (a12 >= a13 && a12 >= a23) ? 0 : (a13 >= a23 ? 1 : 2);
    const int secondary = primary == 0 ? 1 : 0;
    const Matrix3d G = frame(e[primary], e[secondary]);
    const Vector3d x_sum = x[0] + x[1] + x[2];

    const double a[3] = {a12, a13, a23};
    const double a_sum = a12 + a13 + a23;
    int count = 0;
    for (int plane = 0; plane < num_planes; ++plane) {
        const Vector3d& n = normals[plane];
        // Solve the plane for its largest coefficient (the paper always takes lambda_1, whose
        // coefficient s e1 - e0 in Eq. 13 can vanish): Lambda = v0 + tau v1 with lambda_i = 1,
        // lambda_j = tau.
        const int k = (std::fabs(n(0)) >= std::fabs(n(1)) && std::fabs(n(0)) >= std::fabs(n(2)))
                          ? 0
                          : (std::fabs(n(1)) >= std::fabs(n(2)) ? 1 : 2);
        if (n(k) == 0) continue;
        const int i = k == 0 ? 1 : 0, j = k == 2 ? 1 : 2;
        Vector3d v0 = Vector3d::Zero(), v1 = Vector3d::Zero();
        v0(i) = 1, v0(k) = -n(i) / n(k);
        v1(j) = 1, v1(k) = -n(j) / n(k);
        // (v0 + tau v1)^T Dq (v0 + tau v1) = A tau^2 + 2 B tau + C = 0.
        const Vector3d Dv1 = *Dq * v1;
        const double A = v1.dot(Dv1), B = v0.dot(Dv1), C = v0.dot(*Dq * v0);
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
            if (!(tau > 0) || !std::isfinite(tau)) continue;
            Vector3d L = v0 + tau * v1;
            if (!(L(k) > 0)) continue;
            // Scale from Eq. (4): all three equations at once, in the accurate vector form.
            const double q_sum = (L(0) * y[0] - L(1) * y[1]).squaredNorm() +
                                 (L(0) * y[0] - L(2) * y[2]).squaredNorm() +
                                 (L(1) * y[1] - L(2) * y[2]).squaredNorm();
            L *= std::sqrt(a_sum / q_sum);
            detail::refine_lambda(y, a, L, options.refine_iterations);
            if (!(L(0) > 0 && L(1) > 0 && L(2) > 0)) continue;

            // Eqs. (17)-(21) with orthonormal frames: z_ij = lambda_i y_i - lambda_j y_j = R e_ij.
            const Vector3d z[3] = {L(0) * y[0] - L(1) * y[1], L(0) * y[0] - L(2) * y[2],
                                   L(1) * y[1] - L(2) * y[2]};
            const Matrix3d F = frame(z[primary], z[secondary]);
            CameraPose& pose = poses[count];
            pose.R = F * G.transpose();
            pose.t = (L(0) * y[0] + L(1) * y[1] + L(2) * y[2] - pose.R * x_sum) / 3.0;
            if (!std::isfinite(pose.R.sum() + pose.t.sum())) continue;
            bool duplicate = false;
            for (int m = 0; m < count; ++m) duplicate |= l1_distance(poses[m].R, pose.R) <= 1e-6;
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
