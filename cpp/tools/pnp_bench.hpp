// lambdatwist-native's PnP bench commands (issue 7): the scenario's trials, and the native
// robust estimator run on them, scored by the core's PnP scorer.
#pragma once

#include <cstdint>
#include <string>

namespace lambdatwist::tools {

struct PnPBenchArgs {
    int case_index = -1;  // -1: every case
    std::uint64_t trials = 500, seed = 1;
    std::string input;      // a trial file of one case (needs case_index)
    std::string output;     // pnp-generate: the trial file; bench-pnp: the estimate file (one case)
    bool json = false;
};

// Both return the exit code; errors go to stderr with code 2.
int pnp_generate(const PnPBenchArgs& args);
int bench_pnp(const PnPBenchArgs& args);

}  // namespace lambdatwist::tools
