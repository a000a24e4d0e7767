// What the bench scenarios' accumulators (PnP, square marker, calibration) share: every trial's
// score is kept, and the report is computed from them all at the end (its percentiles need every
// value).
#pragma once

#include <vector>

namespace lambdatwist {

// Collects Score values; report() is a Report with `trials` the number added and, when there
// are any, the figures that the scenario's summarize(scores, &report) fills in (declared next to
// its Report, found by argument-dependent lookup). With no trials every other field keeps its
// default.
template <class Score, class Report>
class TrialAccumulator {
public:
    void add(const Score& score) { scores_.push_back(score); }

    Report report() const {
        Report r;
        r.trials = scores_.size();
        if (r.trials != 0) summarize(scores_, &r);
        return r;
    }

private:
    std::vector<Score> scores_;
};

}  // namespace lambdatwist
