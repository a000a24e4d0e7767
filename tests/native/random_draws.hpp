// Random vectors drawn in a stated order. The arguments of one call are evaluated in an
// unspecified order (gcc evaluates the last first, clang the first), so
// `Vector3d(N(rng), N(rng), N(rng))` would give each compiler its own test data; here the first
// value drawn is the first coordinate under every compiler.
#pragma once

#include <Eigen/Core>

namespace test_draws {

template <class Dist, class Rng>
Eigen::Vector3d draw3(Dist& d, Rng& rng) {
    const double a = d(rng);
    const double b = d(rng);
    const double c = d(rng);
    return {a, b, c};
}

template <class Dist, class Rng>
Eigen::Vector4d draw4(Dist& d, Rng& rng) {
    const double a = d(rng);
    const double b = d(rng);
    const double c = d(rng);
    const double e = d(rng);
    return {a, b, c, e};
}

}  // namespace test_draws
