// The exponential and logarithm of the robot cores: for float fw::f32's (float_math.hpp, one
// reduction and one short polynomial, ≤ 1.5 ulp over their fast ranges, the library outside
// them), for every other scalar the scalar's own fw::exp / fw::log. The sin/cos of the arm
// angles go through detail::sin_cos in two_link_model.hpp the same way.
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

}  // namespace fw::robot::math
