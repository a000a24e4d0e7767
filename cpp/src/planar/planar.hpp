// Four-point solvers on a prepared problem (plane_pose.cpp, p4p.cpp), shared by solve_p4p, the planar solvers
// and RANSAC's few-point fallback (ransac.cpp).
#pragma once

#include "lambdatwist/marker.hpp"
#include "robust/pnp_problem.hpp"

namespace lambdatwist::detail {

// Above this off-plane distance (relative to the points' spread) four points are not planar.
constexpr double kPlanarTolerance = 1e-3;

// An orthonormal frame of the plane of the points: origin c (their centroid), axes e1, e2 in
// the plane, normal n = e1 x e2; plane coordinates p_i = (e1.(X_i - c), e2.(X_i - c)).
struct PlaneFrame {
    double c[3], e1[3], e2[3], n[3];
    double spread = 0;     // max |X_i - c|
    double off_plane = 0;  // max |n.(X_i - c)| / spread
};
// False when the points are identical or collinear.
bool plane_frame(const PnPProblem& pb, PlaneFrame* frame);

// The two poses of the planar ambiguity from the homography of four points in (near) the plane
// of `frame` (IPPE-like, at the centroid; plane_pose.cpp), as exact rotations, not refined, in plane
// coordinates (see plane_problem). Returns 2, or 0 when three of the image points or of the
// plane points are on one line, a point has no usable image direction, or the geometry is
// otherwise unusable.
int planar_seeds(const PnPProblem& pb, const PlaneFrame& frame, PoseRt seeds[2]);

// The problem with its points in plane coordinates F (X - c) (F's rows e1, e2, n), where the LM's
// rotation is about the plane's centroid, and a pose of it back in the world.
void plane_problem(const PnPProblem& pb, const PlaneFrame& frame, PnPProblem* out);
PoseRt plane_to_world(const PlaneFrame& frame, const PoseRt& plane_pose);

// Both planar seeds refined by least-squares LM (in plane coordinates), as world poses; returns
// how many (0 when planar_seeds finds none, fewer than 2 if an LM result is not finite).
// *seeds (if given) gets planar_seeds' count, so that a caller need not compute them again.
// H (if given) gets each pose's Gauss-Newton matrix J^T J in world coordinates (robust_lm's
// parametrization; the LM's last).
int planar_poses(const PnPProblem& pb, const PlaneFrame& frame, PoseRt poses[2], int* seeds = nullptr,
                 double (*H)[36] = nullptr);

// Sum of squared errors over all points (+inf when one is not in front of the camera).
double sum_squared_errors(const PnPProblem& pb, const PoseRt& P);

// Least-squares LM on all points of pb (the refinement of every four-point solution); H (if
// given) gets the last iteration's J^T J (robust_lm).
int least_squares_lm(const PnPProblem& pb, PoseRt* P, double* H = nullptr);

// solve_planar_p4p (marker.hpp), with each returned pose's J^T J in H (planar_poses) and the
// prepared problem in *problem (valid until the thread's next call).
int planar_p4p(const double* points2d, const double* points3d, const Camera& camera, MarkerPose out[2],
               PnPStatus* status, double (*H)[36], const PnPProblem** problem);
// solve_square_marker the same way.
int square_marker(const double* corners, double size, const Camera& camera, MarkerPose out[2], PnPStatus* status,
                  double (*H)[36], const PnPProblem** problem);

// The solve_p4p pose of a 4-point problem: the best P3P candidate of the four triples refined
// by least squares, and for planar points (kPlanarTolerance) also both planar seeds refined,
// keeping the lowest sum of squared errors. False when no candidate has all points in front.
// *lm_runs (if given) gets the number of LM runs.
bool p4p_best(const PnPProblem& pb, PoseRt* best, int* lm_runs = nullptr);

}  // namespace lambdatwist::detail
