// Small dense linear algebra on plain row-major arrays (n <= 9) for the calibration: Cholesky,
// a symmetric eigen-decomposition by cyclic Jacobi rotations, and the nearest rotation. Plain
// loops instead of Eigen's dynamic-size and eigen-solver code, which would bring Eigen's general
// matrix kernels into the wasm module.
#pragma once

#include <cmath>

namespace lambdatwist::detail {

// In place: A (n x n, lower triangle read) becomes its Cholesky factor L; false if A is not
// positive definite.
inline bool cholesky(double* A, int n) {
    for (int j = 0; j < n; ++j) {
        double d = A[(n + 1) * j];
        for (int k = 0; k < j; ++k) d -= A[n * j + k] * A[n * j + k];
        if (!(d > 0)) return false;
        A[(n + 1) * j] = std::sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double v = A[n * i + j];
            for (int k = 0; k < j; ++k) v -= A[n * i + k] * A[n * j + k];
            A[n * i + j] = v / A[(n + 1) * j];
        }
    }
    return true;
}

// x = (L L^T)^-1 b for a factor from cholesky().
inline void cholesky_solve(const double* L, int n, const double* b, double* x) {
    for (int i = 0; i < n; ++i) {
        double v = b[i];
        for (int k = 0; k < i; ++k) v -= L[n * i + k] * x[k];
        x[i] = v / L[(n + 1) * i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double v = x[i];
        for (int k = i + 1; k < n; ++k) v -= L[n * k + i] * x[k];
        x[i] = v / L[(n + 1) * i];
    }
}

// A symmetric A (n x n, overwritten) = V diag(w) V^T: eigenvalues w (unordered), eigenvectors the
// columns of V. Cyclic Jacobi: each rotation zeroes one off-diagonal pair; sweeps until the
// off-diagonal part is rounding beside the whole.
inline void symmetric_eigen(double* A, int n, double* w, double* V) {
    for (int i = 0; i < n * n; ++i) V[i] = 0;
    for (int i = 0; i < n; ++i) V[(n + 1) * i] = 1;
    for (int sweep = 0; sweep < 60; ++sweep) {
        double off = 0, all = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) (i == j ? all : off) += A[n * i + j] * A[n * i + j];
        if (!(off > 1e-32 * (all + off))) break;
        for (int p = 0; p < n; ++p) {
            for (int q = p + 1; q < n; ++q) {
                const double apq = A[n * p + q];
                if (apq == 0) continue;
                const double theta = (A[n * q + q] - A[n * p + p]) / (2 * apq);
                const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < n; ++k) {  // A J
                    const double akp = A[n * k + p], akq = A[n * k + q];
                    A[n * k + p] = c * akp - s * akq;
                    A[n * k + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; ++k) {  // J^T (A J)
                    const double apk = A[n * p + k], aqk = A[n * q + k];
                    A[n * p + k] = c * apk - s * aqk;
                    A[n * q + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < n; ++k) {  // V J
                    const double vkp = V[n * k + p], vkq = V[n * k + q];
                    V[n * k + p] = c * vkp - s * vkq;
                    V[n * k + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    for (int i = 0; i < n; ++i) w[i] = A[(n + 1) * i];
}

// The unit null direction of a symmetric positive semi-definite A (n x n, overwritten): the
// eigenvector of its smallest eigenvalue, into x; *smallest and *second get the two smallest
// eigenvalues, *largest the largest.
inline void null_vector(double* A, int n, double* x, double* smallest, double* second, double* largest) {
    double w[9], V[81];
    symmetric_eigen(A, n, w, V);
    int lo = 0;
    for (int i = 1; i < n; ++i)
        if (w[i] < w[lo]) lo = i;
    double next = INFINITY, top = w[0];
    for (int i = 0; i < n; ++i) {
        if (i != lo && w[i] < next) next = w[i];
        if (w[i] > top) top = w[i];
    }
    for (int i = 0; i < n; ++i) x[i] = V[n * i + lo];
    *smallest = w[lo];
    *second = next;
    *largest = top;
}

// The rotation nearest a 3 x 3 M with det M > 0 (its orthogonal polar factor): Newton's
// iteration R <- (R + R^-T) / 2, which converges quadratically from M.
inline void nearest_rotation(const double M[9], double R[9]) {
    for (int i = 0; i < 9; ++i) R[i] = M[i];
    for (int it = 0; it < 30; ++it) {
        // R^-T = cofactor(R) / det R.
        const double c[9] = {R[4] * R[8] - R[5] * R[7], R[5] * R[6] - R[3] * R[8], R[3] * R[7] - R[4] * R[6],
                             R[2] * R[7] - R[1] * R[8], R[0] * R[8] - R[2] * R[6], R[1] * R[6] - R[0] * R[7],
                             R[1] * R[5] - R[2] * R[4], R[2] * R[3] - R[0] * R[5], R[0] * R[4] - R[1] * R[3]};
        const double det = R[0] * c[0] + R[1] * c[1] + R[2] * c[2];
        double change = 0;
        for (int i = 0; i < 9; ++i) {
            const double next = 0.5 * (R[i] + c[i] / det);
            change += (next - R[i]) * (next - R[i]);
            R[i] = next;
        }
        if (!(change > 1e-30)) break;
    }
}

}  // namespace lambdatwist::detail
