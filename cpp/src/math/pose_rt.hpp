// A pose as row-major R and t: the form the robust estimator's hot loops use, and the one
// p3p_rt (p3p/p3p_rt.hpp) writes for them.
#pragma once

namespace lambdatwist::detail {

struct PoseRt {
    double R[9];
    double t[3];
};

}  // namespace lambdatwist::detail
