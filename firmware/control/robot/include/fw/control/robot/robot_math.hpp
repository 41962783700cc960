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

}  // namespace fw::robot::math
