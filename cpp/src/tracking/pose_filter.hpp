// The constant-velocity Kalman filter on a marker's pose that each hypothesis of the tracker runs
// (marker_tracker.cpp). State: R, t, angular velocity w, velocity v; error state (dtheta, dt, dw,
// dv) with R = Exp([dtheta]x) R_mean (rotation about the marker's centre, camera axes), so that
// the update is robust_lm's apply_update.
#pragma once

#include "lambdatwist/marker_tracker.hpp"

namespace lambdatwist::detail {

using TrackHypothesis = TrackState;

// Moves h by dt seconds: R <- Exp([w dt]x) R, t <- t + v dt, P <- F P F^T + Q, with white
// acceleration noise of spectral densities q_rot (rad^2 / s^3) and q_trans (units^2 / s^3).
void predict(TrackHypothesis* h, double dt, double q_rot, double q_trans);

// A measured pose (Rc, tc) of information W (6 x 6, row-major; (rotation, translation) as in
// the error state, W = J^T J / sigma^2, possibly singular) against h's prediction: the innovation
// nu (rotation log, translation difference), its information G = (I + W P)^-1 W = (P + W^-1)^-1,
// G nu, the Mahalanobis distance squared nu^T G nu, and the log-determinant of I + W P (so that
// the innovation's log density is -(mahalanobis + log_det) / 2 up to a constant shared by every
// hypothesis). ok false (mahalanobis and log_det +inf) when I + W P is singular.
struct Innovation {
    double nu[6], G[36], Gnu[6];
    double mahalanobis, log_det;
    bool ok;
};
void innovate(const TrackHypothesis& h, const double Rc[9], const double tc[3], const double W[36], Innovation* out);

// The Kalman update of h by a computed innovation (ok): its state and covariance.
void apply(TrackHypothesis* h, const Innovation& in);

// innovate and apply in one; h unchanged when the system is singular. Returns the Mahalanobis
// distance squared (+inf when singular) and *log_det.
double fuse(TrackHypothesis* h, const double Rc[9], const double tc[3], const double W[36], double* log_det);

// The pose fuse() would give with the pose block of h's covariance times `scale`, into R, t (h
// unchanged). False when the system is singular.
bool fused_pose(const TrackHypothesis& h, double scale, const double Rc[9], const double tc[3], const double W[36],
                double R[9], double t[3]);

// A fresh hypothesis at pose (R, t) with zero velocities and the broad covariance
// diag(rot2, rot2, rot2, trans2 .., wvar .., vvar ..).
void start(TrackHypothesis* h, const double R[9], const double t[3], double rot2, double trans2, double wvar,
           double vvar);

}  // namespace lambdatwist::detail
