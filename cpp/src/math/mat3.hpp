// Small 3x3 and 3-vector algebra on plain row-major arrays (the robust layer's error model, the
// planar solvers' homography and plane frame): every sum in a fixed order, as in vec3.hpp.
#pragma once

namespace lambdatwist::detail {

inline double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline void cross3(const double* a, const double* b, double* c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

// det [a b c] for columns a, b, c.
inline double det3(const double* a, const double* b, const double* c) {
    double bc[3];
    cross3(b, c, bc);
    return dot3(a, bc);
}

// 3x3 row-major products and the adjugate (the inverse up to the determinant).
inline void mul3(const double* A, const double* B, double* C) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) C[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
}

inline void adjugate3(const double* A, double* adj) {
    adj[0] = A[4] * A[8] - A[5] * A[7];
    adj[1] = A[2] * A[7] - A[1] * A[8];
    adj[2] = A[1] * A[5] - A[2] * A[4];
    adj[3] = A[5] * A[6] - A[3] * A[8];
    adj[4] = A[0] * A[8] - A[2] * A[6];
    adj[5] = A[2] * A[3] - A[0] * A[5];
    adj[6] = A[3] * A[7] - A[4] * A[6];
    adj[7] = A[1] * A[6] - A[0] * A[7];
    adj[8] = A[0] * A[4] - A[1] * A[3];
}

}  // namespace lambdatwist::detail
