// The transcendental functions of the robot cores, in one place: for float fw::f32's
// (float_math.hpp, one reduction and one short polynomial, ≤ 2.5 ulp (sin/cos) and ≤ 1.5 ulp
// (exp, log) over their fast ranges, the library outside them), for every other scalar the
// scalar's own fw::exp / fw::log / fw::sin / fw::cos.
//
// The other cores keep the library functions for float: the UUV's float reference p_d(t)
// amplifies one ulp of position to about 0.25 rad/s of commanded rate (uuv_target_test.cpp),
// so it keeps the function its host references were computed with; the wing calls none.
//
// Qualified calls in templates bind at definition: include fw/core/counting_scalar.hpp before
// this header to count fw::Counted's calls (as for every controller header).
#pragma once

#include "fw/core/fixed.hpp"
#include "fw/core/float_math.hpp"
#include "fw/core/scalar.hpp"

namespace fw::robot::math {

template <typename S>
S exp(S x) {
  return fw::exp(x);
}
inline float exp(float x) { return fw::f32::exp(x); }

template <typename S>
S log(S x) {
  return fw::log(x);
}
inline float log(float x) { return fw::f32::log(x); }

/// sin and cos of one angle (the arm trig, two_link_model.hpp): two calls in general, one
/// reduction for both in float (fw::f32::sincos) and in fixed point (fw::sincos, bit-identical
/// to fw::sin and fw::cos).
template <typename S>
void sin_cos(S x, S& s, S& c) {
  s = fw::sin(x);
  c = fw::cos(x);
}
inline void sin_cos(float x, float& s, float& c) { fw::f32::sincos(x, s, c); }
template <int F>
void sin_cos(Fixed<F> x, Fixed<F>& s, Fixed<F>& c) {
  fw::sincos(x, s, c);
}

/// sin and cos of a + b given those of a and b (the arm's q1 + q2). In general (float
/// included) the functions of the rounded sum. In fixed point the angle-sum identity
/// sin(a + b) = sa cb + ca sb, cos(a + b) = ca cb - sa sb, each summed exactly and rounded once
/// (fw::exact_sum2): four SMLALs instead
/// of a third sin/cos evaluation (~175 Cortex-M3 instructions). Error bound in
/// tests/unit/robot/model_test.cpp (RobotModel.AngleSumTrigWithinBound). Float keeps the third
/// evaluation (docs/fixed/perf.md, "Tried, not kept").
template <typename S>
void sin_cos_sum(S a, S b, S /*sa*/, S /*ca*/, S /*sb*/, S /*cb*/, S& s, S& c) {
  sin_cos(S(a + b), s, c);
}
template <int F>
void sin_cos_sum(Fixed<F> /*a*/, Fixed<F> /*b*/, Fixed<F> sa, Fixed<F> ca, Fixed<F> sb, Fixed<F> cb, Fixed<F>& s,
                 Fixed<F>& c) {
  s = exact_sum2(sa, cb, ca, sb);
  c = exact_sum2(ca, cb, -sa, sb);
}

}  // namespace fw::robot::math
