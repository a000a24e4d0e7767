// Elementary functions built only from IEEE-754 basic operations (+ - * / sqrt) and exact
// exponent manipulation (frexp/ldexp). libm's cbrt and log differ by an ulp between glibc
// and the musl that emscripten links; these do not, so native and wasm builds (both compiled
// without fused multiply-add) produce bit-identical data sets and solver output.
#pragma once

#include <cmath>

namespace lambdatwist::detail {

// Cube root of x for finite x (any sign). Relative error below 2 ulp.
inline double portable_cbrt(double x) {
    if (x == 0.0 || !std::isfinite(x)) return x;
    const double ax = std::fabs(x);
    int e;
    double m = std::frexp(ax, &e);  // ax = m * 2^e, m in [0.5, 1)
    int r = e % 3;
    if (r < 0) r += 3;
    m = std::ldexp(m, r);  // exact; m in [0.5, 4)
    e -= r;                // now a multiple of 3
    // Linear start (max relative error ~8% on [0.5, 4)), then three Halley steps
    // (cubic convergence: 8e-2 -> 5e-4 -> 1e-10 -> below rounding).
    double y = 0.6 + 0.4 * m;
    for (int i = 0; i < 3; ++i) {
        const double y3 = y * y * y;
        y = y * (y3 + 2.0 * m) / (2.0 * y3 + m);
    }
    y = std::ldexp(y, e / 3);
    return x < 0 ? -y : y;
}

// Natural logarithm for finite x > 0. Relative error about 1 ulp.
inline double portable_log(double x) {
    int e;
    double m = std::frexp(x, &e);  // m in [0.5, 1)
    if (m < 0.70710678118654752440) {
        m *= 2.0;
        e -= 1;
    }  // m in [1/sqrt2, sqrt2)
    // log(m) = 2 atanh(z), z = (m-1)/(m+1), |z| <= 0.1716: the odd series to z^25 is exact
    // to well below one ulp.
    const double z = (m - 1.0) / (m + 1.0);
    const double z2 = z * z;
    double s = 1.0 / 25.0;
    for (int k = 11; k >= 0; --k) s = 1.0 / (2 * k + 1) + z2 * s;
    const double log_m = 2.0 * z * s;
    // ln 2 split so that e * ln2_hi is exact for |e| < 2^11.
    constexpr double ln2_hi = 6.93147180369123816490e-01;
    constexpr double ln2_lo = 1.90821492927058770002e-10;
    return (e * ln2_hi + log_m) + e * ln2_lo;
}

}  // namespace lambdatwist::detail
