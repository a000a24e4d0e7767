// A choice among three (an edge, a coordinate) that one source serves for the scalar solver and
// for lanes: an int index where T is double, two exclusive masks where T is a lane type
// (lanes.hpp). The steps written on it (p3p_steps.hpp) take values with select3 and test the
// choice with is_first / is_second / is_third, so they compile to indexing in scalar code and to
// selects in lane code, with the same value in every lane.
#pragma once

#include <type_traits>

#include "math/lanes.hpp"
#include "math/vec3.hpp"

namespace lambdatwist::detail {

template <class T>
using MaskOf = typename LaneTraits<T>::Mask;

// Per lane: index 0 where is0, 1 where is1, 2 where neither.
template <class Mk>
struct Choice3 {
    Mk is0, is1;
};
template <class T>
using ChoiceOf = std::conditional_t<LaneTraits<T>::N == 1, int, Choice3<MaskOf<T>>>;

// index_of_max3 and index_of_first_max3 (vec3.hpp): the same comparisons in every lane, so the
// same index (NaN included).
LAMBDATWIST_INLINE int choice_of_max3(double v0, double v1, double v2) { return index_of_max3(v0, v1, v2); }
LAMBDATWIST_INLINE int choice_of_first_max3(double v0, double v1, double v2) { return index_of_first_max3(v0, v1, v2); }
template <class F, class Mk = MaskOf<F>>
LAMBDATWIST_INLINE Choice3<Mk> choice_of_max3(F v0, F v1, F v2) {
    const Mk ge01 = v0 >= v1;
    return {ge01 & (v0 >= v2), ~ge01 & (v1 >= v2)};
}
template <class F, class Mk = MaskOf<F>>
LAMBDATWIST_INLINE Choice3<Mk> choice_of_first_max3(F v0, F v1, F v2) {
    const Mk first = (v0 >= v1) & (v0 >= v2);
    return {first, ~first & (v1 >= v2)};
}

// The choice whose index is 0 where is0, else 1 where is1, else 2.
LAMBDATWIST_INLINE int make_choice(bool is0, bool is1) { return pick(is0, 0, pick(is1, 1, 2)); }
template <class Mk>
LAMBDATWIST_INLINE Choice3<Mk> make_choice(Mk is0, Mk is1) {
    return {is0, ~is0 & is1};
}

LAMBDATWIST_INLINE bool is_first(int c) { return c == 0; }
LAMBDATWIST_INLINE bool is_second(int c) { return c == 1; }
LAMBDATWIST_INLINE bool is_third(int c) { return c == 2; }
template <class Mk>
LAMBDATWIST_INLINE Mk is_first(const Choice3<Mk>& c) {
    return c.is0;
}
template <class Mk>
LAMBDATWIST_INLINE Mk is_second(const Choice3<Mk>& c) {
    return c.is1;
}
template <class Mk>
LAMBDATWIST_INLINE Mk is_third(const Choice3<Mk>& c) {
    return ~c.is0 & ~c.is1;
}
// Per lane: whether two choices are the same index.
LAMBDATWIST_INLINE bool same_choice(int a, int b) { return a == b; }
template <class Mk>
LAMBDATWIST_INLINE Mk same_choice(const Choice3<Mk>& a, const Choice3<Mk>& b) {
    return (a.is0 & b.is0) | (a.is1 & b.is1) | (is_third(a) & is_third(b));
}

// v0, v1 or v2 as the choice says, per lane.
// (The scalar form chooses an address and returns a reference: no value is copied, and the
// compiler can choose by conditional moves rather than a branch on the data.)
template <class T>
LAMBDATWIST_INLINE const T& select3(int c, const T& v0, const T& v1, const T& v2) {
    const T* p = c == 1 ? &v1 : &v0;
    return *(c == 2 ? &v2 : p);
}
template <class Mk, class T>
LAMBDATWIST_INLINE T select3(const Choice3<Mk>& c, const T& v0, const T& v1, const T& v2) {
    return select(c.is0, v0, select(c.is1, v1, v2));
}

// v[c] of an array of three, per lane: an indexed load in scalar code.
template <class T>
LAMBDATWIST_INLINE const T& element(int c, const T* v) {
    return v[c];
}
template <class Mk, class T>
LAMBDATWIST_INLINE T element(const Choice3<Mk>& c, const T* v) {
    return select3(c, v[0], v[1], v[2]);
}

}  // namespace lambdatwist::detail
