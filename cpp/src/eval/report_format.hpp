// What the accuracy, PnP and scenario reports share: nearest-rank percentiles, JSON numbers and
// the scenario reports' JSON objects.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace lambdatwist::detail {

// Nearest rank: the smallest value such that a fraction p of the values is at or below it;
// 0 for no values. Reorders v (nth_element). Kept out of line: the reports call it at many
// sites, none of them hot, and each inlined copy would cost wasm module bytes.
#if defined(__GNUC__) || defined(__clang__)
__attribute__((noinline))
#endif
inline double
nearest_rank_percentile(std::vector<double>& v, double p) {
    if (v.empty()) return 0;
    std::size_t rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    rank = std::min(std::max<std::size_t>(rank, 1), v.size()) - 1;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
    return v[rank];
}

// The median and the 90th percentile of v (nearest rank), the pair most reports give.
inline void median_p90(std::vector<double>& v, double* median, double* p90) {
    *median = nearest_rank_percentile(v, 0.5);
    *p90 = nearest_rank_percentile(v, 0.9);
}

// v with `precision` significant digits (printf %.*g); null when not finite.
inline std::string json_number(double v, int precision) {
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    return buf;
}

// A report's field as json_report takes it: its name (the JSON key) and its value.
#define LT_JSON_FIELD(report, field) std::make_pair(#field, (report).field)

// A scenario report's JSON object: its counts, then its figures (json_number, 9 significant
// digits), each in the order given.
inline std::string json_report(std::initializer_list<std::pair<const char*, std::uint64_t>> counts,
                               std::initializer_list<std::pair<const char*, double>> figures) {
    std::string s = "{";
    for (const auto& c : counts) s += std::string("\"") + c.first + "\":" + std::to_string(c.second) + ",";
    const char* sep = "";
    for (const auto& f : figures) {
        s += std::string(sep) + "\"" + f.first + "\":" + json_number(f.second, 9);
        sep = ",";
    }
    return s + "}";
}

}  // namespace lambdatwist::detail
