// The tracker's per-hypothesis Kalman filter (pose_filter.hpp).
#include "tracking/pose_filter.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "math/lanes.hpp"
#include "math/portable_math.hpp"
#include "math/rotation_log.hpp"
#include "robust/robust_lm.hpp"

namespace lambdatwist::detail {

namespace {

// The products below run on pairs of adjacent columns in F2 lanes (each lane does the scalar
// arithmetic in the scalar order, so every build gets the same bits).
LAMBDATWIST_LANE_INLINE F2 pair(const double* p) {
    F2 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
LAMBDATWIST_LANE_INLINE void store(double* p, F2 v) { std::memcpy(p, &v, sizeof v); }

void symmetrize(double P[12][12]) {
    for (int r = 0; r < 12; ++r)
        for (int c = r + 1; c < 12; ++c) {
            const double m = 0.5 * (P[r][c] + P[c][r]);
            P[r][c] = m;
            P[c][r] = m;
        }
}

// Solves A X = B for 6 x 6 A and 6 right-hand sides (row-major, B overwritten by X) by Gaussian
// elimination with partial pivoting; *log_det gets log |det A|. False when A is singular.
bool solve6(double A[36], double B[36], double* log_det) {
    double det = 1;  // |det A| as the product of the pivots: one logarithm at the end
    double inv[6];   // the pivots' reciprocals: six divisions
    for (int k = 0; k < 6; ++k) {
        int p = k;
        for (int r = k + 1; r < 6; ++r)
            if (std::fabs(A[6 * r + k]) > std::fabs(A[6 * p + k])) p = r;
        if (!(std::fabs(A[6 * p + k]) > 1e-300)) return false;
        if (p != k)
            for (int c = 0; c < 6; ++c) {
                const double a = A[6 * k + c], b = B[6 * k + c];
                A[6 * k + c] = A[6 * p + c];
                A[6 * p + c] = a;
                B[6 * k + c] = B[6 * p + c];
                B[6 * p + c] = b;
            }
        const double pivot = A[6 * k + k];
        det *= std::fabs(pivot);
        inv[k] = 1 / pivot;
        for (int r = k + 1; r < 6; ++r) {
            const double f = A[6 * r + k] * inv[k];
            if (f == 0) continue;
            const F2 fv = splat(f);
            // Columns from k on (from k - 1 for odd k: that entry is below the diagonal, never read).
            for (int c = k & ~1; c < 6; c += 2) store(A + 6 * r + c, pair(A + 6 * r + c) - fv * pair(A + 6 * k + c));
            for (int c = 0; c < 6; c += 2) store(B + 6 * r + c, pair(B + 6 * r + c) - fv * pair(B + 6 * k + c));
        }
    }
    for (int k = 5; k >= 0; --k)
        for (int c = 0; c < 6; c += 2) {
            F2 s = pair(B + 6 * k + c);
            for (int j = k + 1; j < 6; ++j) s -= splat(A[6 * k + j]) * pair(B + 6 * j + c);
            store(B + 6 * k + c, s * splat(inv[k]));
        }
    *log_det = portable_log(det);
    return true;
}

}  // namespace

void predict(TrackHypothesis* h, double dt, double q_rot, double q_trans) {
    const double delta[6] = {h->w[0] * dt, h->w[1] * dt, h->w[2] * dt, h->v[0] * dt, h->v[1] * dt, h->v[2] * dt};
    PoseRt P;
    for (int i = 0; i < 9; ++i) P.R[i] = h->R[i];
    for (int i = 0; i < 3; ++i) P.t[i] = h->t[i];
    apply_update(delta, &P);
    for (int i = 0; i < 9; ++i) h->R[i] = P.R[i];
    for (int i = 0; i < 3; ++i) h->t[i] = P.t[i];
    // F = [[I, dt I], [0, I]] on (pose, velocity): A += dt (B + B^T) + dt^2 C, B += dt C.
    double(*M)[12] = h->P;
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) M[r][c] += dt * (M[r][6 + c] + M[6 + r][c]) + dt * dt * M[6 + r][6 + c];
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
            M[r][6 + c] += dt * M[6 + r][6 + c];
            M[6 + c][r] = M[r][6 + c];
        }
    const double dt2 = dt * dt, dt3 = dt2 * dt;
    for (int i = 0; i < 6; ++i) {
        const double q = i < 3 ? q_rot : q_trans;
        M[i][i] += q * dt3 / 3;
        M[i][6 + i] += q * dt2 / 2;
        M[6 + i][i] += q * dt2 / 2;
        M[6 + i][6 + i] += q * dt;
    }
    symmetrize(M);
}

namespace {

// The innovation of the measured pose (Rc, tc) of information W against h's pose, with the pose
// block of h's covariance times `scale`: nu (rotation log, translation difference), the
// innovation's information G = (I + W P)^-1 W = (W^-1 + P)^-1, *log_det = log det(I + W P), and
// G nu. False when I + W P is singular.
bool innovation(const TrackHypothesis& h, double scale, const double Rc[9], const double tc[3], const double W[36],
                double nu[6], double G[36], double Gnu[6], double* log_det) {
    rotation_log(Rc, h.R, nu);
    for (int i = 0; i < 3; ++i) nu[3 + i] = tc[i] - h.t[i];
    double M[36];
    const F2 sv = splat(scale);
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; c += 2) {
            F2 s = F2{r == c ? 1.0 : 0.0, r == c + 1 ? 1.0 : 0.0};
            for (int k = 0; k < 6; ++k) s += splat(W[6 * r + k]) * (sv * pair(&h.P[k][c]));
            store(M + 6 * r + c, s);
            store(G + 6 * r + c, pair(W + 6 * r + c));
        }
    if (!solve6(M, G, log_det)) return false;
    for (int r = 0; r < 6; ++r) {
        double s = 0;
        for (int c = 0; c < 6; ++c) s += G[6 * r + c] * nu[c];
        Gnu[r] = s;
    }
    return true;
}

// R, t of h moved by the pose part of delta (robust_lm's update).
void move_pose(const TrackHypothesis& h, const double delta[6], double R[9], double t[3]) {
    PoseRt pose;
    for (int i = 0; i < 9; ++i) pose.R[i] = h.R[i];
    for (int i = 0; i < 3; ++i) pose.t[i] = h.t[i];
    apply_update(delta, &pose);
    for (int i = 0; i < 9; ++i) R[i] = pose.R[i];
    for (int i = 0; i < 3; ++i) t[i] = pose.t[i];
}

}  // namespace

void innovate(const TrackHypothesis& h, const double Rc[9], const double tc[3], const double W[36], Innovation* out) {
    out->ok = innovation(h, 1.0, Rc, tc, W, out->nu, out->G, out->Gnu, &out->log_det);
    if (!out->ok) {
        out->mahalanobis = out->log_det = std::numeric_limits<double>::infinity();
        return;
    }
    double mahalanobis = 0;
    for (int r = 0; r < 6; ++r) mahalanobis += out->nu[r] * out->Gnu[r];
    out->mahalanobis = mahalanobis;
}

void apply(TrackHypothesis* h, const Innovation& in) {
    const double* G = in.G;
    const double* Gnu = in.Gnu;
    // K = P[:, 0:6] G (12 x 6); delta = K nu; P <- P - K P[0:6, :] (symmetric: the upper triangle,
    // mirrored).
    double K[12][6], delta[12];
    for (int r = 0; r < 12; ++r) {
        for (int c = 0; c < 6; c += 2) {
            F2 s = splat(0);
            for (int k = 0; k < 6; ++k) s += splat(h->P[r][k]) * pair(G + 6 * k + c);
            store(&K[r][c], s);
        }
        double s = 0;
        for (int k = 0; k < 6; ++k) s += h->P[r][k] * Gnu[k];
        delta[r] = s;
    }
    double Pn[12][12];
    for (int r = 0; r < 12; ++r)
        for (int c = r & ~1; c < 12; c += 2) {  // from r - 1 for odd r: unused, below the diagonal
            F2 s = splat(0);
            for (int k = 0; k < 6; ++k) s += splat(K[r][k]) * pair(&h->P[k][c]);
            store(&Pn[r][c], pair(&h->P[r][c]) - s);
        }
    for (int r = 0; r < 12; ++r)
        for (int c = r; c < 12; ++c) h->P[r][c] = h->P[c][r] = Pn[r][c];
    move_pose(*h, delta, h->R, h->t);
    for (int i = 0; i < 3; ++i) {
        h->w[i] += delta[6 + i];
        h->v[i] += delta[9 + i];
    }
}

double fuse(TrackHypothesis* h, const double Rc[9], const double tc[3], const double W[36], double* log_det) {
    Innovation in;
    innovate(*h, Rc, tc, W, &in);
    *log_det = in.log_det;
    if (in.ok) apply(h, in);
    return in.mahalanobis;
}

bool fused_pose(const TrackHypothesis& h, double scale, const double Rc[9], const double tc[3], const double W[36],
                double R[9], double t[3]) {
    double nu[6], G[36], Gnu[6], ld = 0;
    if (!innovation(h, scale, Rc, tc, W, nu, G, Gnu, &ld)) return false;
    double delta[6];
    for (int r = 0; r < 6; ++r) {
        double s = 0;
        for (int k = 0; k < 6; ++k) s += (scale * h.P[r][k]) * Gnu[k];
        delta[r] = s;
    }
    move_pose(h, delta, R, t);
    return true;
}

void start(TrackHypothesis* h, const double R[9], const double t[3], double rot2, double trans2, double wvar,
           double vvar) {
    for (int i = 0; i < 9; ++i) h->R[i] = R[i];
    for (int i = 0; i < 3; ++i) {
        h->t[i] = t[i];
        h->w[i] = 0;
        h->v[i] = 0;
    }
    for (auto& row : h->P)
        for (double& x : row) x = 0;
    for (int i = 0; i < 3; ++i) {
        h->P[i][i] = rot2;
        h->P[3 + i][3 + i] = trans2;
        h->P[6 + i][6 + i] = wvar;
        h->P[9 + i][9 + i] = vvar;
    }
}

}  // namespace lambdatwist::detail
