// What the bench scenarios (pnp_scenario.cpp, marker_scenario.cpp) draw their geometry with:
// random directions and angles from the data sets' stream, with no trigonometry (only + - * /
// sqrt), so every platform rounds identically, and the seed of a trial's own stream.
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

// Trial seed from (stream, seed, index): each trial its own stream (the generator's splitmix64
// seeding spreads these nearby integers over the whole state). The PnP cases are streams 0-4.
inline std::uint64_t trial_seed(std::uint64_t stream, std::uint64_t seed, std::uint64_t index) {
    return seed * 0x9e3779b97f4a7c15ull + (stream << 48) + index;
}

}  // namespace lambdatwist::detail
