// scripts/ab-native.sh's program: p3p() (or, with --batch, p3p_batch()) of two builds (A, an
// earlier revision; B, this tree) in one process, passes interleaved, after checking that both
// return the same bits.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "lambdatwist/eval/dataset.hpp"

double a_pass(const Eigen::Vector3d*, const Eigen::Vector3d*, int);
double b_pass(const Eigen::Vector3d*, const Eigen::Vector3d*, int);
void a_solve(const Eigen::Vector3d*, const Eigen::Vector3d*, int, int*, double*);
void b_solve(const Eigen::Vector3d*, const Eigen::Vector3d*, int, int*, double*);
double a_batch_pass(const double*, const double*, int, double*, std::uint8_t*);
double b_batch_pass(const double*, const double*, int, double*, std::uint8_t*);

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    return v.size() % 2 ? v[h] : (v[h - 1] + v[h]) / 2;
}

int main(int argc, char** argv) {
    const int rounds = argc > 1 ? std::atoi(argv[1]) : 201;
    constexpr int n = 20000;  // problems per pass
    std::vector<const char*> names;
    bool batch = false;
    for (int k = 2; k < argc; ++k) {
        if (std::strcmp(argv[k], "--batch") == 0)
            batch = true;
        else
            names.push_back(argv[k]);
    }
    if (names.empty()) names.push_back("generic");
    for (const char* name : names) {
        lambdatwist::Dataset dataset;
        if (!lambdatwist::parse_dataset(name, &dataset)) {
            std::fprintf(stderr, "unknown dataset %s (%s)\n", name, lambdatwist::dataset_names());
            return 2;
        }
        const std::vector<lambdatwist::Sample> s = lambdatwist::generate_samples(dataset, n, 1);
        std::vector<Eigen::Vector3d> y(3 * n), x(3 * n);
        std::vector<double> yf(9 * n), xf(9 * n);
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) {
                y[3 * i + k] = s[i].y[k], x[3 * i + k] = s[i].x[k];
                for (int c = 0; c < 3; ++c) yf[9 * i + 3 * k + c] = s[i].y[k][c], xf[9 * i + 3 * k + c] = s[i].x[k][c];
            }
        std::vector<int> ca(n), cb(n);
        std::vector<double> pa(n * 64, 0.0), pb(n * 64, 0.0);
        a_solve(y.data(), x.data(), n, ca.data(), pa.data());
        b_solve(y.data(), x.data(), n, cb.data(), pb.data());
        // p3p_batch's outputs (4 poses of 19 values a problem), A's and B's.
        std::vector<double> qa(n * 76, 0.0), qb(n * 76, 0.0);
        std::vector<std::uint8_t> na(n), nb(n);
        a_batch_pass(yf.data(), xf.data(), n, qa.data(), na.data());
        b_batch_pass(yf.data(), xf.data(), n, qb.data(), nb.data());
        bool same = ca == cb && std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)) == 0 && na == nb;
        for (int i = 0; i < n && same; ++i)
            same = std::memcmp(&qa[76 * i], &qb[76 * i], na[i] * 19 * sizeof(double)) == 0;
        if (!same) {
            std::printf("%s: A and B return different poses\n", name);
            return 1;
        }
        const auto time = [&](bool a) {
            const auto t0 = std::chrono::steady_clock::now();
            volatile double sink =
                batch ? (a ? a_batch_pass : b_batch_pass)(yf.data(), xf.data(), n, qa.data(), na.data())
                      : (a ? a_pass : b_pass)(y.data(), x.data(), n);
            (void)sink;
            return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n;
        };
        for (int w = 0; w < 5; ++w) time(true), time(false);
        std::vector<double> ta, tb, ratio;
        for (int r = 0; r < rounds; ++r) {
            const bool a_first = r % 2 == 0;  // A B, B A, A B, ...
            const double first = time(a_first), second = time(!a_first);
            const double a = a_first ? first : second, b = a_first ? second : first;
            ta.push_back(a), tb.push_back(b), ratio.push_back(b / a);
        }
        std::printf("%-16s %s same poses; A %.1f ns, B %.1f ns a solve; B/A median of %d rounds %.4f\n", name,
                    batch ? "p3p_batch" : "p3p", median(ta), median(tb), rounds, median(ratio));
    }
    return 0;
}
