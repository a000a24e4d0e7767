// Lambda Twist P3P. Notation follows the paper: y_i unit bearings, x_i world points,
// a_ij = |x_i - x_j|^2, b_ij = y_i . y_j, Lambda = (lambda_1, lambda_2, lambda_3).
// The formulas are the paper's, re-derived; where the printed paper differs (Eq. 10's c1/c2,
// Alg. 2 lines 11-12), the comment at the formula says how. tests/native/test_building_blocks.cpp
// checks each step against an independent computation.
#include "lambdatwist/p3p.hpp"

#include <Eigen/Geometry>
#include <cfloat>
#include <cmath>

#include "p3p/cubic.hpp"
#include "p3p/eig3x3known0.hpp"
#include "math/vec3.hpp"
#include "p3p/candidate_lanes.hpp"
#include "p3p/lambda_refine.hpp"
#include "p3p/p3p_common.hpp"
#include "p3p/p3p_steps.hpp"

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

using detail::inv_sqrt_near_one;
using detail::kDegenerate;
using detail::kParallelCosine;
using detail::Mat3;
using detail::Vec3;

bool all_finite(const Vector3d v[3]) {
    for (int i = 0; i < 3; ++i)
        if (!v[i].allFinite()) return false;
    return true;
}

// Validated, normalised problem. World points are rescaled by an exact power of two when their
// squared distances would leave the comfortable range; t is scaled back at the end.
struct Problem {
    Vec3 y[3];
    Vec3 x[3];
    Vec3 e[3];            // x1 - x2, x1 - x3, x2 - x3
    double a[3];          // a12, a13, a23
    double ia[3];         // 1 / a
    double ap[3], bp[3];  // a and b of the pencil's labelling (shortest edge first)
    int order[3];         // pencil label k is point order[k]
    int shortest;
    double b[3];   // b12, b13, b23
    double scale;  // x_input = scale * x
    double xmax2;  // largest |x_i|^2 of the (scaled) points
    double amax;   // largest squared distance between them
    bool wide;     // a far point beside near ones (lambda_refine.hpp, wide_spread)
};

LAMBDATWIST_INLINE void set_points(Problem& pb) {
    pb.e[0] = pb.x[0] - pb.x[1], pb.e[1] = pb.x[0] - pb.x[2], pb.e[2] = pb.x[1] - pb.x[2];
    for (int k = 0; k < 3; ++k) pb.a[k] = detail::norm2(pb.e[k]);
}

// The pencil's labelling: the shortest edge as x1 x2 (a12). Why: the pencil D1 + gamma D2
// (Eqs. 5-6) eliminates the conic of x2 x3. When the point off the shortest edge is far from the
// other two (edges 12 and 13 long, 23 short: a far landmark beside a near marker), the conics of
// 12 and 13 are nearly one and all three degenerate members crowd in at gamma = -1, where
// D1 - D2 cancels: the cubic's root comes with sqrt(eps)-sized errors and the planes miss the
// solutions (such triples would come back no_solution). With that point as x3, the crowd sits at
// mu = 1/gamma = 0 instead, where the reversed cubic resolves it to rounding. Only the pencil
// (a, b for the cubic, the planes and tau) is relabelled: each candidate's Lambda is put back in
// the caller's order, so the data, refinement and frames keep it (cheaper than moving the points;
// docs/benchmarks.md, "P3P solver: hard geometry").
LAMBDATWIST_INLINE void relabel(Problem& pb) {
    const int shortest = detail::index_of_first_max3(-pb.a[0], -pb.a[1], -pb.a[2]);  // the first smallest
    static constexpr int kOrder[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}};           // for a12, a13, a23 shortest
    static constexpr int kEdge[3][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}};  // pencil edge k is edge kEdge[.][k]
    pb.shortest = shortest;
    for (int k = 0; k < 3; ++k) {
        pb.order[k] = kOrder[shortest][k];
        pb.ap[k] = pb.a[kEdge[shortest][k]], pb.bp[k] = pb.b[kEdge[shortest][k]];
        pb.ia[k] = 1 / pb.a[k];
    }
}

// The checks are arranged so that the common case costs a few comparisons: a NaN or an
// infinity anywhere makes one of the range tests fail, and only then is the input examined
// value by value.
LAMBDATWIST_INLINE P3PStatus prepare(const Vector3d bearings[3], const Vector3d points[3], Problem& pb) {
    for (int i = 0; i < 3; ++i) {
        const Vec3 b = detail::vec3(bearings[i]);
        const double n2 = detail::norm2(b);
        if (n2 > DBL_MIN && n2 < DBL_MAX) {
            pb.y[i] = b * inv_sqrt_near_one(n2);  // unit bearings (the common case) skip the root
            continue;
        }
        if (!all_finite(bearings) || !all_finite(points)) return P3PStatus::non_finite_input;
        const double m = bearings[i].cwiseAbs().maxCoeff();  // tiny or huge: rescale first
        if (!(m > 0)) return P3PStatus::zero_bearing;
        pb.y[i] = detail::normalized(b * (1 / m));
    }
    for (int i = 0; i < 3; ++i) pb.x[i] = detail::vec3(points[i]);
    pb.scale = 1;
    set_points(pb);
    if (!(pb.a[0] < 1e150 && pb.a[1] < 1e150 && pb.a[2] < 1e150 && pb.a[0] + pb.a[1] + pb.a[2] > 1e-150)) {
        if (!all_finite(points)) return P3PStatus::non_finite_input;
        double m = 0;
        for (int i = 0; i < 3; ++i) m = std::fmax(m, points[i].cwiseAbs().maxCoeff());
        if (!(m > 0)) return P3PStatus::coincident_points;
        int e;
        std::frexp(m, &e);
        pb.scale = std::ldexp(1.0, e);
        for (int i = 0; i < 3; ++i) pb.x[i] = pb.x[i] * (1 / pb.scale);  // exact: a power of two
        set_points(pb);
    }
    pb.b[0] = dot(pb.y[0], pb.y[1]), pb.b[1] = dot(pb.y[0], pb.y[2]), pb.b[2] = dot(pb.y[1], pb.y[2]);
    if (pb.b[0] > kParallelCosine || pb.b[1] > kParallelCosine || pb.b[2] > kParallelCosine)
        return P3PStatus::parallel_bearings;
    const double* a = pb.a;  // all finite and positive here
    // Largest and smallest by maxsd/minsd: the same values as any order of comparisons, since
    // the a_ij are finite and non-negative here.
    const double amax = detail::max2(detail::max2(a[0], a[1]), a[2]);
    const double amin = detail::min2(detail::min2(a[0], a[1]), a[2]);
    if (!(amin > kDegenerate * kDegenerate * amax)) return P3PStatus::coincident_points;
    // Two points closer than 1e-9 of their coordinates' magnitude (~10^7 ulps; e.g. 1e-25 apart
    // at 1e-13) leave the pose at the rounding level: coincident too.
    const double n0 = detail::norm2(pb.x[0]), n1 = detail::norm2(pb.x[1]), n2 = detail::norm2(pb.x[2]);
    const double xmax2 = detail::max2(detail::max2(n0, n1), n2);  // largest |x_i|^2 (finite here)
    if (!(amin > 1e-18 * xmax2)) return P3PStatus::coincident_points;
    pb.xmax2 = xmax2;
    pb.amax = amax;
    pb.wide = detail::wide_spread(amax, amin);
    if (!(detail::norm2(cross(pb.e[0], pb.e[1])) > kDegenerate * kDegenerate * pb.a[0] * pb.a[1]))
        return P3PStatus::collinear_points;
    return P3PStatus::ok;  // relabel() is the solver's next step; check_p3p_input and prepare_flat stop here
}

// Index of the largest |v_k|.
int argmax_abs(const Vec3& v) { return detail::index_of_first_max3(std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])); }

}  // namespace

P3PStatus check_p3p_input(const Vector3d bearings[3], const Vector3d points[3]) {
    Problem pb;
    return prepare(bearings, points, pb);
}

namespace detail {
LAMBDATWIST_COLD P3PStatus prepare_flat(const double y9[9], const double x9[9], double y_out[9], double x_out[9],
                                        double* scale) {
    Vector3d bearings[3], points[3];
    for (int i = 0; i < 3; ++i) {
        bearings[i] = Vector3d(y9[3 * i], y9[3 * i + 1], y9[3 * i + 2]);
        points[i] = Vector3d(x9[3 * i], x9[3 * i + 1], x9[3 * i + 2]);
    }
    Problem pb;
    const P3PStatus status = prepare(bearings, points, pb);
    if (status != P3PStatus::ok) return status;
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) y_out[3 * i + c] = pb.y[i][c], x_out[3 * i + c] = pb.x[i][c];
    *scale = pb.scale;
    return status;
}
}  // namespace detail

int p3p(const Vector3d bearings[3], const Vector3d points[3], CameraPose poses[4], P3PStatus* status) {
#if LAMBDATWIST_P3P_VIA_LANES
    return detail::p3p_via_lanes(bearings, points, poses, status);
#else
    return p3p(bearings, points, poses, P3POptions(), status);
#endif
}

int p3p(const Vector3d bearings[3], const Vector3d points[3], CameraPose poses[4], const P3POptions& options,
        P3PStatus* status) {
    Problem pb;
    const P3PStatus input = prepare(bearings, points, pb);
    if (input != P3PStatus::ok) {
        if (status) *status = input;
        return 0;
    }
    relabel(pb);
    const Vec3* y = pb.y;
    const double a12 = pb.a[0], a13 = pb.a[1], a23 = pb.a[2];
    const double pa12 = pb.ap[0], pa13 = pb.ap[1], pa23 = pb.ap[2];  // the pencil's labelling
    const double pb12 = pb.bp[0], pb13 = pb.bp[1], pb23 = pb.bp[2];

    // Eqs. (5)-(10): the two conics and the cubic det(D1 + gamma D2) = 0.
    Mat3 D1, D2;
    detail::conic_matrices(pb.ap, pb.bp, D1, D2);
    double cc[4];
    detail::cubic_coefficients(pb.ap, pb.bp, cc);
    const double c0 = cc[0], c3 = cc[3];

    // D0 = D1 + gamma D2, or mu D1 + D2 when |c3| < |c0| (the reversed cubic in mu = 1/gamma is
    // the better conditioned one). The tau quadratic uses whichever of D1, D2 is farther from
    // D0: on the planes of D0, D1 = -gamma D2, so the nearer one nearly vanishes there.
    // D0 = unit + w * scaled: D1 + w D2 or D2 + w D1 (the same values as w1 D1 + w2 D2 with one
    // of w1, w2 equal to 1: 1 x is x, and a sum does not depend on its order).
    const Mat3* const D2_or_D1[2] = {&D2, &D1};
    int f = 1;  // unit = D2_or_D1[f]
    double w = 0;
    bool quadratic_on_d1 = false;
    auto root = [&](double a, double b, double c) {
        return options.cubic == CubicRootMethod::closed_form ? detail::cubic_root_closed_form(a, b, c)
                                                             : detail::cubic_root_newton(a, b, c);
    };
    if (c3 == 0) {
        f = 0, quadratic_on_d1 = true;  // D0 = D2
    } else if (c0 == 0) {
        f = 1;  // D0 = D1
    } else {
        // Forward: D0 = D1 + w D2, w = root(c2/c3, c1/c3, c0/c3); reversed: D0 = D2 + w D1,
        // w = root(c1/c0, c2/c0, c3/c0). The choice is data (unpredictable), so it is made by
        // indexing, not by a branch.
        const bool forward = std::fabs(c3) >= std::fabs(c0);
        f = forward;
        const double inv = 1 / cc[3 * f];
        const double r = root(cc[1 + f] * inv, cc[2 - f] * inv, cc[3 - 3 * f] * inv);
        w = r;
        const bool big = std::fabs(r) > 1, small = std::fabs(r) <= 1;
        quadratic_on_d1 = (forward & big) | (!forward & small);
    }
    Mat3 D0;
    const Mat3& unit = *D2_or_D1[f];
    const Mat3& scaled = *D2_or_D1[1 - f];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) D0(r, c) = unit(r, c) + w * scaled(r, c);
    const Mat3* Dq = D2_or_D1[quadratic_on_d1];  // the tau quadratic's conic, read in place
    // Balanced unknowns where the depths differ by orders of magnitude (a far point beside near
    // ones: lambda_far / lambda_near up to 1e4 and more): with Lambda = S mu, S = diag(s_i),
    // the planes and the tau quadratic are solved in mu, on S D0 S and S D S (the cubic is the
    // same, det(S D0 S) = det(S)^2 det D0). Unbalanced, a plane's coefficient of lambda_far is
    // 1e-4 of the others and carries that much less precision: the close pair of solutions on it
    // turns complex (narrow-far data: samples with no_solution). s_i = sqrt(min_j a_ij), the
    // shortest edge at x_i, estimates lambda_i's scale; used only when the s_i^2 spread past 1e4
    // (never in generic data), s = 1 otherwise.
    const double balance[3] = {detail::min2(pa12, pa13), detail::min2(pa12, pa23), detail::min2(pa13, pa23)};
    const double bmax = detail::max2(detail::max2(balance[0], balance[1]), balance[2]);
    double s[3] = {1, 1, 1};
    Mat3 Dbalanced;
    if (bmax > 1e4 * detail::min2(detail::min2(balance[0], balance[1]), balance[2])) {
        for (int k = 0; k < 3; ++k) s[k] = std::sqrt(balance[k] / bmax);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) {
                const double src = s[r] * s[c];
                D0(r, c) = D0(r, c) * src;
                Dbalanced(r, c) = (*Dq)(r, c) * src;
            }
        Dq = &Dbalanced;
    }
    const Mat3& D = *Dq;

    // Sect. 3.5-3.6: Lambda^T D0 Lambda = 0 is a pair of planes n . Lambda = 0. The paper finds
    // them from the eigen-decomposition D0 = sigma_b v_b v_b^T + sigma_s v_s v_s^T (signs
    // opposite): n+- = v_b +- sqrt(-sigma_s / sigma_b) v_s (written so that no choice is needed
    // of which eigenvalue goes under the division in s = sqrt(-sigma_2 / sigma_1)). The default
    // reads them off D0's adjugate instead (same planes, one square root; see p3p_steps.hpp).
    // Same-sign eigenvalues mean a complex pair of planes: the conics then meet in no real
    // point (when a real solution exists every real root of the cubic gives real planes), so
    // there is no pose. A same-sign sigma_small at rounding level is a double plane.
    Vec3 normals[2];
    int num_planes;
    if (options.planes == PlaneMethod::adjugate) {
        num_planes = detail::split_degenerate_conic(D0, normals);
    } else {
        const detail::Eig3x3Known0 eig = detail::eig3x3known0(D0);
        const double sigma_ratio = eig.sigma_small / -eig.sigma_big;  // >= 0 for opposite signs
        const double ratio = sigma_ratio > 0 ? std::sqrt(sigma_ratio) : 0.0;
        normals[0] = eig.v_big + eig.v_small * ratio, normals[1] = eig.v_big - eig.v_small * ratio;
        num_planes = !(sigma_ratio >= -1e-12) ? 0 : (ratio > 0 ? 2 : 1);
    }
    if (num_planes == 0) {
        if (status) *status = P3PStatus::no_solution;
        return 0;
    }

    // Rotation from orthonormal frames (Eqs. 17-21 made exactly orthogonal). The world frame G
    // has the longest edge as first axis and the triangle's normal as third. The camera frame F
    // is built the same way from z_ij = lambda_i y_i - lambda_j y_j = R e_ij, whose lengths are
    // known here, so each pose needs no square root.
    const int primary = detail::index_of_first_max3(a12, a13, a23);
    // The second edge is the shortest: for a thin triangle (a far point) long x short is the
    // well-conditioned normal, where two long edges are nearly parallel.
    const int secondary = pb.shortest != primary ? pb.shortest : (primary == 0 ? 1 : 0);
    const Vec3 g3 = cross(pb.e[primary], pb.e[secondary]);
    const double area2 = detail::norm2(g3);
    const double inv_len_p = 1 / std::sqrt(pb.a[primary]);
    const double inv_a_p = inv_len_p * inv_len_p;
    const double inv_len_n = 1 / std::sqrt(area2);
    Vec3 G[3];  // columns
    G[0] = pb.e[primary] * inv_len_p;
    G[2] = g3 * inv_len_n;
    G[2] = detail::normalized(G[2] - G[0] * dot(G[2], G[0]));  // exactly normal to G[0] (thin triangles)
    G[1] = cross(G[2], G[0]);
    const Vec3 x_sum = pb.x[0] + pb.x[1] + pb.x[2];
    const double a_sum = a12 + a13 + a23;
    const double xmax2 = pb.xmax2, amax = pb.amax;

    // How far A, B, C of the tau quadratics may be off, as a factor on the 1e-12 rounding bound
    // of real_quadratic_roots (p3p_steps.hpp): for two nearly equal planes (sin^2 of their angle
    // small) the adjugate split divides D0's errors by that sine, and a spread of edge lengths
    // (amin/amax small) brings cancellation into the cubic's coefficients, so a near-tangent
    // plane's pair of close solutions turns complex. Such a pair's mean is still a start
    // beside them for Newton (which also splits the pair, lambda_refine.hpp). A double plane
    // gives its pair unless it is strongly complex. Without the looseness near-degenerate data
    // loses poses; with it a complex pair goes to Newton only rarely on generic data, and
    // Newton then drops it (docs/benchmarks.md, "P3P solver: hard geometry"). looseness = sin^2
    // (amin / amax) = loose_num / loose_den (pa12 is the shortest edge), worked out only once a
    // plane's discriminant is negative but not strongly complex (the only case where
    // real_quadratic_roots reads it: a strongly complex pair is rejected whatever its looseness,
    // p3p_steps.hpp, and on generic data most complex pairs are strongly complex).
    double loose_num = 0, loose_den = 1;
    bool loose_known = num_planes != 2;  // a double plane: looseness 0
    Vec3 candidates[4];                  // two planes, two roots of tau each
    int num_candidates = 0;
    for (int plane = 0; plane < num_planes; ++plane) {
        const Vec3& n = normals[plane];
        // Solve the plane for its largest coefficient (the paper always takes lambda_1, whose
        // coefficient s e1 - e0 in Eq. 13 can vanish): lambda_i = 1, lambda_j = tau,
        // lambda_k = alpha + beta tau.
        const int k = argmax_abs(n);
        if (n[k] == 0) continue;
        const int i = k == 0, j = 2 - (k >> 1);  // (1, 2), (0, 2) or (0, 1): arithmetic, no branch
        const double inv_nk = -1 / n[k];
        const double alpha = n[i] * inv_nk, beta = n[j] * inv_nk;
        // (v0 + tau v1)^T D (v0 + tau v1) = A tau^2 + 2 B tau + C with v0 = e_i + alpha e_k,
        // v1 = e_j + beta e_k.
        const double A = D(j, j) + beta * (2 * D(j, k) + beta * D(k, k));
        const double B = D(i, j) + alpha * D(k, j) + beta * (D(i, k) + alpha * D(k, k));
        const double C = D(i, i) + alpha * (2 * D(i, k) + alpha * D(k, k));
        double taus[2];
        if (!loose_known && detail::reads_looseness(A, B, C)) {
            loose_num = detail::norm2(cross(normals[0], normals[1])) * pa12;
            loose_den = detail::norm2(normals[0]) * detail::norm2(normals[1]) * amax;
            loose_known = true;
        }
        const int num_taus = detail::real_quadratic_roots(A, B, C, taus, loose_num, loose_den);
        for (int r = 0; r < num_taus; ++r) {
            const double tau = taus[r];
            if (!(tau > 0 && tau < DBL_MAX)) continue;
            Vec3 L;
            L[i] = 1, L[j] = tau, L[k] = alpha + beta * tau;  // mu
            if (!(L[k] > 0)) continue;
            const Vec3 Lp = {{L[0] * s[0], L[1] * s[1], L[2] * s[2]}};  // Lambda = S mu, pencil labels
            // Scale from Eq. (4), all three at once: sum_ij |l_i y_i - l_j y_j|^2 = sum_ij a_ij.
            const double q_sum = 2 * (Lp[0] * Lp[0] + Lp[1] * Lp[1] + Lp[2] * Lp[2]) -
                                 2 * (pb12 * Lp[0] * Lp[1] + pb13 * Lp[0] * Lp[2] + pb23 * Lp[1] * Lp[2]);
            const double scale = std::sqrt(a_sum / q_sum);
            Vec3& Lc = candidates[num_candidates++];
            Lc[pb.order[0]] = Lp[0] * scale, Lc[pb.order[1]] = Lp[1] * scale, Lc[pb.order[2]] = Lp[2] * scale;
        }
    }
    // Each candidate root refined and made a pose, after all are found: the chains of roots and
    // divisions that scale the candidates overlap then, instead of waiting on the previous pose.
    // Two candidates at a time in two float64 lanes on x86-64 (lanes.hpp says where and why;
    // candidate_lanes.hpp: the same operations per lane, so the same bits); an odd last one, every
    // candidate under non-default refinement or quaternion options, and every one elsewhere, in
    // scalar code.
    Mat3 rotations[4];
    Vec3 translations[4], frame1[4], frame3[4];  // frame1, frame3: F's f1, f3, for the correspondences quaternion
    bool candidate[4];
    int c = 0;
#if LAMBDATWIST_CANDIDATE_LANES
    if (num_candidates >= 2 && options.refine_iterations == 5 && options.quaternion == QuaternionMethod::from_rotation)
        c = detail::candidate_pairs(pb.y, pb.x, pb.a, pb.ia, pb.b, pb.wide, primary, secondary, inv_len_p, inv_a_p,
                                    inv_len_n, G, x_sum, candidates, num_candidates, rotations, translations,
                                    candidate);
#endif
    detail::LambdaResidual residuals[4];
    for (int k = c; k < num_candidates; ++k)
        detail::refine_lambda(y, pb.x, pb.a, pb.ia, pb.b, candidates[k], options.refine_iterations, pb.wide,
                              residuals[k]);
    // Then each one's rotation and translation (again independent chains), and only then the
    // checks against the poses kept before it.
    for (; c < num_candidates; ++c) {
        const Vec3& L = candidates[c];
        const detail::LambdaResidual& res = residuals[c];
        candidate[c] = detail::is_solution_root(L, res.norm2);
        if (!candidate[c]) continue;
        candidate[c] =
            detail::candidate_pose(res.z[primary], res.z[secondary], res.r[primary], inv_len_p, inv_a_p, inv_len_n, G,
                                   y, L, x_sum, rotations[c], translations[c], frame1[c], frame3[c]);
    }
    int count = 0;
    int source[4];  // pose m is candidate source[m]
    for (int c = 0; c < num_candidates; ++c) {
        if (!candidate[c]) continue;
        const Vec3& L = candidates[c];
        const Mat3& R = rotations[c];
        const Vec3& t = translations[c];
        // Finite t means finite R: every R(row, .) enters t[row] times x_sum, and IEEE makes an
        // infinity or a NaN times anything (0 included), and any sum holding one, non-finite.
        if (!std::isfinite(t[0] + t[1] + t[2])) continue;
        bool duplicate = false;
        for (int m = 0; m < count && !duplicate; ++m) {
            // d below is a rounded sum of non-negative terms, so at least its first: where that
            // alone is above the bound (most pairs of distinct poses), the pair is not one.
            if (std::fabs(poses[m].R(0, 0) - R(0, 0)) > 1e-6) continue;
            double d = 0;
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 3; ++col) d += std::fabs(poses[m].R(row, col) - R(row, col));
            duplicate = d <= 1e-6;
        }
        if (duplicate) continue;
        // Near-boundary solutions (a point almost at the camera centre) and scenes far from
        // the origin relative to their size leave depths at the rounding level of R x + t:
        // there, check them on the pose as returned. Rare on real data.
        const double lmin = detail::min2(detail::min2(L[0], L[1]), L[2]);  // L finite and positive here
        if (lmin < 1e-3 * (L[0] + L[1] + L[2]) || xmax2 > 1e8 * amax) {
            bool clear = true;
            for (int i = 0; i < 3 && clear; ++i) {
                const Vec3 c = R * pb.x[i] + t;
                clear = dot(c, y[i]) > 1e-9 * (std::sqrt(xmax2) + std::sqrt(detail::norm2(t)));
            }
            if (!clear) continue;
        }
        const Vec3 t_out = t * pb.scale;
        if (pb.scale != 1) {
            // Rescaled input (coordinates near the ends of the double range): t may have
            // under- or overflowed on the way back, so check the depths on the caller's data.
            bool in_front = std::isfinite(t_out[0] + t_out[1] + t_out[2]);
            for (int i = 0; i < 3 && in_front; ++i) in_front = dot(R * detail::vec3(points[i]) + t_out, y[i]) > 0;
            if (!in_front) continue;
        }
        source[count] = c;
        CameraPose& pose = poses[count++];
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col) pose.R(row, col) = R(row, col);
        pose.t = detail::to_eigen(t_out);
        if (options.quaternion != QuaternionMethod::from_rotation)
            pose.q = quaternion_from_correspondences(detail::to_eigen(frame1[c]), detail::to_eigen(G[0]),
                                                     detail::to_eigen(frame3[c]), detail::to_eigen(G[2]));
    }
    // The quaternions after the loop: each is a chain of a root and a division at the end of its
    // candidate, and here the chains of all poses overlap.
    if (options.quaternion == QuaternionMethod::from_rotation) {
        int m = 0;
#if LAMBDATWIST_CANDIDATE_LANES
        for (; m + 1 < count; m += 2)
            detail::quaternion_pair(rotations[source[m]], rotations[source[m + 1]], poses[m].q, poses[m + 1].q);
#endif
        for (; m < count; ++m) {
            const detail::Q4<double> q = detail::quaternion_from_rotation(rotations[source[m]]);
            poses[m].q = Eigen::Vector4d(q.v[0], q.v[1], q.v[2], q.v[3]);
        }
    }
    if (status)
        *status = static_cast<P3PStatus>(
            detail::pick(count > 0, static_cast<int>(P3PStatus::ok), static_cast<int>(P3PStatus::no_solution)));
    return count;
}

int p3p(const std::vector<Vector3d>& bearings, const std::vector<Vector3d>& points, std::vector<CameraPose>* output,
        P3PStatus* status) {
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
