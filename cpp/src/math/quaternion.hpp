// The one rotation-to-quaternion formula: the scalar solver, the candidate and batch lanes and
// the public rotation_to_quaternion all call quaternion_from_rotation<T>, T double or a lane type
// (lanes.hpp), so each gives the same bits for the same R.
#pragma once

#include "math/lanes.hpp"
#include "math/vec3.hpp"

namespace lambdatwist::detail {

template <class F>
struct Q4 {
    F v[4];  // w, x, y, z
};
template <class F, class Mk>
LAMBDATWIST_INLINE Q4<F> select(Mk m, const Q4<F>& a, const Q4<F>& b) {
    return {
        {select(m, a.v[0], b.v[0]), select(m, a.v[1], b.v[1]), select(m, a.v[2], b.v[2]), select(m, a.v[3], b.v[3])}};
}

// Unit quaternion (w >= 0) of an orthonormal R: Shepperd's method without its four-way branch.
// For a rotation, K = [[1+tr, R21-R12, R02-R20, R10-R01], [., 1+2R00-tr, R01+R10, R02+R20],
// [., ., 1+2R11-tr, R12+R21], [., ., ., 1+2R22-tr]] (symmetric) equals 4 q q^T, so its row with
// the largest diagonal, divided by 2 sqrt(that diagonal), is +-q with no cancellation; the sign
// of its first entry makes w >= 0. The row is chosen by selects (ties to the earlier row), so
// the lanes need no branch. For R orthonormal to rounding the result is unit to rounding, with
// no normalising step.
template <class F>
LAMBDATWIST_INLINE Q4<F> quaternion_from_rotation(const M3<F>& R) {
    using Mk = decltype(R(0, 0) >= R(0, 0));
    const F tr = R(0, 0) + R(1, 1) + R(2, 2);
    const F d0 = 1 + tr, d1 = 1 + 2 * R(0, 0) - tr, d2 = 1 + 2 * R(1, 1) - tr, d3 = 1 + 2 * R(2, 2) - tr;
    const F k01 = R(2, 1) - R(1, 2), k02 = R(0, 2) - R(2, 0), k03 = R(1, 0) - R(0, 1);
    const F k12 = R(0, 1) + R(1, 0), k13 = R(0, 2) + R(2, 0), k23 = R(1, 2) + R(2, 1);
    const Mk first = d0 >= d1, third = d2 >= d3;
    const F Kaa = max2(d0, d1), Kbb = max2(d2, d3);  // the values select(first, d0, d1) etc. take (R finite)
    const Mk use_a = Kaa >= Kbb;
    const Q4<F> row = select(use_a, select(first, Q4<F>{{d0, k01, k02, k03}}, Q4<F>{{k01, d1, k12, k13}}),
                             select(third, Q4<F>{{k02, k12, d2, k23}}, Q4<F>{{k03, k13, k23, d3}}));
    const F f = copysign(0.5 / sqrt(max2(Kaa, Kbb)), row.v[0]);  // NOLINT
    return {{row.v[0] * f, row.v[1] * f, row.v[2] * f, row.v[3] * f}};
}

}  // namespace lambdatwist::detail
