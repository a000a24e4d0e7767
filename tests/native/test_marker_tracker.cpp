// MarkerTracker (lambdatwist/marker_tracker.hpp) on the tracking scenario's sequences
// (eval/track_scenario.hpp) and on sequences built here: deterministic bits, the truth followed on
// noise-free sequences, frames without corners, gaps and reset(), the statuses of bad input with
// the state unchanged after it, each option's documented effect, and a marker that really turns
// over onto the other branch of the planar ambiguity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "lambdatwist/eval/track_scenario.hpp"
#include "lambdatwist/marker.hpp"
#include "lambdatwist/marker_tracker.hpp"
#include "lambdatwist/random.hpp"
#include "special_values.hpp"

using namespace lambdatwist;

namespace {

constexpr double kPi = 3.14159265358979323846;

MarkerTrackerOptions scenario_options() {
    MarkerTrackerOptions o;
    o.size = kTrackMarkerSize;
    o.camera = Camera{kTrackCamera.fx, kTrackCamera.fy, kTrackCamera.cx, kTrackCamera.cy};
    return o;
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    const double c = std::fmax(-1.0, std::fmin(1.0, ((a * b.transpose()).trace() - 1) / 2));
    return std::acos(c) * 180 / kPi;
}

// Every value of a result, in a fixed order, for comparisons bit for bit.
std::vector<double> values(const MarkerTrackResult& r) {
    std::vector<double> v;
    const auto pose = [&](const CameraPose& p) {
        v.insert(v.end(), p.R.data(), p.R.data() + 9);
        v.insert(v.end(), p.t.data(), p.t.data() + 3);
        v.insert(v.end(), p.q.data(), p.q.data() + 4);
    };
    for (const MarkerPose& p : r.poses) pose(p.pose), v.push_back(p.rms_error);
    pose(r.pose.pose);
    v.push_back(r.pose.rms_error);
    pose(r.smoothed);
    v.insert(v.end(), r.angular_velocity, r.angular_velocity + 3);
    v.insert(v.end(), r.velocity, r.velocity + 3);
    for (double x :
         {r.margin, r.corner_sigma, static_cast<double>(r.count), static_cast<double>(static_cast<int>(r.frame_status)),
          static_cast<double>(r.branch), static_cast<double>(r.frames), static_cast<double>(r.has_pose),
          static_cast<double>(r.has_smoothed), static_cast<double>(r.predicted), static_cast<double>(r.settled),
          static_cast<double>(r.restarted)})
        v.push_back(x);
    return v;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every frame's result of a tracker with these options on the frames.
std::vector<MarkerTrackResult> run(const MarkerTrackerOptions& o, const std::vector<TrackFrame>& frames) {
    MarkerTracker tracker(o);
    std::vector<MarkerTrackResult> out(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const PnPStatus s =
            tracker.update(frames[k].detected ? frames[k].corners : nullptr, frames[k].time_ms, &out[k]);
        EXPECT_EQ(s, PnPStatus::ok) << k;
    }
    return out;
}

// The four corners' pixels of a marker of side `size` at pose p (solve_square_marker's order).
void project_corners(const CameraPose& p, double size, const Camera& c, double out[8]) {
    const double h = 0.5 * size;
    const double X[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
    for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d x = p.R * Eigen::Vector3d(X[i][0], X[i][1], 0) + p.t;
        out[2 * i] = c.fx * x(0) / x(2) + c.cx;
        out[2 * i + 1] = c.fy * x(1) / x(2) + c.cy;
    }
}

// Standard normal draws (Marsaglia's polar method) from the project's generator.
double normal(Xoshiro256& g) {
    for (;;) {
        const double u = g.uniform(-1, 1), v = g.uniform(-1, 1), s = u * u + v * v;
        if (s > 0 && s < 1) return u * std::sqrt(-2 * std::log(s) / s);
    }
}

// How often the chosen pose jumps by more than 5 degrees from one frame with a pose to the next
// (the tracking scenario's markers turn by far less from frame to frame).
int jumps(const std::vector<MarkerTrackResult>& r) {
    int n = 0;
    for (std::size_t k = 1; k < r.size(); ++k)
        if (r[k].has_pose && r[k - 1].has_pose && !r[k].restarted &&
            angle_deg(r[k].pose.pose.R, r[k - 1].pose.pose.R) > 5)
            ++n;
    return n;
}

TEST(MarkerTracker, TheSameFramesGiveTheSameBits) {
    for (std::uint64_t s = 0; s < 3; ++s) {
        const std::vector<TrackFrame> frames = generate_track_sequence(11, s, 1);
        const std::vector<MarkerTrackResult> a = run(scenario_options(), frames);
        const std::vector<MarkerTrackResult> b = run(scenario_options(), generate_track_sequence(11, s, 1));
        for (std::size_t k = 0; k < a.size(); ++k) ASSERT_TRUE(same_bits(values(a[k]), values(b[k]))) << s << " " << k;
    }
}

TEST(MarkerTracker, FollowsNoiseFreeSequencesWithinHalfADegree) {
    int checked = 0;
    double worst = 0;
    for (std::uint64_t s = 0; s < 8; ++s) {
        const std::vector<TrackFrame> frames = generate_track_sequence(9, s, 0);
        const std::vector<MarkerTrackResult> r = run(scenario_options(), frames);
        int since_restart = 0;
        for (std::size_t k = 0; k < frames.size(); ++k) {
            if (r[k].restarted) since_restart = 0;
            if (!frames[k].detected) continue;
            ASSERT_TRUE(r[k].has_pose) << s << " " << k;
            EXPECT_EQ(r[k].frame_status, PnPStatus::ok);
            if (++since_restart <= 3) continue;  // the first frames of a track
            worst = std::fmax(worst, angle_deg(r[k].pose.pose.R, frames[k].R));
            ++checked;
        }
    }
    EXPECT_GT(checked, 1500);
    EXPECT_LT(worst, 0.5);
}

// A static marker, seen for a while: the frames' corners from one pose with noise.
std::vector<TrackFrame> static_marker(int count, double sigma, std::uint64_t seed) {
    CameraPose p;
    p.R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.4, 0).normalized()).toRotationMatrix();
    p.t = Eigen::Vector3d(0.02, -0.01, 0.6);
    const Camera c = scenario_options().camera;
    double exact[8];
    project_corners(p, kTrackMarkerSize, c, exact);
    Xoshiro256 g(seed);
    std::vector<TrackFrame> frames(count);
    for (int k = 0; k < count; ++k) {
        frames[k].time_ms = k * kTrackFrameMs;
        frames[k].detected = true;
        frames[k].R = p.R;
        frames[k].t = p.t;
        for (int i = 0; i < 8; ++i) frames[k].corners[i] = exact[i] + sigma * normal(g);
    }
    return frames;
}

TEST(MarkerTracker, PredictsWithoutCornersAndStartsOverAfterAGapOrReset) {
    std::vector<TrackFrame> frames = static_marker(40, 0.5, 3);
    MarkerTracker t(scenario_options());  // max_gap_ms 500
    MarkerTrackResult r;
    for (int k = 0; k < 10; ++k) ASSERT_EQ(t.update(frames[k].corners, frames[k].time_ms, &r), PnPStatus::ok);
    EXPECT_EQ(r.frames, 10);
    EXPECT_FALSE(r.restarted);
    const MarkerTrackResult last = r;
    // No corners within the gap: a prediction of the chosen branch, no pose, the track kept.
    ASSERT_EQ(t.update(nullptr, 400, &r), PnPStatus::ok);
    EXPECT_FALSE(r.has_pose);
    EXPECT_TRUE(r.has_smoothed);
    EXPECT_TRUE(r.predicted);
    EXPECT_EQ(r.count, 0);
    EXPECT_EQ(r.frame_status, PnPStatus::ok);
    EXPECT_EQ(r.frames, 10);
    EXPECT_LT(angle_deg(r.smoothed.R, last.smoothed.R), 5);
    // Corners again 500 ms after the last pose (not more): the same track.
    ASSERT_EQ(t.update(frames[10].corners, 9 * kTrackFrameMs + 500, &r), PnPStatus::ok);
    EXPECT_FALSE(r.restarted);
    EXPECT_EQ(r.frames, 11);
    // More than 500 ms without a pose: no prediction, then a new track.
    const double seen = 9 * kTrackFrameMs + 500;
    ASSERT_EQ(t.update(nullptr, seen + 501, &r), PnPStatus::ok);
    EXPECT_FALSE(r.has_smoothed);
    EXPECT_FALSE(r.predicted);
    ASSERT_EQ(t.update(frames[11].corners, seen + 534, &r), PnPStatus::ok);
    EXPECT_TRUE(r.restarted);
    EXPECT_EQ(r.frames, 1);
    // reset(): any time next, and the bits of a fresh tracker.
    ASSERT_EQ(t.update(frames[12].corners, seen + 567, &r), PnPStatus::ok);
    t.reset();
    MarkerTracker fresh(scenario_options());
    for (int k = 13; k < 20; ++k) {
        MarkerTrackResult a, b;
        ASSERT_EQ(t.update(frames[k].corners, k, &a), PnPStatus::ok);
        ASSERT_EQ(fresh.update(frames[k].corners, k, &b), PnPStatus::ok);
        EXPECT_EQ(a.restarted, k == 13);
        ASSERT_TRUE(same_bits(values(a), values(b))) << k;
    }
}

TEST(MarkerTracker, BadOptionsGiveTheirStatus) {
    const MarkerTrackerOptions good = scenario_options();
    EXPECT_EQ(MarkerTracker::check(good), PnPStatus::ok);
    struct Case {
        void (*edit)(MarkerTrackerOptions&);
        PnPStatus status;
    };
    const Case cases[] = {
        {[](MarkerTrackerOptions& o) { o.size = 0; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.size = -0.1; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.size = kInf; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.size = kNaN; }, PnPStatus::non_finite_input},
        {[](MarkerTrackerOptions& o) { o.camera.fx = 0; }, PnPStatus::invalid_camera},
        {[](MarkerTrackerOptions& o) { o.camera.fy = kNaN; }, PnPStatus::invalid_camera},
        {[](MarkerTrackerOptions& o) { o.camera.k1 = kInf; }, PnPStatus::invalid_camera},
        {[](MarkerTrackerOptions& o) { o.corner_sigma = -1; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.corner_sigma = kNaN; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.rotation_noise = -1e-9; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.translation_noise = kInf; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.switch_penalty = kNaN; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.settle_margin = -kInf; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.max_gap_ms = -1; }, PnPStatus::invalid_argument},
        // Bounded at 1e100, so that squares and products with the size stay finite.
        {[](MarkerTrackerOptions& o) { o.size = 1e101; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.corner_sigma = 1e300; }, PnPStatus::invalid_argument},
        {[](MarkerTrackerOptions& o) { o.rotation_noise = 1e200; }, PnPStatus::invalid_argument},
    };
    const std::vector<TrackFrame> frames = static_marker(2, 0.5, 1);
    for (const Case& c : cases) {
        MarkerTrackerOptions o = good;
        c.edit(o);
        EXPECT_EQ(MarkerTracker::check(o), c.status);
        // A tracker made with them refuses every frame, and resets *out.
        MarkerTracker t(o);
        MarkerTrackResult r;
        r.frames = 99;
        EXPECT_EQ(t.update(frames[0].corners, 0, &r), PnPStatus::invalid_argument);
        EXPECT_EQ(t.update(nullptr, 1, &r), PnPStatus::invalid_argument);
        EXPECT_TRUE(same_bits(values(r), values(MarkerTrackResult())));
    }
    // Zero noise, penalty, margin and gap are valid.
    MarkerTrackerOptions zero = good;
    zero.corner_sigma = zero.rotation_noise = zero.translation_noise = 0;
    zero.switch_penalty = zero.settle_margin = zero.max_gap_ms = 0;
    EXPECT_EQ(MarkerTracker::check(zero), PnPStatus::ok);
    MarkerTrackerOptions large = good;
    large.corner_sigma = large.rotation_noise = large.translation_noise = 1e100;
    large.switch_penalty = large.settle_margin = large.max_gap_ms = 1e100;
    EXPECT_EQ(MarkerTracker::check(large), PnPStatus::ok);
}

TEST(MarkerTracker, BadFramesGiveTheirStatusAndLeaveTheStateUnchanged) {
    const std::vector<TrackFrame> frames = generate_track_sequence(13, 2, 1);
    MarkerTracker hit(scenario_options()), clean(scenario_options());
    int bad_calls = 0;
    double last_time = -kInf;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const TrackFrame& f = frames[k];
        const double* corners = f.detected ? f.corners : nullptr;
        if (k > 0 && k % 7 == 0) {
            MarkerTrackResult r;
            const auto expect_rejected = [&](const double* c, double time, PnPStatus status) {
                r.frames = 99;
                EXPECT_EQ(hit.update(c, time, &r), status) << k;
                EXPECT_TRUE(same_bits(values(r), values(MarkerTrackResult()))) << "*out reset, frame " << k;
                ++bad_calls;
            };
            double c[8];
            std::memcpy(c, f.corners, sizeof c);
            c[k % 8] = k % 3 == 0 ? kNaN : (k % 3 == 1 ? kInf : -kInf);
            expect_rejected(c, f.time_ms, PnPStatus::non_finite_input);
            expect_rejected(corners, kNaN, PnPStatus::non_finite_input);
            expect_rejected(nullptr, kInf, PnPStatus::non_finite_input);
            expect_rejected(corners, -kInf, PnPStatus::non_finite_input);
            expect_rejected(corners, last_time, PnPStatus::invalid_argument);  // equal
            expect_rejected(nullptr, last_time - 1, PnPStatus::invalid_argument);
            expect_rejected(corners, -1e300, PnPStatus::invalid_argument);
            EXPECT_EQ(hit.update(corners, f.time_ms, nullptr), PnPStatus::invalid_argument);
        }
        MarkerTrackResult a, b;
        ASSERT_EQ(hit.update(corners, f.time_ms, &a), PnPStatus::ok) << k;
        ASSERT_EQ(clean.update(corners, f.time_ms, &b), PnPStatus::ok) << k;
        ASSERT_TRUE(same_bits(values(a), values(b))) << "frame " << k;
        last_time = f.time_ms;
    }
    EXPECT_GT(bad_calls, 200);
}

// Each option alone changes the output, in its documented direction.
TEST(MarkerTracker, CornerSigmaFixedOrEstimated) {
    const std::vector<TrackFrame> frames = generate_track_sequence(17, 1, 0.5);
    MarkerTrackerOptions fixed = scenario_options();
    fixed.corner_sigma = 0.7;
    const std::vector<MarkerTrackResult> a = run(fixed, frames), e = run(scenario_options(), frames);
    int estimated = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        EXPECT_EQ(a[k].corner_sigma, std::sqrt(0.7 * 0.7)) << k;
        if (!e[k].has_pose || e[k].frames < 60) continue;
        // The estimate from the residuals: near the corners' true noise, 0.5 px.
        EXPECT_GT(e[k].corner_sigma, 0.35) << k;
        EXPECT_LT(e[k].corner_sigma, 0.65) << k;
        ++estimated;
    }
    EXPECT_GT(estimated, 100);
    // Estimated: from 1 px on the first frame.
    EXPECT_EQ(e[0].corner_sigma, 1);
    EXPECT_TRUE(e[0].restarted);
}

TEST(MarkerTracker, ShorterMaxGapStartsOver) {
    std::vector<TrackFrame> frames = static_marker(30, 0.5, 5);
    for (int k = 10; k < 19; ++k) frames[k].detected = false;  // 300 ms without corners
    MarkerTrackerOptions shorter = scenario_options();
    shorter.max_gap_ms = 250;
    const std::vector<MarkerTrackResult> d = run(scenario_options(), frames), s = run(shorter, frames);
    EXPECT_FALSE(d[19].restarted);
    EXPECT_EQ(d[19].frames, 11);
    EXPECT_TRUE(d[18].predicted);
    EXPECT_TRUE(s[19].restarted);
    EXPECT_EQ(s[19].frames, 1);
    EXPECT_FALSE(s[18].predicted);  // 300 ms > 250 ms: no prediction either
    EXPECT_TRUE(s[16].predicted);   // 233 ms: still within it
}

TEST(MarkerTracker, ProcessNoiseSetsHowCloselyTheSmoothedPoseFollows) {
    // Mean angle (rotation_noise) and distance (translation_noise) between the smoothed pose and
    // the frame's pose: larger process noise, closer.
    const auto gap = [](MarkerTrackerOptions o, bool rotation) {
        double sum = 0;
        int n = 0;
        for (std::uint64_t s = 0; s < 4; ++s) {
            for (const MarkerTrackResult& r : run(o, generate_track_sequence(21, s, 1))) {
                if (!r.has_pose || r.frames <= 5) continue;
                sum += rotation ? angle_deg(r.pose.pose.R, r.smoothed.R) : (r.pose.pose.t - r.smoothed.t).norm();
                ++n;
            }
        }
        return sum / n;
    };
    MarkerTrackerOptions o = scenario_options();
    double previous = kInf;
    for (double q : {0.5, 6.0, 60.0}) {
        o.rotation_noise = q;
        const double g = gap(o, true);
        EXPECT_LT(g, previous) << "rotation_noise " << q;
        previous = g;
    }
    o = scenario_options();
    previous = kInf;
    for (double q : {1.0, 10.0, 100.0}) {
        o.translation_noise = q;
        const double g = gap(o, false);
        EXPECT_LT(g, previous) << "translation_noise " << q;
        previous = g;
    }
}

TEST(MarkerTracker, SettleMarginSetsWhenTheBranchIsSettled) {
    const std::vector<TrackFrame> frames = generate_track_sequence(23, 0, 1);
    int previous = 1 << 30;
    for (double m : {0.0, 4.6, 50.0}) {
        MarkerTrackerOptions o = scenario_options();
        o.settle_margin = m;
        int settled = 0;
        for (const MarkerTrackResult& r : run(o, frames)) {
            if (!r.has_pose) continue;
            EXPECT_EQ(r.settled, r.count == 1 || r.margin >= m);
            settled += r.settled;
        }
        EXPECT_LT(settled, previous) << "settle_margin " << m;
        previous = settled;
    }
}

// The marker turns over: from frame `turn` on, the true pose is the other branch of the planar
// ambiguity of the first pose (solve_square_marker's second pose on its noise-free corners), and
// the corners are that pose's. Returns the first frame from which the tracker's pose stays nearer
// the new truth than the old one, relative to `turn` (-1: never).
struct Turnover {
    CameraPose before, after;
    std::vector<TrackFrame> frames;
};

Turnover turnover(double tilt_rad, double distance, double sigma, int turn, int count) {
    Turnover v;
    v.before.R = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();
    v.before.t = Eigen::Vector3d(0.03, -0.02, distance);
    const Camera c = scenario_options().camera;
    double exact[2][8];
    project_corners(v.before, kTrackMarkerSize, c, exact[0]);
    MarkerPose two[2];
    EXPECT_EQ(solve_square_marker(exact[0], kTrackMarkerSize, c, two), 2);
    EXPECT_LT(angle_deg(two[0].pose.R, v.before.R), 1e-6);
    v.after = two[1].pose;
    project_corners(v.after, kTrackMarkerSize, c, exact[1]);
    Xoshiro256 g(31);
    v.frames.resize(count);
    for (int k = 0; k < count; ++k) {
        TrackFrame& f = v.frames[k];
        f.time_ms = k * kTrackFrameMs;
        f.detected = true;
        f.R = (k < turn ? v.before : v.after).R;
        for (int i = 0; i < 8; ++i) f.corners[i] = exact[k < turn ? 0 : 1][i] + sigma * normal(g);
    }
    return v;
}

int followed_after(const Turnover& v, const std::vector<MarkerTrackResult>& r, int turn) {
    int from = -1;
    for (int k = static_cast<int>(r.size()) - 1; k >= turn; --k) {
        if (!(angle_deg(r[k].pose.pose.R, v.after.R) < angle_deg(r[k].pose.pose.R, v.before.R))) break;
        from = k - turn;
    }
    return from;
}

TEST(MarkerTracker, FollowsAMarkerThatTurnsOver) {
    // Strongly tilted at 0.4 m: the other branch is far off (tens of pixels): followed at once.
    constexpr int kTurn = 40;
    const Turnover v = turnover(50 * kPi / 180, 0.4, 0.5, kTurn, 80);
    EXPECT_GT(angle_deg(v.before.R, v.after.R), 30);
    const std::vector<MarkerTrackResult> r = run(scenario_options(), v.frames);
    for (int k = 5; k < kTurn; ++k) EXPECT_LT(angle_deg(r[k].pose.pose.R, v.before.R), 2) << k;
    const int after = followed_after(v, r, kTurn);
    EXPECT_GE(after, 0);
    EXPECT_LE(after, 10);
    for (int k = kTurn + 10; k < 80; ++k) {
        EXPECT_LT(angle_deg(r[k].pose.pose.R, v.after.R), 2) << k;
        EXPECT_LT(angle_deg(r[k].smoothed.R, v.after.R), 2) << k;
        EXPECT_FALSE(r[k].restarted);
    }
}

TEST(MarkerTracker, SwitchPenaltySetsHowSoonATurnIsFollowed) {
    // An ambiguous view (the other branch within a pixel, 1 px noise): each frame says little.
    // Penalty 0 takes each frame's best-scoring branch, with no memory of the scores before: the
    // pose changes branch back and forth; the larger the penalty, the steadier the branch and the
    // later the tracker follows the turn.
    constexpr int kTurn = 40;
    const Turnover v = turnover(30 * kPi / 180, 2, 1, kTurn, 160);
    int changes[3] = {0, 0, 0}, after[3] = {0, 0, 0};
    const double penalties[3] = {0, 6, 30};
    for (int p = 0; p < 3; ++p) {
        MarkerTrackerOptions o = scenario_options();
        o.switch_penalty = penalties[p];
        const std::vector<MarkerTrackResult> r = run(o, v.frames);
        const auto on_after = [&](int k) {
            return angle_deg(r[k].pose.pose.R, v.after.R) < angle_deg(r[k].pose.pose.R, v.before.R);
        };
        for (int k = 1; k < 160; ++k) changes[p] += on_after(k) != on_after(k - 1);
        after[p] = followed_after(v, r, kTurn);
    }
    EXPECT_GT(changes[0], 2 * changes[1] + 2);
    EXPECT_GE(after[1], 0);
    EXPECT_GT(after[2], after[1]);
    // On the scenario's sequences: the margin grows with the penalty (the loser falls behind by
    // at most the penalty per frame).
    double previous_margin = -1;
    for (double p : {0.0, 6.0, 30.0}) {
        MarkerTrackerOptions o = scenario_options();
        o.switch_penalty = p;
        double sum = 0;
        int n = 0;
        for (std::uint64_t s = 0; s < 4; ++s)
            for (const MarkerTrackResult& r : run(o, generate_track_sequence(21, s, 1)))
                if (r.has_pose && r.count == 2) sum += r.margin, ++n;
        EXPECT_GT(sum / n, previous_margin) << "switch_penalty " << p;
        previous_margin = sum / n;
    }
}

}  // namespace
