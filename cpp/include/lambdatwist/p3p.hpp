// Lambda Twist P3P (Persson & Nordberg, ECCV 2018): every camera pose that maps three world
// points onto three bearings, with no quartic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "lambdatwist/pose.hpp"

namespace lambdatwist {

// Why a solve returned what it did. Everything but `ok` comes with zero solutions.
enum class P3PStatus : int {
    ok = 0,                 // input valid, >= 1 pose returned
    no_solution = 1,        // input valid, but no pose puts all three points in front
    non_finite_input = 2,   // a NaN or an infinity in a bearing or a point
    zero_bearing = 3,       // a bearing of length zero (or too small to normalise)
    parallel_bearings = 4,  // two bearings in the same direction (coincident image points)
    coincident_points = 5,  // two world points equal (relative to the triangle's size)
    collinear_points = 6,   // the three world points on one line
    invalid_argument = 7,   // not three bearings and three points (std::vector overload)
};

const char* to_string(P3PStatus status);

enum class QuaternionMethod {
    from_rotation,         // Shepperd's conversion of the returned R
    from_correspondences,  // Appendix A.2, from two 3D correspondences
};

enum class CubicRootMethod {
    closed_form,  // Cardano, or Newton from a tight bound when there are three real roots
    newton,       // Newton from a loose upper bound
};

enum class PlaneMethod {
    adjugate,  // split D0 into its two planes through its adjugate (one square root)
    eigen,     // the paper's eig3x3known0 (Alg. 2), then n = v1 +- s v2
};

struct P3POptions {
    PlaneMethod planes = PlaneMethod::adjugate;
    QuaternionMethod quaternion = QuaternionMethod::from_rotation;
    CubicRootMethod cubic = CubicRootMethod::closed_form;
    int refine_iterations = 5;  // at most this many Newton steps on Eq. (4), each kept only if it
                                // lowers the residual; they stop once converged
};

// Writes up to four poses to `poses` (room for 4 is required) and returns how many. Bearings
// may have any non-zero length. Never throws, never allocates; `status` (optional) says why
// the count is what it is.
int p3p(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3], CameraPose poses[4],
        P3PStatus* status = nullptr);
int p3p(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3], CameraPose poses[4],
        const P3POptions& options, P3PStatus* status = nullptr);

// PoseLib-style convenience: clears and fills `output`.
int p3p(const std::vector<Eigen::Vector3d>& bearings, const std::vector<Eigen::Vector3d>& points,
        std::vector<CameraPose>* output, P3PStatus* status = nullptr);

// Many problems at once: bearings and points are 9 n doubles each (problem i's y1 y2 y3 at
// bearings + 9 i, its x1 x2 x3 at points + 9 i). Problem i's pose k is written to
// poses + (4 i + k) kPoseDoubles in the flat pose layout (pose.hpp), its count to counts[i],
// its status (a P3PStatus value) to statuses[i] if statuses is not null. Returns the total
// number of poses. Default options. Several problems per vector: four per 256-bit vector on
// x86-64 CPUs with AVX2 (chosen at run time; LAMBDATWIST_FORCE_SSE2=1 in the environment,
// read once, forces SSE2), else two per 128-bit vector (SSE2, wasm_simd128 in the SIMD
// module); with exactly the poses, counts and statuses of p3p().
int p3p_batch(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts,
              std::uint8_t* statuses = nullptr);
// The instruction set p3p_batch runs on here: "avx2" or "sse2" (x86-64, chosen at run time),
// "wasm-simd128", or "scalar" (no vector unit: the lanes are plain doubles).
const char* p3p_batch_isa();
// The same, one problem at a time through p3p(): the reference for p3p_batch.
int p3p_batch_scalar(const double* bearings, const double* points, int n, double* poses, std::uint8_t* counts,
                     std::uint8_t* statuses = nullptr);

// The validity checks p3p applies before solving: `ok` if the input is solvable.
P3PStatus check_p3p_input(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3]);

}  // namespace lambdatwist
