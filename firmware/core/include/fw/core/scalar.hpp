// Scalar-generic math entry points used by every controller core.
//
// Controllers call fw::sqrt, fw::exp, ... instead of std:: so that one source serves
// double (host reference), float (Cortex-M4F) and the project's fixed-point type
// (Cortex-M3), which provides its own overloads of these names in namespace fw.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace fw {

template <typename S>
using EnableIfFloat = std::enable_if_t<std::is_floating_point_v<S>, int>;

/// True for scalars in which multiplying by a power of two is exact and commutes with rounding
/// (IEEE binary floating point, barring underflow to subnormals and overflow): (x * m) * 2^-k
/// equals x * (m * 2^-k) bit for bit, so a constant kept as mantissa and shift for fixed point
/// can be applied as one multiply. float, double, and any scalar that declares
/// `static constexpr bool kExactPow2Scaling = true` (fw::Counted, which computes in double).
template <typename S, typename = void>
struct exact_pow2_scaling : std::is_floating_point<S> {};
template <typename S>
struct exact_pow2_scaling<S, std::void_t<decltype(S::kExactPow2Scaling)>> : std::bool_constant<S::kExactPow2Scaling> {};
template <typename S>
inline constexpr bool kExactPow2Scaling = exact_pow2_scaling<S>::value;

template <typename S, EnableIfFloat<S> = 0> inline S sqrt(S x) { return std::sqrt(x); }
template <typename S, EnableIfFloat<S> = 0> inline S sin(S x) { return std::sin(x); }
template <typename S, EnableIfFloat<S> = 0> inline S cos(S x) { return std::cos(x); }
template <typename S, EnableIfFloat<S> = 0> inline S exp(S x) { return std::exp(x); }
template <typename S, EnableIfFloat<S> = 0> inline S log(S x) { return std::log(x); }
template <typename S, EnableIfFloat<S> = 0> inline S abs(S x) { return std::fabs(x); }
template <typename S, EnableIfFloat<S> = 0> inline S atan2(S y, S x) { return std::atan2(y, x); }
template <typename S, EnableIfFloat<S> = 0> inline S tanh(S x) { return std::tanh(x); }
template <typename S, EnableIfFloat<S> = 0> inline bool isfinite(S x) { return std::isfinite(x); }

/// sin and cos of the same argument (the two library calls; fw::f32::sincos in float_math.hpp
/// shares one reduction for float).
template <typename S, EnableIfFloat<S> = 0>
inline void sincos(S x, S& s, S& c) {
  s = std::sin(x);
  c = std::cos(x);
}

/// x^n for a non-negative integer n by repeated squaring (exact operation count,
/// no pow() call: pow on float targets pulls large library code).
template <typename S>
constexpr S pow_int(S x, unsigned n) {
  S r = S(1);
  S b = x;
  while (n != 0U) {
    if ((n & 1U) != 0U) r = r * b;
    b = b * b;
    n >>= 1U;
  }
  return r;
}

template <typename S>
constexpr S sign(S x) {
  return x > S(0) ? S(1) : (x < S(0) ? S(-1) : S(0));
}

template <typename S>
constexpr S square(S x) {
  return x * x;
}

template <typename S>
constexpr S pi() {
  return S(3.14159265358979323846);
}

}  // namespace fw
#include "fw/core/fixed.hpp"  // fixed-point overloads of the names above
