// Robust absolute pose from n >= 4 2D-3D correspondences: Lambda Twist P3P on minimal samples
// inside LO-RANSAC (fourth-point check, MSAC score, adaptive iteration count, local
// optimisation on each new best), then robust Levenberg-Marquardt on the pose manifold.
//
// Convention as everywhere in lambdatwist: lambda * y = R * x + t. Pixels are (u, v) of a
// pinhole camera with optional Brown-Conrady distortion; they are undistorted (iterative
// inversion of the forward model) before solving, and every error (threshold, score, LM) is
// measured in pixels of the undistorted image: fx * (X/Z - x_u), fy * (Y/Z - y_u).
//
// Nothing here throws; every call returns a PnPStatus and, on anything but `ok`, leaves
// `result` with num_inliers = 0. Deterministic: the same input, options and seed give the
// same bits on every platform (own PRNG, no fused multiply-add in the library's build).
#pragma once

#include <cstdint>
#include <vector>

#include "lambdatwist/pose.hpp"

namespace lambdatwist {

// Pinhole + Brown-Conrady: for normalised undistorted (x, y), r^2 = x^2 + y^2,
//   x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x_d + cx, v = fy y_d + cy   (OpenCV's order of coefficients).
struct Camera {
    double fx, fy, cx, cy;
    double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};

// The loss of the Levenberg-Marquardt refinements (local optimisation and final), with the
// threshold as its scale. RANSAC's model selection always uses the MSAC score.
enum class RobustLoss {
    truncated,  // least squares on the points within the threshold (weights 1 or 0)
    huber,      // quadratic within the threshold, linear beyond
    cauchy,     // tau^2 log(1 + r^2 / tau^2)
};

struct RansacOptions {
    double threshold = 4.0;  // reprojection error in pixels (radians for the bearing variant)
    double confidence = 0.9999;
    int min_iterations = 0, max_iterations = 10000;
    std::uint64_t seed = 0;
    RobustLoss loss = RobustLoss::truncated;
    bool refine = true;  // local optimisation + final refinement
};

enum class PnPStatus : int {
    ok = 0,
    too_few_points,     // fewer than 4 correspondences
    non_finite_input,   // a NaN or an infinity in a point, pixel or bearing (or the initial pose)
    degenerate_points,  // the 3D points all identical or on one line, or a zero bearing
    invalid_camera,     // fx, fy not finite and > 0, cx, cy or a distortion coefficient not finite
    invalid_argument,   // options out of range (threshold outside [1e-150, 1e150], confidence outside
                        // (0, 1], min_iterations > max_iterations, ...); refine_pose: R not a rotation
    no_model,           // valid input, but no pose has 4 or more inliers
};
const char* to_string(PnPStatus status);

struct RansacResult {
    CameraPose pose;
    std::vector<std::uint8_t> inliers;  // n flags: 1 where the error is below the threshold
    int num_inliers = 0;
    int iterations = 0;   // RANSAC iterations (minimal samples drawn)
    int refinements = 0;  // Levenberg-Marquardt runs (local optimisations + final)
    double score = 0;     // MSAC score of the returned pose: sum of min(e^2, threshold^2)
};

// points2d: 2n doubles (pixels), points3d: 3n doubles.
//
// Few points: a minimal-sample pose fits its 3 points exactly and, under noise, can predict all
// the others beyond the threshold (e.g. the fourth corner of a marker, at 1 px noise, a few px off)
// although a least-squares pose fits every point. So, with refine on, when n <= 6 or when no
// minimal-sample hypothesis has 4 inliers, least-squares LM fits of all n points are scored by the
// same MSAC score too: for n = 4 the solve_p4p pose (itself the least-squares fit from every
// triple and both planar branches), for 5 <= n <= 6 LM from the best P3P candidates of every
// triple, else from those drawn during sampling; the best score wins as usual, before the final
// refinement. no_model then means that none of these poses has 4 inliers. For n <= 6 sampling
// stops after 100 minimal samples (or min_iterations, if more), since the fallback covers every
// triple. For n > 6 with a hypothesis found, results are the same bits as without this step.
PnPStatus estimate_absolute_pose(const double* points2d, const double* points3d, int n, const Camera& camera,
                                 const RansacOptions& options, RansacResult* result);

// The bearing variant: bearings 3n doubles (any non-zero length, any direction, so also
// omnidirectional cameras). The error of a point is the tangent of the angle between its
// bearing and the direction of R x + t, measured in the bearing's tangent plane (about the
// angle in radians for small errors), so options.threshold is in radians.
PnPStatus estimate_absolute_pose_bearings(const double* bearings, const double* points3d, int n,
                                          const RansacOptions& options, RansacResult* result);

// The same robust Levenberg-Marquardt from a given pose, on all n >= 4 points (loss and
// threshold from options; iterations = LM iterations, refinements = 1).
PnPStatus refine_pose(const double* points2d, const double* points3d, int n, const Camera& camera,
                      const CameraPose& initial, const RansacOptions& options, RansacResult* result);

// Exactly 4 correspondences (e.g. the corners of a planar marker): P3P on each of the four
// triples, the pose with the smallest reprojection error on all four, then least squares LM.
// For coplanar points (off their plane by at most 1e-3 of their spread) also both poses of the
// planar ambiguity (see marker.hpp), each refined; the lowest sum of squared errors wins, ties to
// the P3P pose, so the result never fits worse than the P3P one. Non-planar points: unchanged.
// (solve_planar_p4p and solve_square_marker in marker.hpp return both planar poses.)
PnPStatus solve_p4p(const double* points2d, const double* points3d, const Camera& camera,
                    CameraPose* pose);  // exactly 4

// The camera model, for callers and tests: forward distortion of normalised coordinates, and
// its inverse (Newton on the 2x2 system; false if it does not converge, e.g. beyond the fold of
// a strongly distorting model).
void distort(const Camera& camera, double x, double y, double* xd, double* yd);
bool undistort(const Camera& camera, double xd, double yd, double* x, double* y);
// Pixel of world point X under pose and camera (with distortion); false if behind the camera.
bool project(const Camera& camera, const CameraPose& pose, const double X[3], double uv[2]);

}  // namespace lambdatwist
