// Tracking a square marker over the frames of a video: the right branch of the planar ambiguity
// on every frame, and a filtered pose for rendering.
//
// A marker seen under noise has two poses that fit its four corners almost equally well
// (marker.hpp); choosing per frame the one that fits better makes the drawn pose flip between
// them. The tracker keeps both branches as hypotheses, each with a constant-velocity Kalman filter
// on the pose (rotation about the marker's centre and translation, with their velocities), and
// scores them over time:
//   - each frame's candidates (solve_square_marker's one or two poses) are assigned to the two
//     hypotheses by rotation distance to their predictions;
//   - a hypothesis' score grows by the log likelihood of its candidate: the corners' fit,
//     -SSE / (2 sigma^2), and the candidate's agreement with the prediction, the Kalman
//     innovation's log density (the candidate's covariance is sigma^2 (J^T J)^-1, J the corners'
//     Jacobian, so a poorly seen tilt counts little);
//   - a branch can fall behind the other by at most `switch_penalty` (in log-odds) per frame, as in
//     a two-state Viterbi filter with that switching cost: a marker that really turns over is
//     followed within a few frames once its corners say so;
//   - the chosen branch is the one with the higher score; `pose` is that branch's candidate (the
//     least-squares fit of this frame's corners) fused with the branch's prediction at 6 times
//     its covariance: the candidate wherever the corners fix the pose (no lag), the prediction
//     along what they barely fix (a far marker's tilt); `smoothed` is the branch's filtered pose
//     (the prediction at its own covariance), whose gain follows each frame's own uncertainty.
// A gap longer than max_gap_ms, or reset(), starts over. Convention as everywhere:
// lambda * y = R * x + t, x in the marker's frame (marker.hpp's corner order).
//
// Nothing here throws or allocates after construction. Deterministic: the same frames give the
// same bits on every platform (+ - * / sqrt only).
#pragma once

#include <cstddef>

#include "lambdatwist/marker.hpp"

namespace lambdatwist {

struct MarkerTrackerOptions {
    double size = 0;  // the marker's side, world units (> 0); translations come out in them
    Camera camera{1, 1, 0, 0};
    // Standard deviation of the corners' noise, pixels; 0: estimated from the frames' residuals
    // (starting at 1 px).
    double corner_sigma = 0;
    // Process noise of the constant-velocity model: white angular acceleration, rad / s^2 per
    // sqrt(Hz), and linear acceleration in marker sides / s^2 per sqrt(Hz).
    double rotation_noise = 0.5;
    double translation_noise = 10;
    double switch_penalty = 8;   // log-odds a change of branch costs per frame
    double settle_margin = 4.6;  // log-odds (about 99 to 1) from which the branch counts as settled
    double max_gap_ms = 500;     // no corners for longer than this: the next frame starts over
};

// What update() returns. alignas(32) and the poses first, at multiples of 32 bytes: the same
// layout whatever alignment Eigen gives CameraPose (see MarkerPose).
struct alignas(32) MarkerTrackResult {
    MarkerPose poses[2];  // this frame's candidates, as solve_square_marker gives them (best fit first)
    MarkerPose pose;      // this frame's pose on the chosen branch (see above), when has_pose
    CameraPose smoothed;  // the chosen branch's filtered pose, when has_smoothed
    double angular_velocity[3] = {0, 0, 0};  // filtered, rad / s, camera axes (about the marker's centre)
    double velocity[3] = {0, 0, 0};          // filtered, world units / s, camera axes
    double margin = 0;                       // log-odds of the chosen branch against the other (at most 1e3)
    double corner_sigma = 1;                 // the corner noise in use, pixels
    int count = 0;                           // number of candidates (0, 1, 2)
    PnPStatus frame_status = PnPStatus::ok;  // solve_square_marker's status (ok: count > 0)
    int branch = 0;         // index of the chosen candidate in poses; -1: the chosen branch's candidate is the
                            // least-squares minimum nearest its prediction, which poses lacks
    int frames = 0;         // frames with corners in the current track
    bool has_pose = false;  // corners given and solved
    bool has_smoothed = false;
    bool predicted = false;  // smoothed is a prediction (a frame without corners, within max_gap_ms)
    bool settled = false;    // margin >= settle_margin, or a single candidate
    bool restarted = false;  // this frame started a track (first frame, after reset() or a gap)
};
static_assert(offsetof(MarkerTrackResult, smoothed) == 480 && sizeof(MarkerTrackResult) == 704,
              "MarkerTrackResult layout");

namespace detail {
// One branch hypothesis of the tracker (src/tracking/pose_filter.hpp).
struct TrackState {
    double R[9], t[3];
    double w[3], v[3];  // angular and linear velocity
    double P[12][12];   // covariance of (rotation, translation, angular velocity, velocity)
    double score;       // log-odds against the better hypothesis (0 for the better one)
};
}  // namespace detail

class MarkerTracker {
public:
    // ok, or why the options are unusable: invalid_argument (size not in (0, 1e100], a noise,
    // penalty, margin or gap not in [0, 1e100]), invalid_camera, non_finite_input (size NaN).
    static PnPStatus check(const MarkerTrackerOptions& options);

    explicit MarkerTracker(const MarkerTrackerOptions& options);

    // One frame: corners (8 pixels in solve_square_marker's order) or null when the marker was not
    // detected, at time_ms (any origin; must increase from frame to frame). Returns
    //   ok                 *out filled (has_pose when corners were given and solve_square_marker
    //                      found a pose; frame_status says why not otherwise);
    //   invalid_argument   time_ms not greater than the last frame's, or the options failed check(),
    //                      or out null;
    //   non_finite_input   time_ms or a corner NaN or infinite.
    // On anything but ok the tracker's state is unchanged and *out is reset.
    PnPStatus update(const double* corners, double time_ms, MarkerTrackResult* out);

    void reset();

private:
    MarkerTrackerOptions options_;
    PnPStatus options_status_;
    bool tracking_ = false;
    bool has_time_ = false;
    double last_time_ = 0;  // ms, of the last frame (with or without corners)
    double last_seen_ = 0;  // ms, of the last frame with a pose
    int frames_ = 0;
    int chosen_ = 0;         // the hypothesis last chosen
    double sigma2_sum_ = 0;  // running estimate of the corner variance (weighted sum, weight)
    double sigma2_weight_ = 0;
    detail::TrackState h_[2];
};

}  // namespace lambdatwist
