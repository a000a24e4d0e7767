// Each step of the solver against an independent check.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "lambdatwist/pose.hpp"
#include "math/portable_math.hpp"
#include "p3p/cubic.hpp"
#include "p3p/eig3x3known0.hpp"
#include "p3p/lambda_refine.hpp"
#include "p3p/p3p_steps.hpp"
#include "random_draws.hpp"

using namespace lambdatwist;
using namespace lambdatwist::detail;

namespace {

double log_uniform(std::mt19937_64& rng, double lo_exp, double hi_exp) {
    return std::pow(10.0, std::uniform_real_distribution<double>(lo_exp, hi_exp)(rng));
}

double cubic_value(double x, double a, double b, double c) { return ((x + a) * x + b) * x + c; }
double cubic_scale(double x, double a, double b, double c) {
    return std::fabs(x * x * x) + std::fabs(a * x * x) + std::fabs(b * x) + std::fabs(c);
}

}  // namespace

TEST(PortableMath, CbrtMatchesLibmToAFewUlp) {
    std::mt19937_64 rng(1);
    for (int i = 0; i < 200000; ++i) {
        double x = log_uniform(rng, -300, 300);
        if (i % 2) x = -x;
        const double expected = std::cbrt(x);
        EXPECT_NEAR(portable_cbrt(x), expected, 1e-15 * std::fabs(expected)) << x;
    }
    EXPECT_NEAR(portable_cbrt(4.9e-324), std::cbrt(4.9e-324), 4e-16 * std::cbrt(4.9e-324));  // subnormal, 2 ulp
    EXPECT_EQ(portable_cbrt(0.0), 0.0);
    EXPECT_EQ(portable_cbrt(27.0), 3.0);
    EXPECT_EQ(portable_cbrt(-8.0), -2.0);
}

TEST(PortableMath, LogMatchesLibmToAFewUlp) {
    std::mt19937_64 rng(2);
    for (int i = 0; i < 200000; ++i) {
        const double x = i % 2 ? std::uniform_real_distribution<double>(1e-12, 1)(rng) : log_uniform(rng, -300, 300);
        const double expected = std::log(x);
        EXPECT_NEAR(portable_log(x), expected, 1e-15 * std::fabs(expected) + 1e-16) << x;
    }
    EXPECT_EQ(portable_log(1.0), 0.0);
}

// Both root finders return the same, best-isolated extreme root with a residual at rounding.
TEST(Cubic, RootHasRoundingLevelResidualAndIsTheIsolatedExtremeRoot) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> N(0, 1);
    int three_real = 0;
    for (int i = 0; i < 100000; ++i) {
        double roots[3];
        int num_real;
        double a, b, c;
        const double scale = log_uniform(rng, -3, 3);
        if (i % 2) {  // three real roots
            for (double& r : roots) r = scale * N(rng);
            std::sort(roots, roots + 3);
            a = -(roots[0] + roots[1] + roots[2]);
            b = roots[0] * roots[1] + roots[0] * roots[2] + roots[1] * roots[2];
            c = -roots[0] * roots[1] * roots[2];
            num_real = 3;
        } else {  // one real root r and a complex pair u +- iv: (x - r)(x^2 - 2ux + u^2 + v^2)
            const double r = scale * N(rng), u = scale * N(rng), v = scale * std::fabs(N(rng)) + 1e-3 * scale;
            const double m = u * u + v * v;
            a = -(r + 2 * u);
            b = m + 2 * u * r;
            c = -r * m;
            roots[0] = r;
            num_real = 1;
        }
        for (int method = 0; method < 2; ++method) {
            const double x = method == 0 ? cubic_root_closed_form(a, b, c) : cubic_root_newton(a, b, c);
            ASSERT_TRUE(std::isfinite(x));
            EXPECT_LE(std::fabs(cubic_value(x, a, b, c)), 1e-13 * cubic_scale(x, a, b, c)) << a << " " << b << " " << c;
            if (num_real == 1) {
                EXPECT_NEAR(x, roots[0], 1e-7 * (std::fabs(roots[0]) + scale));
            } else {
                // The root on the far side of the inflection point from sign(f(x_i)).
                const double xi = -a / 3;
                const double expected = cubic_value(xi, a, b, c) > 0 ? roots[0] : roots[2];
                const double gap = std::min(roots[1] - roots[0], roots[2] - roots[1]);
                if (gap > 1e-4 * scale) {
                    EXPECT_NEAR(x, expected, 1e-6 * scale);
                    ++three_real;
                }
            }
        }
    }
    EXPECT_GT(three_real, 50000);
}

TEST(Cubic, DoubleAndTripleRoots) {
    for (double r : {-3.0, 0.0, 1e-8, 2.5}) {
        // (x - r)^3
        const double a = -3 * r, b = 3 * r * r, c = -r * r * r;
        for (int method = 0; method < 2; ++method) {
            const double x = method == 0 ? cubic_root_closed_form(a, b, c) : cubic_root_newton(a, b, c);
            EXPECT_NEAR(x, r, 1e-5 * (1 + std::fabs(r)));
        }
        // (x - r)^2 (x - r - 1)
        const double s = r + 1;
        const double a2 = -(2 * r + s), b2 = r * r + 2 * r * s, c2 = -r * r * s;
        for (int method = 0; method < 2; ++method) {
            const double x = method == 0 ? cubic_root_closed_form(a2, b2, c2) : cubic_root_newton(a2, b2, c2);
            EXPECT_LE(std::fabs(cubic_value(x, a2, b2, c2)), 1e-12 * (1 + cubic_scale(x, a2, b2, c2)));
        }
    }
}

// The expanded coefficients of Eq. (10) against det(D1 + gamma D2) computed by Eigen.
TEST(CubicCoefficients, MatchDeterminantOfThePencil) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 1000; ++i) {
        const double a[3] = {U(rng) + 1.5, U(rng) + 1.5, U(rng) + 1.5};
        const double b[3] = {U(rng), U(rng), U(rng)};
        Mat3 D1, D2;
        conic_matrices(a, b, D1, D2);
        double c[4];
        cubic_coefficients(a, b, c);
        for (double g : {-2.0, -0.5, 0.0, 0.7, 3.0}) {
            Eigen::Matrix3d D;
            for (int r = 0; r < 3; ++r)
                for (int k = 0; k < 3; ++k) D(r, k) = D1(r, k) + g * D2(r, k);
            const double expected = D.determinant();
            const double poly = -a[2] * (((c[3] * g + c[2]) * g + c[1]) * g + c[0]);
            EXPECT_NEAR(poly, expected, 1e-12 * (1 + std::fabs(expected)));
        }
        // D1 and D2 are the combinations of M_ij the paper defines.
        Eigen::Matrix3d M12, M13, M23;
        M12 << 1, -b[0], 0, -b[0], 1, 0, 0, 0, 0;
        M13 << 1, 0, -b[1], 0, 0, 0, -b[1], 0, 1;
        M23 << 0, 0, 0, 0, 1, -b[2], 0, -b[2], 1;
        const Eigen::Matrix3d E1 = a[2] * M12 - a[0] * M23, E2 = a[2] * M13 - a[1] * M23;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) {
                EXPECT_DOUBLE_EQ(D1(r, k), E1(r, k));
                EXPECT_DOUBLE_EQ(D2(r, k), E2(r, k));
            }
    }
}

TEST(Eig3x3Known0, MatchesSelfAdjointEigenSolver) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> N(0, 1);
    for (int i = 0; i < 20000; ++i) {
        // Random orthonormal basis, eigenvalues (s1 > 0, s2 < 0, 0) of random magnitudes.
        const Eigen::Vector4d wxyz = test_draws::draw4(N, rng);
        Eigen::Quaterniond q(wxyz(0), wxyz(1), wxyz(2), wxyz(3));
        q.normalize();
        const Eigen::Matrix3d V = q.toRotationMatrix();
        const double s1 = log_uniform(rng, -4, 4), s2 = -log_uniform(rng, -4, 4);
        const Eigen::Matrix3d M = V * Eigen::Vector3d(s1, s2, 0).asDiagonal() * V.transpose();
        Mat3 m;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) m(r, k) = M(r, k);
        const Eig3x3Known0 e = eig3x3known0(m);

        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ref(M);
        const Eigen::Vector3d ev = ref.eigenvalues();  // ascending: s2, ~0, s1
        const double big = std::fabs(ev(0)) > std::fabs(ev(2)) ? ev(0) : ev(2);
        const double small = std::fabs(ev(0)) > std::fabs(ev(2)) ? ev(2) : ev(0);
        const double scale = std::max(std::fabs(s1), std::fabs(s2));
        EXPECT_NEAR(e.sigma_big, big, 1e-12 * scale);
        EXPECT_NEAR(e.sigma_small, small, 1e-12 * scale + 1e-10 * std::fabs(small));
        // Eigenvectors: unit, orthogonal, and M v = sigma v.
        const Eigen::Vector3d vb = to_eigen(e.v_big), vs = to_eigen(e.v_small), vn = to_eigen(e.v_null);
        EXPECT_NEAR(vb.norm(), 1, 1e-12);
        EXPECT_NEAR(vs.norm(), 1, 1e-12);
        EXPECT_NEAR(vn.norm(), 1, 1e-12);
        EXPECT_NEAR(vb.dot(vs), 0, 1e-12);
        EXPECT_NEAR(vb.dot(vn), 0, 1e-12);
        EXPECT_LE((M * vb - e.sigma_big * vb).norm(), 1e-10 * scale);
        EXPECT_LE((M * vs - e.sigma_small * vs).norm(), 1e-10 * scale);
        EXPECT_LE((M * vn).norm(), 1e-10 * scale);
        // Same directions as Eigen's, up to sign.
        const int ib = std::fabs(ev(0)) > std::fabs(ev(2)) ? 0 : 2;
        EXPECT_NEAR(std::fabs(vb.dot(ref.eigenvectors().col(ib))), 1, 1e-9);
    }
}

TEST(TauQuadratic, RootsSatisfyTheQuadratic) {
    std::mt19937_64 rng(6);
    std::normal_distribution<double> N(0, 1);
    int two = 0, none = 0;
    for (int i = 0; i < 100000; ++i) {
        const double A = N(rng), B = N(rng), C = N(rng);
        double t[2];
        const int n = real_quadratic_roots(A, B, C, t);
        const double disc = B * B - A * C;
        EXPECT_EQ(n, disc > 0 ? 2 : (disc < -1e-12 * (B * B + std::fabs(A * C)) ? 0 : (disc == 0 ? 1 : 2)));
        for (int k = 0; k < n; ++k) {
            const double scale = std::fabs(A * t[k] * t[k]) + std::fabs(2 * B * t[k]) + std::fabs(C);
            EXPECT_LE(std::fabs(A * t[k] * t[k] + 2 * B * t[k] + C), 1e-13 * scale);
        }
        two += n == 2;
        none += n == 0;
    }
    EXPECT_GT(two, 10000);
    EXPECT_GT(none, 10000);
}

TEST(TauQuadratic, DoubleRootPushedNegativeByRoundingIsKept) {
    // (t - 0.1)^2 scaled: B^2 - AC is exactly 0 in reals; nudge C so the discriminant is
    // slightly negative, as rounding does. Both close candidates come back (the solver's
    // duplicate check keeps a true double root once: see P3P tests, 0 duplicates).
    const double A = 3, B = -0.3, C = 0.03 * (1 + 1e-15);
    double t[2];
    ASSERT_EQ(real_quadratic_roots(A, B, C, t), 2);
    EXPECT_NEAR(t[0], 0.1, 1e-7);
    EXPECT_NEAR(t[1], 0.1, 1e-7);
    EXPECT_LT(t[0], t[1]);
    EXPECT_EQ(real_quadratic_roots(3, -0.3, 0.03 * (1 + 1e-6), t), 0);  // beyond rounding: complex, dropped
    EXPECT_EQ(real_quadratic_roots(1, 0, 1, t), 0);                     // t^2 + 1: complex pair, dropped
    EXPECT_EQ(real_quadratic_roots(1, -1, 1, t), 1);                    // exactly (t - 1)^2
    EXPECT_EQ(t[0], 1);
}

TEST(TauQuadratic, LoosenessWidensTheBoundOnlyNearZero) {
    // disc = 0.09 - 3 * 0.03 (1 + 1e-6) = -9e-8, its terms 0.18: -5e-7 of them. Beyond the plain
    // 1e-12 bound (dropped), within a looseness of 1e-6 (kept: the pair's mean is a start for
    // Newton).
    double t[2];
    const double C = 0.03 * (1 + 1e-6);
    EXPECT_EQ(real_quadratic_roots(3, -0.3, C, t), 0);
    ASSERT_EQ(real_quadratic_roots(3, -0.3, C, t, 1e-6, 1), 2);
    EXPECT_NEAR(0.5 * (t[0] + t[1]), 0.1, 1e-12);
    // t^2 + 1: disc -1, all of its terms. Strongly complex (below -1e-4 of the terms): dropped
    // whatever the looseness, so the solver needs none for it.
    EXPECT_TRUE(strongly_complex(-1.0, 1.0));
    EXPECT_FALSE(strongly_complex(-9e-8, 0.18));
    EXPECT_EQ(real_quadratic_roots(1, 0, 1, t, 1e-13, 1), 0);
    EXPECT_EQ(real_quadratic_roots(1, 0, 1, t, 0, 1), 0);
}

TEST(LambdaRefine, ConvergesToExactDepthsAndNeverIncreasesTheResidual) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> N(0, 1);
    for (int i = 0; i < 10000; ++i) {
        Vec3 y[3];
        double lam[3];
        Vec3 p[3];
        for (int k = 0; k < 3; ++k) {
            y[k] = normalized(Vec3{{0.5 * N(rng), 0.5 * N(rng), 1}});
            lam[k] = 1 + 9 * std::fabs(N(rng));
            p[k] = y[k] * lam[k];
        }
        const double a[3] = {norm2(p[0] - p[1]), norm2(p[0] - p[2]), norm2(p[1] - p[2])};
        const double ia[3] = {1 / a[0], 1 / a[1], 1 / a[2]};
        const double b[3] = {dot(y[0], y[1]), dot(y[0], y[2]), dot(y[1], y[2])};
        Vec3 L = {{lam[0] * (1 + 1e-6 * N(rng)), lam[1] * (1 + 1e-6 * N(rng)), lam[2] * (1 + 1e-6 * N(rng))}};
        const double before = lambda_residual(y, a, ia, L).norm2;
        LambdaResidual res;
        refine_lambda(y, p, a, ia, b, L, 5, false, res);
        EXPECT_LE(res.norm2, before);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(L[k], lam[k], 1e-10 * lam[k]);
        EXPECT_NEAR(res.norm2, lambda_residual(y, a, ia, L).norm2, 1e-30 + 1e-12 * res.norm2);
    }
}

TEST(Quaternion, ShepperdAndAppendixA2AgreeWithTheRotation) {
    std::mt19937_64 rng(8);
    std::normal_distribution<double> N(0, 1);
    for (int i = 0; i < 20000; ++i) {
        Eigen::Vector4d q = test_draws::draw4(N, rng);
        if (i < 4) q = Eigen::Vector4d::Unit(i);  // the four branches of Shepperd's method
        q.normalize();
        if (q(0) < 0) q = -q;
        const Eigen::Matrix3d R = quaternion_to_rotation(q);
        EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().sum(), 0, 1e-14);
        const Eigen::Vector4d q1 = rotation_to_quaternion(R);
        EXPECT_LE((q1 - q).cwiseAbs().maxCoeff(), 1e-14) << q.transpose();
        // Two correspondences a_i = R b_i.
        const Eigen::Vector3d b1 = test_draws::draw3(N, rng).normalized();
        const Eigen::Vector3d b2 = b1.cross(test_draws::draw3(N, rng)).normalized();
        const Eigen::Vector4d q2 = quaternion_from_correspondences(R * b1, b1, R * b2, b2);
        EXPECT_LE((q2 - q).cwiseAbs().maxCoeff(), 1e-12) << q.transpose();
        EXPECT_NEAR(q2.norm(), 1, 1e-15);
        EXPECT_GE(q2(0), 0);
    }
}

namespace {
double parallelism(const Vec3& a, const Vec3& b) {  // |cos| of the angle between a and b
    return std::fabs(dot(a, b)) / std::sqrt(norm2(a) * norm2(b));
}
Mat3 sym_outer(const Vec3& g, const Vec3& h, double s) {  // s (g h^T + h g^T) / 2
    Mat3 M;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) M(r, c) = 0.5 * s * (g[r] * h[c] + h[r] * g[c]);
    return M;
}
}  // namespace

// The adjugate split recovers both planes of (g h^T + h g^T)/2 and agrees with the planes from
// eig3x3known0 (the paper's route).
TEST(SplitDegenerateConic, RecoversBothPlanesAndAgreesWithTheEigenRoute) {
    std::mt19937_64 rng(10);
    std::normal_distribution<double> N(0, 1);
    for (int i = 0; i < 20000; ++i) {
        const Vec3 g = {{N(rng), N(rng), N(rng)}}, h = {{N(rng), N(rng), N(rng)}};
        const double scale = log_uniform(rng, -6, 6);
        const Mat3 M = sym_outer(g, h, scale);
        Vec3 n[2];
        ASSERT_EQ(split_degenerate_conic(M, n), 2);
        const bool direct = parallelism(n[0], g) > parallelism(n[0], h);
        EXPECT_NEAR(parallelism(n[0], direct ? g : h), 1, 1e-10);
        EXPECT_NEAR(parallelism(n[1], direct ? h : g), 1, 1e-10);
        // eig3x3known0: n+- = v_b +- sqrt(-s_s/s_b) v_s span the same two planes.
        const Eig3x3Known0 e = eig3x3known0(M);
        const double ratio = std::sqrt(e.sigma_small / -e.sigma_big);
        const Vec3 p = e.v_big + e.v_small * ratio, q = e.v_big - e.v_small * ratio;
        EXPECT_NEAR(std::max(parallelism(p, g), parallelism(p, h)), 1, 1e-9);
        EXPECT_NEAR(std::max(parallelism(q, g), parallelism(q, h)), 1, 1e-9);
    }
}

TEST(SplitDegenerateConic, SemidefiniteHasNoRealPlanesAndRankOneIsADoublePlane) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> N(0, 1);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 g = {{N(rng), N(rng), N(rng)}}, h = {{N(rng), N(rng), N(rng)}};
        Mat3 M;  // g g^T + h h^T: positive semi-definite, rank 2
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) M(r, c) = g[r] * g[c] + h[r] * h[c];
        Vec3 n[2];
        EXPECT_EQ(split_degenerate_conic(M, n), 0);
        const Mat3 G = sym_outer(g, g, -2.0);  // -2 g g^T: rank one
        ASSERT_EQ(split_degenerate_conic(G, n), 1);
        EXPECT_NEAR(parallelism(n[0], g), 1, 1e-12);
    }
}
