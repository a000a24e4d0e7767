// Elementary functions built only from IEEE-754 basic operations (+ - * / sqrt) and exact
// exponent manipulation (frexp/ldexp). libm's cbrt and log differ by an ulp between glibc
// and the musl that emscripten links; these do not, so native and wasm builds (both compiled
// without fused multiply-add) produce bit-identical data sets and solver output.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace lambdatwist::detail {

// Cube root of x for finite x (any sign), within a few ulp with 2 Halley steps (the default);
// 1 step leaves about 1e-14 relative, enough for a start that Newton polishes anyway.
inline double portable_cbrt(double x, int halley_steps = 2) {
    if (x == 0.0 || !std::isfinite(x)) return x;
    std::uint64_t bits;
    std::memcpy(&bits, &x, 8);
    const std::uint64_t sign = bits & 0x8000000000000000ull;
    bits &= ~0x8000000000000000ull;
    int shift = 0;  // subnormals: scale by 2^54 (a multiple of 3) first
    if ((bits >> 52) == 0) {
        double ax;
        std::memcpy(&ax, &bits, 8);
        ax *= 0x1p54;
        std::memcpy(&bits, &ax, 8);
        shift = 18;
    }
    int e = static_cast<int>(bits >> 52) - 1023;  // |x| = m 2^e, m in [1, 2)
    int r = e % 3;
    if (r < 0) r += 3;
    e -= r;  // a multiple of 3; |x| = (m 2^r) 2^e
    const std::uint64_t mbits = (bits & 0x000fffffffffffffull) | (1023ull << 52);
    double m;
    std::memcpy(&m, &mbits, 8);
    // cbrt(m) on [1, 2) by a least-squares quartic (relative error < 2.2e-5), times cbrt(2^r).
    static constexpr double kCbrt2[3] = {1.0, 1.2599210498948731648, 1.5874010519681994748};
    double y =
        (0.5087615970476 +
         m * (0.7135247780406455 + m * (-0.2962150272963619 + m * (0.08428153909241541 - 0.010331381302387555 * m)))) *
        kCbrt2[r];
    const double mr = m * static_cast<double>(1 << r);  // exact
    // Halley: cubic convergence, 2e-5 -> 1e-14 -> rounding.
    for (int i = 0; i < halley_steps; ++i) {
        const double y3 = y * y * y;
        y = y * (y3 + 2.0 * mr) / (2.0 * y3 + mr);
    }
    // y * 2^(e/3 - shift), exact.
    const std::uint64_t pbits = static_cast<std::uint64_t>(1023 + e / 3 - shift) << 52;
    double p;
    std::memcpy(&p, &pbits, 8);
    y *= p;
    std::memcpy(&bits, &y, 8);
    bits |= sign;
    std::memcpy(&y, &bits, 8);
    return y;
}

// Natural logarithm for finite x > 0. Relative error about 1 ulp.
inline double portable_log(double x) {
    // frexp by hand (the same m and e for every finite x > 0): emscripten 3.1.6 with -msimd128
    // miscompiles two std::frexp calls that its SLP vectorizer pairs (log(a) / log(b) came out
    // wrong in ransac.cpp's iteration count).
    int e = 0;
    std::uint64_t bits;
    std::memcpy(&bits, &x, 8);
    if ((bits >> 52) == 0) {  // subnormal: scale into the normal range first (exact)
        const double scaled = x * 0x1p54;
        std::memcpy(&bits, &scaled, 8);
        e = -54;
    }
    e += static_cast<int>(bits >> 52) - 1022;
    bits = (bits & 0x000fffffffffffffull) | (1022ull << 52);  // m in [0.5, 1)
    double m;
    std::memcpy(&m, &bits, 8);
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

// sin(x) / x and cos(x) for finite x, from + - * / and the exact fmod only (so native and wasm
// agree to the bit): Taylor series on x / 2^k with |x / 2^k| <= 1/4, then k double-angle steps.
// About 1e-15 absolute for |x| < 4 (the exponential map's half angles); beyond that x is first
// reduced modulo (the double nearest) 2 pi.
inline void portable_sinc_cos(double x, double* sinc, double* cosine) {
    constexpr double kTwoPi = 6.283185307179586476925;
    double xr = x;
    if (xr > 4 || xr < -4) {  // into [-pi, pi]; fmod is exact, so this is the same everywhere
        xr = std::fmod(xr, kTwoPi);
        if (xr > 0.5 * kTwoPi) xr -= kTwoPi;
        if (xr < -0.5 * kTwoPi) xr += kTwoPi;
    }
    int k = 0;
    double h = xr;
    while (h > 0.25 || h < -0.25) {
        h *= 0.5;
        ++k;
    }
    // |h| <= 1/4: sin h / h and cos h to the h^16 terms (error < 1e-20).
    const double h2 = h * h;
    double sn = 1, cs = 1;  // Horner, highest term first
    for (int j = 8; j >= 1; --j) {
        sn = 1 - h2 / ((2 * j) * (2 * j + 1)) * sn;
        cs = 1 - h2 / ((2 * j - 1) * (2 * j)) * cs;
    }
    double s = sn * h, c = cs;
    for (int j = 0; j < k; ++j) {  // sin 2a = 2 sin a cos a, cos 2a = 1 - 2 sin^2 a
        const double s2 = 2 * s * c;
        c = 1 - 2 * s * s;
        s = s2;
    }
    *cosine = c;
    *sinc = (k == 0 && xr == x) ? sn : (x == 0 ? 1.0 : s / x);
}

}  // namespace lambdatwist::detail
