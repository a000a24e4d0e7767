// The C ABI of the production wasm module, its robust part: the robust estimator, refinement,
// P4P and the square-marker solver (lambdatwist/robust_pose.hpp, marker.hpp). This file runs once
// a call (argument decoding, result copying), so the wasm build compiles it for size; the
// loops it leads to are compiled for speed (wasm/build.mjs). Arrays cross as in
// lambdatwist_wasm.cpp.
#include <cstdint>
#include <cstring>

#include "lambdatwist/marker.hpp"
#include "lambdatwist/robust_pose.hpp"
#include "wasm_abi.hpp"

using namespace lambdatwist;
using lambdatwist::wasm::decode_pose_rt;

// Robust pose (lambdatwist/robust_pose.hpp). Layouts (wasm/abi.json): camera, ransac_options
// (loss by RobustLoss value, refine 0/1, the 64-bit seed as two 32-bit halves), ransac_stats.
// Each returns the PnPStatus; pose (19) and inliers (n bytes) are written on `ok` only.
// LT_ONCE: argument decoding and result copying, one copy shared by the wrappers (not inlined
// into each).
#define LT_ONCE __attribute__((noinline))

namespace {

Camera decode_camera(const double* c) {
    namespace k = c_abi::camera;
    return Camera{c[k::fx], c[k::fy], c[k::cx], c[k::cy], c[k::k1], c[k::k2], c[k::p1], c[k::p2], c[k::k3]};
}

LT_ONCE void decode_options(const double* o, RansacOptions* out) {
    // Out-of-range counts or losses become invalid values the core rejects.
    const auto to_int = [](double v) { return v >= -1 && v <= 2147483647.0 ? static_cast<int>(v) : -1; };
    namespace k = c_abi::ransac_options;
    out->threshold = o[k::threshold];
    out->confidence = o[k::confidence];
    out->min_iterations = to_int(o[k::min_iterations]);
    out->max_iterations = to_int(o[k::max_iterations]);
    out->seed = (static_cast<std::uint64_t>(o[k::seed_hi]) << 32) | static_cast<std::uint64_t>(o[k::seed_lo]);
    const double loss = o[k::loss];
    out->loss = static_cast<RobustLoss>(loss >= 0 && loss < c_abi::robust_loss_count ? static_cast<int>(loss) : 99);
    out->refine = o[k::refine] != 0;
}

// Reused across calls: its inlier vector keeps its capacity.
RansacResult& shared_result() {
    static RansacResult result;
    return result;
}

LT_ONCE std::int32_t write_result(PnPStatus status, const RansacResult& r, std::int32_t n, double* pose_out,
                                  std::uint8_t* inliers_out, double* stats) {
    namespace k = c_abi::ransac_stats;
    stats[k::num_inliers] = r.num_inliers;
    stats[k::iterations] = r.iterations;
    stats[k::refinements] = r.refinements;
    stats[k::score] = r.score;
    if (status == PnPStatus::ok) {
        encode_pose(r.pose, pose_out);
        std::memcpy(inliers_out, r.inliers.data(), static_cast<std::size_t>(n));
    }
    return static_cast<std::int32_t>(status);
}

}  // namespace

LT_EXPORT std::int32_t lt_estimate_absolute_pose(const double* points2d, const double* points3d, std::int32_t n,
                                                 const double* camera, const double* options, double* pose_out,
                                                 std::uint8_t* inliers_out, double* stats) {
    RansacOptions o;
    decode_options(options, &o);
    RansacResult& r = shared_result();
    const PnPStatus s = estimate_absolute_pose(points2d, points3d, n, decode_camera(camera), o, &r);
    return write_result(s, r, n, pose_out, inliers_out, stats);
}

LT_EXPORT std::int32_t lt_estimate_absolute_pose_bearings(const double* bearings, const double* points3d,
                                                          std::int32_t n, const double* options, double* pose_out,
                                                          std::uint8_t* inliers_out, double* stats) {
    RansacOptions o;
    decode_options(options, &o);
    RansacResult& r = shared_result();
    const PnPStatus s = estimate_absolute_pose_bearings(bearings, points3d, n, o, &r);
    return write_result(s, r, n, pose_out, inliers_out, stats);
}

// initial: a pose in the 19-double layout (R and t read).
LT_EXPORT std::int32_t lt_refine_pose(const double* points2d, const double* points3d, std::int32_t n,
                                      const double* camera, const double* options, const double* initial,
                                      double* pose_out, std::uint8_t* inliers_out, double* stats) {
    RansacOptions o;
    decode_options(options, &o);
    CameraPose start;
    decode_pose_rt(initial, &start);
    RansacResult& r = shared_result();
    const PnPStatus s = refine_pose(points2d, points3d, n, decode_camera(camera), start, o, &r);
    return write_result(s, r, n, pose_out, inliers_out, stats);
}

LT_EXPORT std::int32_t lt_solve_p4p(const double* points2d, const double* points3d, const double* camera,
                                    double* pose_out) {
    CameraPose pose;
    const PnPStatus s = solve_p4p(points2d, points3d, decode_camera(camera), &pose);
    if (s == PnPStatus::ok) encode_pose(pose, pose_out);
    return static_cast<std::int32_t>(s);
}

// Both poses of a planar four-point target (lambdatwist/marker.hpp). Layout of poses_out:
// 2 x 20 float64, pose k at 20 k: the 19-double pose, then its rms reprojection error (pixels).
// Returns count | status << 4: count 0..2 poses written (best, lowest rms, first), status the
// PnPStatus (ok when count > 0; else why not, and poses_out is untouched).
namespace {

constexpr int kMarkerDoubles = c_abi::marker_pose::doubles;

// Both exports in one function (one MarkerPose pair, one copy-out), optimised for size
// (LT_ONCE: also what LTO inlines into it, as cpp/src/planar/ is). square: the square marker of side
// `size` (points3d unused), else solve_planar_p4p on points3d (a null pointer: invalid_argument).
LT_ONCE std::int32_t planar_into(bool square, const double* points2d, const double* points3d, double size,
                                 const double* camera9, double* poses_out) {
    MarkerPose found[2];
    PnPStatus status = PnPStatus::ok;
    const Camera camera = decode_camera(camera9);
    const int count = square ? solve_square_marker(points2d, size, camera, found, &status)
                             : solve_planar_p4p(points2d, points3d, camera, found, &status);
    for (int k = 0; k < count; ++k) {
        encode_pose(found[k].pose, poses_out + k * kMarkerDoubles + c_abi::marker_pose::pose);
        poses_out[k * kMarkerDoubles + c_abi::marker_pose::rms_error] = found[k].rms_error;
    }
    return count | (static_cast<std::int32_t>(status) << 4);
}

}  // namespace

// corners8: u0 v0 .. u3 v3 in OpenCV's SOLVEPNP_IPPE_SQUARE order; size: the side (world units).
LT_EXPORT std::int32_t lt_solve_square_marker(const double* corners8, double size, const double* camera9,
                                              double* poses_out) {
    return planar_into(true, corners8, nullptr, size, camera9, poses_out);
}

// points2d8: 4 pixels; points3d12: 4 coplanar world points.
LT_EXPORT std::int32_t lt_solve_planar_p4p(const double* points2d8, const double* points3d12, const double* camera9,
                                           double* poses_out) {
    return planar_into(false, points2d8, points3d12, 0, camera9, poses_out);
}
