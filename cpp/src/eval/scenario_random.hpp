// What the bench scenarios (pnp_scenario.cpp, marker_scenario.cpp, calib_scenario.cpp) draw their
// geometry with: random directions, angles and tilted planar targets from the data sets' stream,
// with no trigonometry (only + - * / sqrt), so every platform rounds identically, and the seed of
// a trial's own stream.
#pragma once

#include <cmath>
#include <cstdint>

#include "lambdatwist/eval/dataset.hpp"
#include "math/vec3.hpp"

namespace lambdatwist::detail {

// A uniformly random unit vector (a normalised isotropic Gaussian).
inline Vec3 random_direction(SampleGenerator& rng) {
    for (;;) {
        const Vec3 g = {{rng.normal(), rng.normal(), rng.normal()}};
        const double n2 = norm2(g);
        if (n2 > 1e-12) return g * (1 / std::sqrt(n2));
    }
}

// A uniformly random unit 2-vector (cos, sin) of an angle.
inline void random_angle(SampleGenerator& rng, double* c, double* s) {
    for (;;) {
        const double a = rng.normal(), b = rng.normal();
        const double n2 = a * a + b * b;
        if (n2 > 1e-12) {
            const double inv = 1 / std::sqrt(n2);
            *c = a * inv;
            *s = b * inv;
            return;
        }
    }
}

// A log-uniform draw in [lo, hi) (0 < lo < hi): lo (hi / lo)^u for u uniform in [0, 1), the power
// as the product of the repeated square roots of hi / lo that u's leading 30 bits select.
inline double log_uniform(SampleGenerator& rng, double lo, double hi) {
    double u = rng.uniform(0, 1), root = hi / lo, x = lo;
    for (int bit = 0; bit < 30; ++bit) {
        root = std::sqrt(root);
        u *= 2;
        if (u >= 1) {
            x *= root;
            u -= 1;
        }
    }
    return x;
}

// A planar target's frame in the camera: centre, its x and y axes and its normal ((ex, ey,
// normal) right-handed, so the target-to-camera rotation's columns, det +1).
struct TargetFrame {
    Vec3 centre, ex, ey, normal;

    void pose(Eigen::Matrix3d* R, Eigen::Vector3d* t) const {
        const Vec3 cols[3] = {ex, ey, normal};
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) (*R)(r, c) = cols[c][r];
            (*t)(r) = centre[r];
        }
    }
};

// A target's frame at `distance` on the unit `ray` from the camera, facing it tilted: the normal
// is the line to the camera turned by the angle draw_tilt(rng, &cos, &sin) gives, about an axis
// perpendicular to that line in a uniformly random direction; then the target is turned
// uniformly about its normal. Draws the axis, the tilt and the turn, in that order.
template <class DrawTilt>
TargetFrame draw_target_frame(SampleGenerator& rng, const Vec3& ray, double distance, DrawTilt draw_tilt) {
    TargetFrame f;
    f.centre = ray * distance;
    const Vec3 to_camera = ray * -1.0;
    // Two unit vectors spanning the plane perpendicular to the line of sight.
    const Vec3 helper = std::fabs(to_camera[0]) < 0.9 ? Vec3{{1, 0, 0}} : Vec3{{0, 1, 0}};
    const Vec3 a0 = normalized(cross(helper, to_camera));
    const Vec3 b0 = cross(to_camera, a0);
    double ca, sa, ct, st, cr, sr;
    random_angle(rng, &ca, &sa);  // direction of the tilt's axis
    draw_tilt(rng, &ct, &st);
    random_angle(rng, &cr, &sr);  // in-plane rotation
    const Vec3 axis = a0 * ca + b0 * sa;
    f.normal = to_camera * ct + cross(to_camera, axis) * st;  // to_camera turned by the tilt about axis
    const Vec3 e2 = cross(f.normal, axis);
    f.ex = axis * cr + e2 * sr;
    f.ey = cross(f.normal, f.ex);
    return f;
}

// Trial seed from (stream, seed, index): each trial its own stream (the generator's splitmix64
// seeding spreads these nearby integers over the whole state). The PnP cases are streams 0-4.
inline std::uint64_t trial_seed(std::uint64_t stream, std::uint64_t seed, std::uint64_t index) {
    return seed * 0x9e3779b97f4a7c15ull + (stream << 48) + index;
}

}  // namespace lambdatwist::detail
