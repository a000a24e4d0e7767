// The project's one pseudo-random stream (xoshiro256** seeded by splitmix64), shared by the P3P
// data sets and the PnP bench scenario. Bit-identical on every platform: integer arithmetic,
// and a Gaussian built from + - * / sqrt and a log made of basic operations.
#pragma once

#include <cstdint>

namespace lambdatwist {

class Random {
public:
    explicit Random(std::uint64_t seed);
    std::uint64_t next_u64();
    double uniform(double lo, double hi);  // [lo, hi)
    double normal();                       // standard Gaussian (Marsaglia's polar method)

private:
    std::uint64_t state_[4];
    bool has_spare_ = false;
    double spare_ = 0;
};

// splitmix64 step: advances x, returns a well-mixed word (also used to derive sub-seeds).
std::uint64_t splitmix64(std::uint64_t& x);

}  // namespace lambdatwist
