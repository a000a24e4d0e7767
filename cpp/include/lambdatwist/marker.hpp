// Pose of a planar four-point target, e.g. a square fiducial marker, with both poses of the
// planar two-fold ambiguity.
//
// A plane seen under noise has two poses that explain four image points almost equally well:
// the plane tilted one way or the other about the line of sight. Both are returned, each
// refined by least-squares Levenberg-Marquardt on the four reprojection errors, best first.
//
// Convention as everywhere in lambdatwist: lambda * y = R * x + t (x world, y bearing). Pixels
// go through the Camera of robust_pose.hpp: they are undistorted first, and the error is the one
// of the robust solvers, in pixels of the undistorted image, fx * (X/Z - x_u), fy * (Y/Z - y_u)
// (the plain pixel error when the camera has no distortion).
//
// Nothing here throws. Each call returns the number of poses (0, 1 or 2) and, if status is not
// null, sets *status: ok when poses were returned, else why not (then `out` is untouched):
//   non_finite_input   a NaN or an infinity in a pixel, a point or the marker size
//   invalid_camera     see Camera (fx, fy finite and > 0, the rest finite)
//   invalid_argument   a null pointer; size <= 0; solve_planar_p4p: the 3D points not coplanar
//                      (a point off their plane by more than 1e-3 of their spread)
//   degenerate_points  3D points identical or collinear, or three of the four image points (or
//                      of the four points in their plane) on one line: no homography
//   no_model           valid input without a pose: a pixel that cannot be undistorted, or no
//                      refined pose with all four points in front of the camera
// Deterministic: the same input gives the same bits on every platform.
#pragma once

#include <cstddef>

#include "lambdatwist/pose.hpp"
#include "lambdatwist/robust_pose.hpp"

namespace lambdatwist {

// alignas(32): the same size and layout (160 bytes, rms_error at byte 128) whatever alignment
// Eigen gives the Vector4d in CameraPose (8 unvectorised, as in the library's own build; 16 with
// SSE or wasm SIMD; 32 with AVX), so arrays of it pass between differently compiled code.
struct alignas(32) MarkerPose {
    CameraPose pose;
    double rms_error = 0;  // root mean square reprojection error of the four points, in pixels (of
                           // the undistorted image, as above), of `pose` as returned
};

// Four correspondences whose 3D points lie in one plane (any plane of the world, any order of
// the points, no three of them on one line): points2d 8 doubles (u0 v0 .. u3 v3), points3d 12
// doubles (x0 y0 z0 .. x3 y3 z3). Writes the one or two distinct poses to out[0], out[1],
// sorted by rms_error (smallest first); two branches that converge to the same pose (to
// 1e-6) are returned once.
int solve_planar_p4p(const double* points2d, const double* points3d, const Camera& camera, MarkerPose out[2],
                     PnPStatus* status = nullptr);

// A square marker of side `size` (world units; the translation comes out in them). corners: 8
// pixels, u0 v0 u1 v1 u2 v2 u3 v3, in the order of OpenCV's SOLVEPNP_IPPE_SQUARE, i.e. of the
// marker's corners in its own frame (z = 0, the marker's centre at the origin):
//   corner 0: (-size/2, +size/2, 0)   top left
//   corner 1: (+size/2, +size/2, 0)   top right
//   corner 2: (+size/2, -size/2, 0)   bottom right
//   corner 3: (-size/2, -size/2, 0)   bottom left
// (x right, y up on the marker; clockwise as seen from the front, +z, with y up). The pose maps
// marker coordinates to the camera: lambda * y = R * x + t. The results and statuses of
// solve_planar_p4p on those four points (size not finite: non_finite_input; size <= 0:
// invalid_argument).
int solve_square_marker(const double* corners, double size, const Camera& camera, MarkerPose out[2],
                        PnPStatus* status = nullptr);

static_assert(sizeof(MarkerPose) == 160 && offsetof(MarkerPose, rms_error) == 128, "MarkerPose layout");

}  // namespace lambdatwist
