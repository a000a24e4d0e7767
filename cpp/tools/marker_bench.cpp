#include <cmath>
#include <cstdlib>
#include <vector>

#include "lambdatwist/eval/marker_scenario.hpp"
#include "tools.hpp"

namespace lambdatwist::tools {

int marker_generate(const MarkerGenerateArgs& args) {
    if (args.output.empty()) return error("marker-generate needs --output FILE");
    if (!(args.sigma >= 0) || !std::isfinite(args.sigma)) return error("--sigma needs a finite value >= 0");
    std::vector<double> out(args.trials * kMarkerTrialDoubles);
    for (std::uint64_t k = 0; k < args.trials; ++k)
        encode_marker_trial(generate_marker_trial(args.seed, k, args.sigma), out.data() + k * kMarkerTrialDoubles);
    if (write_float64_file(args.output, out) != WriteStatus::ok) return error("cannot write " + args.output);
    return 0;
}

}  // namespace lambdatwist::tools
