// MarkerTracker (lambdatwist/marker_tracker.hpp): two branch hypotheses, each a constant-velocity
// Kalman filter (pose_filter.hpp), scored frame by frame.
#include "lambdatwist/marker_tracker.hpp"

#include <cmath>

#include "math/portable_math.hpp"
#include "robust/pnp_problem.hpp"
#include "robust/point_loops.hpp"
#include "planar/planar.hpp"
#include "robust/robust_lm.hpp"
#include "tracking/pose_filter.hpp"

namespace lambdatwist {

namespace {

using Hypothesis = detail::TrackState;

// An innovation beyond this Mahalanobis distance squared (6 degrees of freedom; p < 1e-6) is not
// motion the filter explains: the hypothesis starts again at its candidate, and its score counts
// the innovation as this value. Loose, because a far marker's candidates scatter in tilt well
// beyond the Gaussian that the corners' information describes.
constexpr double kGate = 40;
constexpr double kMarginCap = 1e3;
// The weight of the innovation's log density in a hypothesis' score. The two branches' candidates
// are fitted to the same noisy corners (nearly mirror images of each other), so their innovations
// are not independent evidence: at full weight their noise outweighs the corners' fit, at a
// half the branch choice is right more often (docs/benchmarks.md, tracking).
constexpr double kMotionWeight = 0.5;
// The LM from a hypothesis' prediction towards its own minimum: plain least squares (a huge
// threshold), three iterations: the result is a measurement for the filter to fuse, and stopping
// early keeps it in the basin of the prediction (docs/benchmarks.md, tracking).
constexpr detail::LMSettings kRescueLM{3, 1e150, RobustLoss::truncated, 1e-16, 1e-8};
// pose's prior: the chosen hypothesis' prediction with its covariance times this (the smoothed
// pose has it at 1): large enough that pose follows the corners wherever they fix it, small
// enough to hold a far marker's tilt, which they barely fix, near the motion's.
constexpr double kPoseInflation = 6;
// The corner-variance estimate: each frame adds the best candidate's SSE / 2 (8 residuals, 6
// parameters), old frames fade with this factor; a prior of 1 px^2 with the weight of 2 frames;
// floored so that noise-free corners do not make the likelihood infinitely sharp.
constexpr double kSigmaFade = 0.97;
constexpr double kSigmaPriorWeight = 2;
constexpr double kMinSigma2 = 0.05 * 0.05;

// Options are bounded so that their squares and products with the size stay finite.
constexpr double kMaxOption = 1e100;
bool in_range(double x) { return x >= 0 && x <= kMaxOption; }

// W = J^T J / sigma^2 of the corners at pose m (J: 8 x 6, robust_lm's columns), for a pose whose
// corners are all in front of the camera (a finite sum of squared errors).
void corner_information(const detail::PnPProblem& pb, const detail::PoseRt& m, double sigma2, double W[36]) {
    double g[6];
    detail::normal_equations(pb, m, RobustLoss::truncated, 1e300, nullptr, W, g);
    for (int a = 0; a < 6; ++a)
        for (int b = a; b < 6; ++b) W[6 * a + b] = W[6 * b + a] = W[6 * a + b] / sigma2;
}

// 3 - trace(Ra Rb^T): a monotonic function of the angle between two rotations.
double rotation_distance(const double Ra[9], const double Rb[9]) {
    double tr = 0;
    for (int i = 0; i < 9; ++i) tr += Ra[i] * Rb[i];
    return 3 - tr;
}

void to_array(const CameraPose& p, double R[9], double t[3]) {
    const detail::PoseRt P = detail::to_rt(p);
    for (int i = 0; i < 9; ++i) R[i] = P.R[i];
    for (int i = 0; i < 3; ++i) t[i] = P.t[i];
}

CameraPose to_pose(const double R[9], const double t[3]) {
    detail::PoseRt P;
    for (int i = 0; i < 9; ++i) P.R[i] = R[i];
    for (int i = 0; i < 3; ++i) P.t[i] = t[i];
    return detail::to_camera_pose(P);
}

// This frame's candidates as every hypothesis sees them.
struct Frame {
    const detail::PnPProblem* pb;
    int count;
    double R[2][9], t[2][3], W[2][36], emission[2];
    double sigma2;
    double rot2, trans2, wvar, vvar;  // a fresh hypothesis' covariance
};

// Hypothesis `predicted` following candidate j of the frame: what it would fuse, computed without
// changing it (the chosen hypothesis' prediction still gives pose its prior).
struct Step {
    detail::Innovation in;     // of the measurement against the prediction (when fused)
    double R[9], t[3], W[36];  // the measurement
    double gain;               // this frame's log-likelihood: the fit and the weighted innovation density
    bool fused;                // false: beyond the gate, started again at the measurement (fresh)
    bool own;                  // the measurement is its own minimum (own_pose), not candidate j
    MarkerPose own_pose;
    Hypothesis fresh;  // when not fused: the new start
};

void follow(const Hypothesis& predicted, const Frame& f, int j, bool seek_other, Step* s) {
    const double* R = f.R[j];
    const double* t = f.t[j];
    const double* W = f.W[j];
    double em = f.emission[j];
    s->own = false;
    detail::innovate(predicted, R, t, W, &s->in);
    double m = s->in.mahalanobis, log_det = s->in.log_det;
    // The candidate is far from this hypothesis' prediction, or the other branch is missing
    // (solve_square_marker's two starts can fall into one minimum) and this hypothesis is the
    // one farther from the candidate: a few LM steps from the prediction, if they reach another
    // pose, give this hypothesis' measurement.
    double own_R[9], own_t[3], own_W[36];
    if (seek_other || !(m <= kGate)) {
        detail::PoseRt P;
        for (int k = 0; k < 9; ++k) P.R[k] = predicted.R[k];
        for (int k = 0; k < 3; ++k) P.t[k] = predicted.t[k];
        detail::robust_lm(*f.pb, kRescueLM, &P);
        const CameraPose found = detail::to_camera_pose(P);
        const detail::PoseRt found_rt = detail::to_rt(found);
        const double cost = detail::sum_squared_errors(*f.pb, found_rt);  // +inf: a corner behind the camera
        for (int k = 0; k < 9; ++k) own_R[k] = found_rt.R[k];
        for (int k = 0; k < 3; ++k) own_t[k] = found_rt.t[k];
        if (std::isfinite(cost) && rotation_distance(own_R, R) > 1e-8) {
            corner_information(*f.pb, found_rt, f.sigma2, own_W);
            R = own_R;
            t = own_t;
            W = own_W;
            em = -0.5 * cost / f.sigma2;
            detail::innovate(predicted, R, t, W, &s->in);
            m = s->in.mahalanobis;
            log_det = s->in.log_det;
            s->own = true;
            s->own_pose = MarkerPose{found, std::sqrt(0.25 * cost)};
        }
    }
    if (!(m <= kGate)) {  // not motion this filter explains: start again at the measurement
        detail::start(&s->fresh, R, t, f.rot2, f.trans2, f.wvar, f.vvar);
        double ld;
        detail::fuse(&s->fresh, R, t, W, &ld);
        m = kGate;
        if (!std::isfinite(log_det)) log_det = ld;
    }
    for (int k = 0; k < 9; ++k) s->R[k] = R[k];
    for (int k = 0; k < 3; ++k) s->t[k] = t[k];
    for (int k = 0; k < 36; ++k) s->W[k] = W[k];
    s->fused = m < kGate;
    s->gain = em - kMotionWeight * 0.5 * (m + log_det);
}

}  // namespace

PnPStatus MarkerTracker::check(const MarkerTrackerOptions& o) {
    if (std::isnan(o.size)) return PnPStatus::non_finite_input;
    if (!(o.size > 0 && o.size <= kMaxOption)) return PnPStatus::invalid_argument;
    if (detail::check_camera(o.camera) != PnPStatus::ok) return PnPStatus::invalid_camera;
    if (!in_range(o.corner_sigma) || !in_range(o.rotation_noise) || !in_range(o.translation_noise) ||
        !in_range(o.switch_penalty) || !in_range(o.settle_margin) || !in_range(o.max_gap_ms))
        return PnPStatus::invalid_argument;
    return PnPStatus::ok;
}

MarkerTracker::MarkerTracker(const MarkerTrackerOptions& options) : options_(options), options_status_(check(options)) {
    reset();
}

void MarkerTracker::reset() {
    tracking_ = false;
    has_time_ = false;
    last_time_ = last_seen_ = 0;
    frames_ = 0;
    chosen_ = 0;
    sigma2_sum_ = 0;
    sigma2_weight_ = 0;
    for (Hypothesis& h : h_) detail::start(&h, CameraPose().R.data(), CameraPose().t.data(), 1, 1, 1, 1);
}

PnPStatus MarkerTracker::update(const double* corners, double time_ms, MarkerTrackResult* out) {
    if (!out) return PnPStatus::invalid_argument;
    *out = MarkerTrackResult();
    if (options_status_ != PnPStatus::ok) return PnPStatus::invalid_argument;
    if (!std::isfinite(time_ms)) return PnPStatus::non_finite_input;
    if (corners && !detail::all_finite(corners, 8)) return PnPStatus::non_finite_input;
    if (has_time_ && !(time_ms > last_time_)) return PnPStatus::invalid_argument;
    has_time_ = true;
    last_time_ = time_ms;

    const MarkerTrackerOptions& o = options_;
    const double sigma2_now = std::fmax(
        kMinSigma2, o.corner_sigma > 0 ? o.corner_sigma * o.corner_sigma
                                       : (sigma2_sum_ + kSigmaPriorWeight) / (sigma2_weight_ + kSigmaPriorWeight));
    out->corner_sigma = std::sqrt(sigma2_now);
    const bool within_gap = tracking_ && time_ms - last_seen_ <= o.max_gap_ms;
    const double dt = (time_ms - last_seen_) * 1e-3;
    const double q_rot = o.rotation_noise * o.rotation_noise;
    const double q_trans = (o.translation_noise * o.size) * (o.translation_noise * o.size);

    // The candidates, each with its corners' J^T J from the solver's last LM iteration, and the
    // corners as the solver prepared them (for the rescue LM and the fit of the fused pose).
    Frame f;
    const detail::PnPProblem* problem = nullptr;
    if (corners) {
        double H[2][36];
        out->count = detail::square_marker(corners, o.size, o.camera, out->poses, &out->frame_status, H, &problem);
        for (int j = 0; j < out->count; ++j)
            for (int k = 0; k < 36; ++k) f.W[j][k] = H[j][k] / sigma2_now;
    } else {
        out->frame_status = PnPStatus::ok;
    }
    const bool usable = out->count > 0;

    if (!usable) {  // no pose this frame: predict the chosen branch, state unchanged
        if (within_gap) {
            Hypothesis h = h_[chosen_];
            detail::predict(&h, dt, q_rot, q_trans);
            out->smoothed = to_pose(h.R, h.t);
            out->has_smoothed = out->predicted = true;
            for (int i = 0; i < 3; ++i) out->angular_velocity[i] = h.w[i], out->velocity[i] = h.v[i];
            out->frames = frames_;
        }
        return PnPStatus::ok;
    }

    // Candidates j: emission -SSE / (2 sigma^2); SSE = 4 rms^2.
    f.pb = problem;
    const detail::PnPProblem& pb = *problem;
    f.count = out->count;
    f.sigma2 = sigma2_now;
    for (int j = 0; j < out->count; ++j) {
        const double rms = out->poses[j].rms_error;
        f.emission[j] = -2 * rms * rms / sigma2_now;
        to_array(out->poses[j].pose, f.R[j], f.t[j]);
    }
    // Broad start: 0.5 rad, half the distance, 3 rad/s, 10 sides/s (standard deviations).
    const double dist2 = f.t[0][0] * f.t[0][0] + f.t[0][1] * f.t[0][1] + f.t[0][2] * f.t[0][2];
    f.rot2 = 0.25;
    f.trans2 = 0.25 * dist2;
    f.wvar = 9;
    f.vvar = 100 * o.size * o.size;

    const bool restart = !within_gap;
    if (restart) {
        for (int i = 0; i < 2; ++i) {
            const int j = i < out->count ? i : 0;
            detail::start(&h_[i], f.R[j], f.t[j], f.rot2, f.trans2, f.wvar, f.vvar);
            double ld;
            detail::fuse(&h_[i], f.R[j], f.t[j], f.W[j], &ld);
            h_[i].score = f.emission[j];
        }
        tracking_ = true;
        frames_ = 0;
        out->restarted = true;
        chosen_ = h_[0].score >= h_[1].score ? 0 : 1;
        out->branch = out->count == 2 ? chosen_ : 0;
        out->pose = out->poses[out->branch];
    } else {
        // Predicted in place: h_ holds the predictions until the chosen one has given pose its prior.
        Hypothesis* predicted = h_;
        for (int i = 0; i < 2; ++i) detail::predict(&h_[i], dt, q_rot, q_trans);
        // Hypothesis i follows candidate assign[i]: the pairing with the smaller total rotation
        // distance to the predictions (one candidate: both follow it).
        int assign[2] = {0, 0};
        bool seek_other[2] = {false, false};
        if (out->count == 1) {
            const double d0 = rotation_distance(predicted[0].R, f.R[0]);
            const double d1 = rotation_distance(predicted[1].R, f.R[0]);
            seek_other[d0 <= d1 ? 1 : 0] = true;
        } else {
            const double straight =
                rotation_distance(predicted[0].R, f.R[0]) + rotation_distance(predicted[1].R, f.R[1]);
            const double crossed =
                rotation_distance(predicted[0].R, f.R[1]) + rotation_distance(predicted[1].R, f.R[0]);
            assign[0] = straight <= crossed ? 0 : 1;
            assign[1] = 1 - assign[0];
        }
        Step step[2];
        for (int i = 0; i < 2; ++i) follow(predicted[i], f, assign[i], seek_other[i], &step[i]);
        const double best_old = std::fmax(h_[0].score, h_[1].score);
        double score[2];
        for (int i = 0; i < 2; ++i) score[i] = step[i].gain + std::fmax(h_[i].score, best_old - o.switch_penalty);
        const double top = std::fmax(score[0], score[1]);
        for (int i = 0; i < 2; ++i) score[i] -= top;
        if (score[1 - chosen_] > score[chosen_]) chosen_ = 1 - chosen_;
        // Both hypotheses follow one candidate: they are the same branch now.
        if (out->count == 1) chosen_ = score[0] >= score[1] ? 0 : 1;
        const Step& c = step[chosen_];
        out->branch = c.own ? -1 : assign[chosen_];
        // pose: the chosen measurement fused with the prediction at kPoseInflation times its
        // covariance: the measurement where the corners fix the pose, the prediction along what
        // they barely fix (a far marker's tilt).
        double fR[9], ft[3];
        out->pose = c.own ? c.own_pose : out->poses[assign[chosen_]];
        if (c.fused && detail::fused_pose(predicted[chosen_], kPoseInflation, c.R, c.t, c.W, fR, ft)) {
            const CameraPose fp = to_pose(fR, ft);
            const double cost = detail::sum_squared_errors(pb, detail::to_rt(fp));
            if (std::isfinite(cost)) out->pose = MarkerPose{fp, std::sqrt(0.25 * cost)};
        }
        for (int i = 0; i < 2; ++i) {
            if (step[i].fused)
                detail::apply(&h_[i], step[i].in);
            else
                h_[i] = step[i].fresh;
            h_[i].score = score[i];
        }
    }
    ++frames_;
    last_seen_ = time_ms;
    // The corner variance: the best candidate's SSE / 2 per frame.
    const double best_rms = out->poses[0].rms_error;
    sigma2_sum_ = kSigmaFade * sigma2_sum_ + 2 * best_rms * best_rms;
    sigma2_weight_ = kSigmaFade * sigma2_weight_ + 1;

    const Hypothesis& c = h_[chosen_];
    out->has_pose = true;
    out->has_smoothed = true;
    out->smoothed = to_pose(c.R, c.t);
    for (int i = 0; i < 3; ++i) out->angular_velocity[i] = c.w[i], out->velocity[i] = c.v[i];
    const double margin = c.score - h_[1 - chosen_].score;
    out->margin = std::fmin(margin, kMarginCap);
    out->settled = out->count == 1 || margin >= o.settle_margin;
    out->frames = frames_;
    return PnPStatus::ok;
}

}  // namespace lambdatwist
