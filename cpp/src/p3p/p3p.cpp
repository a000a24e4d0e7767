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
#include "p3p/solve_steps.hpp"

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
    int shortest;
    double b[3];   // b12, b13, b23
    double scale;  // x_input = scale * x
    double xmax2;  // largest |x_i|^2 of the (scaled) points
    double amax;   // largest squared distance between them
    bool wide;     // a far point beside near ones (lambda_refine.hpp, wide_spread)
};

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
    pb.shortest = detail::choice_of_first_max3(-pb.a[0], -pb.a[1], -pb.a[2]);  // the first smallest
    detail::pencil_labels(pb.a, pb.b, pb.shortest, pb.ap, pb.bp);
    for (int k = 0; k < 3; ++k) pb.ia[k] = 1 / pb.a[k];
}

// The checks are arranged so that the common case costs a few comparisons: a NaN or an
// infinity anywhere makes one of the range tests fail, and only then is the input examined
// value by value.
LAMBDATWIST_INLINE P3PStatus prepare(const Vector3d bearings[3], const Vector3d points[3], Problem& pb) {
    for (int i = 0; i < 3; ++i) {
        const Vec3 b = detail::vec3(bearings[i]);
        const double n2 = detail::norm2(b);
        if (detail::bearing_in_range(n2)) {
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
    detail::triangle_edges(pb.x, pb.e, pb.a);
    if (!detail::points_in_range(pb.a)) {
        if (!all_finite(points)) return P3PStatus::non_finite_input;
        double m = 0;
        for (int i = 0; i < 3; ++i) m = std::fmax(m, points[i].cwiseAbs().maxCoeff());
        if (!(m > 0)) return P3PStatus::coincident_points;
        int e;
        std::frexp(m, &e);
        pb.scale = std::ldexp(1.0, e);
        for (int i = 0; i < 3; ++i) pb.x[i] = pb.x[i] * (1 / pb.scale);  // exact: a power of two
        detail::triangle_edges(pb.x, pb.e, pb.a);
    }
    detail::bearing_cosines(pb.y, pb.b);
    if (detail::parallel_bearings(pb.b)) return P3PStatus::parallel_bearings;
    const detail::Extent<double> extent = detail::triangle_extent(pb.a, pb.x);  // all finite here
    if (!detail::separated_points(extent)) return P3PStatus::coincident_points;
    pb.xmax2 = extent.xmax2;
    pb.amax = extent.amax;
    pb.wide = detail::wide_spread(extent.amax, extent.amin);
    if (!detail::non_collinear(pb.e, pb.a)) return P3PStatus::collinear_points;
    return P3PStatus::ok;  // relabel() is the solver's next step; check_p3p_input and prepare_flat stop here
}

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

    // Eqs. (5)-(10): the two conics, the cubic det(D1 + gamma D2) = 0 (or the reversed one in
    // mu = 1/gamma, the better conditioned), its root and the degenerate member D0.
    Mat3 D1, D2;
    detail::conic_matrices(pb.ap, pb.bp, D1, D2);
    double cc[4], monic[3];
    detail::cubic_coefficients(pb.ap, pb.bp, cc);
    const bool forward = detail::monic_pencil_cubic(cc, monic);
    const double root = options.cubic == CubicRootMethod::closed_form
                            ? detail::cubic_root_closed_form(monic[0], monic[1], monic[2])
                            : detail::cubic_root_newton(monic[0], monic[1], monic[2]);
    const detail::PencilMember<double> member = detail::pencil_member(cc, forward, root);
    double s[3];
    const bool balanced = detail::balance_scales(pb.ap, s);
    Mat3 D0, D_buffer;
    detail::pencil_member_conic(D1, D2, member, s, balanced, D0);
    const Mat3& D = detail::tau_conic(D1, D2, member, s, balanced, D_buffer);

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
        bool two_planes, no_planes;
        detail::split_conic(D0, normals, two_planes, no_planes);
        num_planes = no_planes ? 0 : (two_planes ? 2 : 1);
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

    // The world frame (solve_steps.hpp); each candidate's camera frame is built the same way.
    detail::WorldFrame<double> frame;
    detail::world_frame(pb.e, pb.a, pb.shortest, frame);
    const int primary = frame.primary, secondary = frame.secondary;
    const double inv_len_p = frame.inv_len_p, inv_a_p = frame.inv_a_p, inv_len_n = frame.inv_len_n;
    const Vec3* G = frame.G;
    const Vec3 x_sum = pb.x[0] + pb.x[1] + pb.x[2];
    const double a_sum = pb.a[0] + pb.a[1] + pb.a[2];
    const double xmax2 = pb.xmax2, amax = pb.amax;

    // The tau quadratic of each plane and its roots (solve_steps.hpp). The looseness of their
    // rounding bound is worked out only once a plane's discriminant is negative but not strongly
    // complex, the only case where quadratic_roots reads it (on generic data most complex pairs
    // are strongly complex); a double plane's is 0.
    double loose_num = 0, loose_den = 1;
    bool loose_known = num_planes != 2;
    Vec3 candidates[4];  // two planes, two roots of tau each
    int num_candidates = 0;
    for (int plane = 0; plane < num_planes; ++plane) {
        const detail::PlaneQuadratic<double> q = detail::plane_quadratic(normals[plane], D);
        if (!q.solvable) continue;
        const detail::Discriminant<double> d = detail::discriminant(q.A, q.B, q.C);
        if (!loose_known && detail::reads_looseness(d)) {
            detail::looseness(normals, true, pb.ap[0], amax, loose_num, loose_den);
            loose_known = true;
        }
        double taus[2];
        bool has[2];
        detail::quadratic_roots(q.A, q.B, q.C, d, loose_num, loose_den, true, taus, has);
        for (int r = 0; r < 2 && has[r]; ++r) {
            bool ok = true;
            const Vec3 mu = detail::plane_point(q, taus[r], ok);
            if (ok) candidates[num_candidates++] = detail::candidate_lambda(mu, s, pb.bp, a_sum, pb.shortest);
        }
    }
    // Each candidate root refined and made a pose, after all are found: the chains of roots and
    // divisions that scale the candidates overlap then, instead of waiting on the previous pose.
    // Two candidates at a time in two float64 lanes on x86-64 (lanes.hpp says where and why;
    // candidate_lanes.hpp: the same operations per lane, so the same bits), an odd last one beside
    // an idle lane; every candidate under non-default refinement or quaternion options, and every
    // one elsewhere, in scalar code.
    Mat3 rotations[4];
    Vec3 translations[4], frame1[4], frame3[4];  // frame1, frame3: F's f1, f3, for the correspondences quaternion
    bool candidate[4];
    int c = 0;
#if LAMBDATWIST_CANDIDATE_LANES
    if (options.refine_iterations == 5 && options.quaternion == QuaternionMethod::from_rotation)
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
            const Mat3& kept = rotations[source[m]];
            // The distance is a rounded sum of non-negative terms, so at least its first: where
            // that alone is above the bound (most pairs of distinct poses), the pair is not one.
            if (std::fabs(kept(0, 0) - R(0, 0)) > detail::kDuplicateRotation) continue;
            duplicate = detail::rotation_distance(kept, R) <= detail::kDuplicateRotation;
        }
        if (duplicate) continue;
        if (detail::needs_depth_check(L, xmax2, amax) && !detail::depths_clear(R, t, pb.x, y, xmax2)) continue;
        const Vec3 t_out = t * pb.scale;
        if (pb.scale != 1) {
            const Vec3 input[3] = {detail::vec3(points[0]), detail::vec3(points[1]), detail::vec3(points[2])};
            if (!detail::in_front_of_input(R, t_out, input, y)) continue;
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
        if (m < count) {  // an odd last one in both lanes: the lanes choose Shepperd's row without a branch
            Eigen::Vector4d unused;
            detail::quaternion_pair(rotations[source[m]], rotations[source[m]], poses[m].q, unused);
            ++m;
        }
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
