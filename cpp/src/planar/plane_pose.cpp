// The two poses of the planar ambiguity from four points (IPPE-like, at the centroid), for
// solve_planar_p4p, solve_square_marker and solve_p4p.
//
// The planar poses (solve_planar_p4p, solve_square_marker), derived as follows. In a frame of
// the plane (origin at the points' centroid, axes e1, e2 in it), a plane point p = (p1, p2)
// maps to the camera point P(p) = R_p (p1, p2, 0) + t_p and to the normalised image point
// m(p) = (P_x, P_y) / P_z, a homography H of p. At p = 0, P(0) = t_p: t_p = d v with
// v = (m0, 1) / |(m0, 1)| the unit direction of the image m0 of the centroid, d > 0 its
// distance. Let Q be the rotation with Q v = (0, 0, 1). In the camera turned by Q the centroid
// is on the axis, and there the Jacobian of the image point with respect to p is
//     J' = (1 / d) [Q R_p]_{2x2}   (the top-left 2x2 block of the rotation Q R_p),
// while the chain rule through m' = proj(Q (m, 1)) gives J' = (1 / |(m0, 1)|) Q_{2x2} J from
// the homography's Jacobian J = dm/dp at 0. The 2x2 block B of a rotation has singular values
// 1 and cos(tilt), so d = 1 / sigma_max(J') and B = d J'. The first two columns of the rotation
// are (B_j, b_j) with B^T B + b b^T = I: b b^T = I - B^T B has rank one and b is fixed up to
// its sign, which is the two-fold ambiguity. The third column is the cross product of the
// first two; R_p = Q^T [B; b^T | ...], t_p = d v, and back to the world by the plane frame.
// Each is then refined by least-squares LM on the four points, run in plane coordinates so that
// the LM's rotation turns the target about its centroid (the same path whatever the world frame).
// The homography comes from the four points' projective bases (no 8x8 solve): with Bq, Bm the
// 3x3 matrices whose columns are three points scaled so that they sum to the fourth, H ~ Bm Bq^-1,
// all in centred and scaled coordinates.
#include <cmath>

#include "math/mat3.hpp"
#include "planar/planar.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist::detail {

namespace {

// The 3x3 matrix with columns c0 c1 c2 scaled by s0 s1 s2 (homogeneous 2D points (x, y, 1)),
// i.e. the projective basis of three points scaled so that the fourth is their sum.
// Returns false if any three of the four points are (to tol) on one line.
bool projective_basis(const double pts[4][2], double tol, double M[9]) {
    double h[4][3];
    for (int i = 0; i < 4; ++i) {
        h[i][0] = pts[i][0];
        h[i][1] = pts[i][1];
        h[i][2] = 1;
    }
    // [h0 h1 h2] s = h3 by Cramer's rule; each determinant is twice a triangle's signed area.
    const double D = det3(h[0], h[1], h[2]);
    const double D0 = det3(h[3], h[1], h[2]), D1 = det3(h[0], h[3], h[2]), D2 = det3(h[0], h[1], h[3]);
    if (!(std::fabs(D) > tol && std::fabs(D0) > tol && std::fabs(D1) > tol && std::fabs(D2) > tol)) return false;
    const double s[3] = {D0 / D, D1 / D, D2 / D};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) M[3 * r + c] = h[c][r] * s[c];
    return true;
}

// Centre the 2D points on their centroid and scale them to a largest distance of 1; false if
// they all coincide.
bool normalise2(const double in[4][2], double out[4][2], double centre[2], double* scale) {
    centre[0] = 0.25 * (in[0][0] + in[1][0] + in[2][0] + in[3][0]);
    centre[1] = 0.25 * (in[0][1] + in[1][1] + in[2][1] + in[3][1]);
    double m2 = 0;
    for (int i = 0; i < 4; ++i) {
        const double dx = in[i][0] - centre[0], dy = in[i][1] - centre[1];
        m2 = std::fmax(m2, dx * dx + dy * dy);
    }
    if (!(m2 > 0) || !std::isfinite(m2)) return false;
    *scale = std::sqrt(m2);
    const double inv = 1 / *scale;
    for (int i = 0; i < 4; ++i) {
        out[i][0] = (in[i][0] - centre[0]) * inv;
        out[i][1] = (in[i][1] - centre[1]) * inv;
    }
    return true;
}

// Below this (twice a triangle's area relative to the squared spread) three points are on a line.
constexpr double kCollinearTolerance = 1e-9;

bool finite_pose(const PoseRt& P) { return all_finite(P.R, 9) && all_finite(P.t, 3); }

// The pose as solve_p4p returns it (re-orthonormalised), back in the hot-loop form.
PoseRt normalised(const PoseRt& P) { return to_rt(to_camera_pose(P)); }

}  // namespace

bool plane_frame(const PnPProblem& pb, PlaneFrame* f) {
    const int n = pb.size();
    if (n < 3) return false;
    for (int k = 0; k < 3; ++k) {
        double s = 0;
        for (int i = 0; i < n; ++i) s += pb.pts[i].X[k];
        f->c[k] = s / n;
    }
    int far = -1;
    double far2 = 0;
    for (int i = 0; i < n; ++i) {
        const double* X = pb.pts[i].X;
        const double d[3] = {X[0] - f->c[0], X[1] - f->c[1], X[2] - f->c[2]};
        const double d2 = dot3(d, d);
        if (d2 > far2) {
            far2 = d2;
            far = i;
        }
    }
    if (far < 0 || !std::isfinite(far2)) return false;
    f->spread = std::sqrt(far2);
    for (int k = 0; k < 3; ++k) f->e1[k] = (pb.pts[far].X[k] - f->c[k]) / f->spread;
    // The normal: e1 x (X_i - c) of largest norm.
    double best2 = 0, w[3];
    for (int i = 0; i < n; ++i) {
        const double* X = pb.pts[i].X;
        const double d[3] = {X[0] - f->c[0], X[1] - f->c[1], X[2] - f->c[2]};
        cross3(f->e1, d, w);
        const double w2 = dot3(w, w);
        if (w2 > best2) {
            best2 = w2;
            for (int k = 0; k < 3; ++k) f->n[k] = w[k];
        }
    }
    if (!(best2 > 1e-18 * far2)) return false;  // collinear
    const double inv = 1 / std::sqrt(best2);
    for (double& v : f->n) v *= inv;
    cross3(f->n, f->e1, f->e2);
    double off = 0;
    for (int i = 0; i < n; ++i) {
        const double* X = pb.pts[i].X;
        const double d[3] = {X[0] - f->c[0], X[1] - f->c[1], X[2] - f->c[2]};
        off = std::fmax(off, std::fabs(dot3(f->n, d)));
    }
    f->off_plane = off / f->spread;
    return true;
}

int planar_seeds(const PnPProblem& pb, const PlaneFrame& f, PoseRt seeds[2]) {
    if (pb.size() != 4) return 0;
    // Plane coordinates and normalised image points (from the unit bearings, which must point
    // forward: for pixels they do unless the pixel could not be undistorted).
    double plane[4][2], image[4][2];
    for (int i = 0; i < 4; ++i) {
        const Correspondence& k = pb.pts[i];
        if (!(dot3(k.c, k.c) > 0 && k.y[2] > 0)) return 0;
        const double d[3] = {k.X[0] - f.c[0], k.X[1] - f.c[1], k.X[2] - f.c[2]};
        plane[i][0] = dot3(f.e1, d);
        plane[i][1] = dot3(f.e2, d);
        image[i][0] = k.y[0] / k.y[2];
        image[i][1] = k.y[1] / k.y[2];
    }
    // The homography from normalised plane points q = p / ps to normalised image points
    // m~ = (m - mc) / ms: H~ = Bm adj(Bq), with Bq, Bm the projective bases of the four points.
    double q[4][2], mt[4][2], qc[2], mc[2], ps, ms;
    if (!normalise2(plane, q, qc, &ps) || !normalise2(image, mt, mc, &ms)) return 0;
    double Bq[9], Bm[9], adj[9], Ht[9];
    if (!projective_basis(q, kCollinearTolerance, Bq) || !projective_basis(mt, kCollinearTolerance, Bm)) return 0;
    adjugate3(Bq, adj);
    mul3(Bm, adj, Ht);
    // Undo the image normalisation: H = [[ms, 0, mcx], [0, ms, mcy], [0, 0, 1]] H~. The plane
    // points are centred already (qc = 0 up to rounding: the frame's origin is their centroid),
    // so the Jacobian is taken at q = -qc / ps, the plane frame's origin.
    double H[9];
    for (int c = 0; c < 3; ++c) {
        H[c] = ms * Ht[c] + mc[0] * Ht[6 + c];
        H[3 + c] = ms * Ht[3 + c] + mc[1] * Ht[6 + c];
        H[6 + c] = Ht[6 + c];
    }
    const double q0[2] = {-qc[0] / ps, -qc[1] / ps};
    double hom[3];
    for (int r = 0; r < 3; ++r) hom[r] = H[3 * r] * q0[0] + H[3 * r + 1] * q0[1] + H[3 * r + 2];
    if (!(std::fabs(hom[2]) > 0)) return 0;
    const double m0[2] = {hom[0] / hom[2], hom[1] / hom[2]};
    if (!std::isfinite(m0[0]) || !std::isfinite(m0[1])) return 0;
    // J = dm/dp (2x2, row-major) at the origin, p = ps q + (plane centroid).
    double J[4];
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) J[2 * r + c] = (H[3 * r + c] - m0[r] * H[6 + c]) / (hom[2] * ps);
    // v and Q (Q v = e3): Q = I + [k]x + [k]x^2 / (1 + vz), k = v x e3.
    const double s = std::sqrt(1 + m0[0] * m0[0] + m0[1] * m0[1]);
    const double v[3] = {m0[0] / s, m0[1] / s, 1 / s};
    const double g = 1 / (1 + v[2]);
    const double Q[9] = {
        1 - v[0] * v[0] * g, -v[0] * v[1] * g, -v[0], -v[0] * v[1] * g, 1 - v[1] * v[1] * g, -v[1], v[0], v[1], v[2]};
    // J' = (1 / s) Q_{2x2} J.
    double Jp[4];
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) Jp[2 * r + c] = (Q[3 * r] * J[c] + Q[3 * r + 1] * J[2 + c]) / s;
    const double a = Jp[0], b = Jp[1], cc = Jp[2], dd = Jp[3];
    const double sigma_max = 0.5 * (std::sqrt((a + dd) * (a + dd) + (b - cc) * (b - cc)) +
                                    std::sqrt((a - dd) * (a - dd) + (b + cc) * (b + cc)));
    if (!(sigma_max > 0) || !std::isfinite(sigma_max)) return 0;
    const double dist = 1 / sigma_max;
    const double B[4] = {a * dist, b * dist, cc * dist, dd * dist};
    // b b^T = I - B^T B, from its larger diagonal entry.
    const double g00 = std::fmax(0.0, 1 - (B[0] * B[0] + B[2] * B[2]));
    const double g11 = std::fmax(0.0, 1 - (B[1] * B[1] + B[3] * B[3]));
    const double g01 = -(B[0] * B[1] + B[2] * B[3]);
    double b0, b1;
    if (g00 >= g11) {
        b0 = std::sqrt(g00);
        b1 = b0 > 0 ? g01 / b0 : 0;
    } else {
        b1 = std::sqrt(g11);
        b0 = g01 / b1;
    }
    for (int branch = 0; branch < 2; ++branch) {
        const double sg = branch == 0 ? 1.0 : -1.0;
        const double col0[3] = {B[0], B[2], sg * b0}, col1[3] = {B[1], B[3], sg * b1};
        double col2[3];
        cross3(col0, col1, col2);
        const double Rq[9] = {col0[0], col1[0], col2[0], col0[1], col1[1], col2[1], col0[2], col1[2], col2[2]};
        // R_p = Q^T Rq, t_p = d v.
        double Qt[9];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) Qt[3 * r + c] = Q[3 * c + r];
        PoseRt P;
        mul3(Qt, Rq, P.R);
        for (int r = 0; r < 3; ++r) P.t[r] = dist * v[r];
        if (!finite_pose(P)) return 0;
        seeds[branch] = normalised(P);  // an exact rotation for the LM's multiplicative update
        if (!finite_pose(seeds[branch])) return 0;
    }
    return 2;
}

void plane_problem(const PnPProblem& pb, const PlaneFrame& f, PnPProblem* out) {
    const int n = pb.size();
    out->pts.resize(n);
    out->s1 = pb.s1;
    out->s2 = pb.s2;
    for (int i = 0; i < n; ++i) {
        Correspondence& k = out->pts[i];
        k = pb.pts[i];
        const double d[3] = {k.X[0] - f.c[0], k.X[1] - f.c[1], k.X[2] - f.c[2]};
        k.X[0] = dot3(f.e1, d);
        k.X[1] = dot3(f.e2, d);
        k.X[2] = dot3(f.n, d);
    }
}

PoseRt plane_to_world(const PlaneFrame& f, const PoseRt& Pp) {
    // X_plane = F (X - c) with F's rows e1, e2, n: R_w = R_p F, t_w = t_p - R_w c.
    const double F[9] = {f.e1[0], f.e1[1], f.e1[2], f.e2[0], f.e2[1], f.e2[2], f.n[0], f.n[1], f.n[2]};
    PoseRt P;
    mul3(Pp.R, F, P.R);
    for (int r = 0; r < 3; ++r)
        P.t[r] = Pp.t[r] - (P.R[3 * r] * f.c[0] + P.R[3 * r + 1] * f.c[1] + P.R[3 * r + 2] * f.c[2]);
    return P;
}

namespace {

// J^T J of a plane-coordinates pose as that of its world pose W (plane_to_world): the rotation
// parameter is the same, the world translation t_w + v + [u]x w with u = R_w c, so that
// H_w = T^-T H_p T^-1, T^-1 = [[I, 0], [A, I]], A = -[u]x.
void plane_to_world_information(const PlaneFrame& f, const PoseRt& W, const double Hp[36], double Hw[36]) {
    double u[3];
    for (int r = 0; r < 3; ++r) u[r] = W.R[3 * r] * f.c[0] + W.R[3 * r + 1] * f.c[1] + W.R[3 * r + 2] * f.c[2];
    const double A[9] = {0, u[2], -u[1], -u[2], 0, u[0], u[1], -u[0], 0};
    // B = H_p T^-1: columns 0-2 are H[:, 0:3] + H[:, 3:6] A, columns 3-5 unchanged.
    double B[36];
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
            double s = Hp[6 * r + c];
            if (c < 3)
                for (int k = 0; k < 3; ++k) s += Hp[6 * r + 3 + k] * A[3 * k + c];
            B[6 * r + c] = s;
        }
    // H_w = T^-T B: rows 0-2 are B[0:3, :] + A^T B[3:6, :], rows 3-5 unchanged.
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
            double s = B[6 * r + c];
            if (r < 3)
                for (int k = 0; k < 3; ++k) s += A[3 * k + r] * B[6 * (3 + k) + c];
            Hw[6 * r + c] = s;
        }
}

}  // namespace

int planar_poses(const PnPProblem& pb, const PlaneFrame& f, PoseRt poses[2], int* seed_count, double (*H)[36]) {
    PoseRt seeds[2];
    const int found = planar_seeds(pb, f, seeds);
    if (seed_count) *seed_count = found;
    if (found != 2) return 0;
    // Reused across calls, like RANSAC's problem: no allocation after the first call.
    LAMBDATWIST_SCRATCH PnPProblem local;
    plane_problem(pb, f, &local);
    int count = 0;
    for (const PoseRt& S : seeds) {
        PoseRt P = S;
        double Hp[36];
        least_squares_lm(local, &P, H ? Hp : nullptr);
        P = plane_to_world(f, P);
        if (!finite_pose(P)) continue;
        if (H) plane_to_world_information(f, P, Hp, H[count]);
        poses[count++] = P;
    }
    return count;
}

}  // namespace lambdatwist::detail
