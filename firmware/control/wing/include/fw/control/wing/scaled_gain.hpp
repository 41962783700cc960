// A constant gain c stored as a mantissa and a power-of-two scale, c = mant * 2^-m, applied as
// (x * mant) * 2^-m. For float/double this is bit-identical to x * c (scaling by a power of two
// is exact and commutes with rounding, barring under/overflow). In fixed point a small c
// (|c| << 1) keeps its full relative precision in mant (e.g. c = 5e-5 is 3 LSB in Q15.16, mant
// = c * 2^14 is 53 687 LSB), and the product loses at most ~1 LSB of the result. Wing fixed-point
// reformulation (docs/fixed/wing.md); computed once in double at configure time.
#pragma once

#include <cstdint>
#include <type_traits>

#include "fw/core/scalar.hpp"

namespace fw::wing {

template <typename S>
struct ScaledGain {
  S mant = S(0);
  S unscale = S(1);  ///< 2^-m
  bool scaled = false;
  bool q32 = false;  ///< fixed point: c holds the Q0.32 gain (make_one_product)
  /// The gain in one multiply. Where fw::kExactPow2Scaling<S>: mant * 2^-m, exactly the gain.
  /// In fixed point, made by make_one_product with |c| < 1/2: round(c 2^32), a Q0.32 integer
  /// applied as the high word of one 64-bit product (|x c| < |x| / 2 cannot saturate; 2^-32
  /// absolute resolution, at least that of mant 2^-m for m <= 16). Unused otherwise.
  std::conditional_t<kIsFixed<S>, std::int32_t, S> c{};

  /// m = the largest shift <= max_shift with |c| * 2^m < 0.5 * 2 (i.e. mant in [0.5, 1) when c is small).
  static ScaledGain make(double c, int max_shift = 14) {
    ScaledGain g;
    const double a = c < 0.0 ? -c : c;
    int m = 0;
    double scale = 1.0;
    while (a > 0.0 && a * scale * 2.0 < 1.0 && m < max_shift) {
      scale *= 2.0;
      ++m;
    }
    g.mant = S(c * scale);
    g.unscale = S(1.0 / scale);
    g.scaled = m > 0;
    if constexpr (kExactPow2Scaling<S>) g.c = S(g.mant * g.unscale);
    return g;
  }
  /// make(), and in fixed point a gain |c| < 1/2 applied as one Q0.32 product (see c). Used for
  /// the K-filter's state read-out scales. The backstepping, actuator and flutter gains keep
  /// the two products: with one product there the fixed-point LCO run's residual pitch over
  /// its last second rose from 0.58 mrad to 1.18 mrad (wing_closed_loop_test, limit 1 mrad),
  /// which is not explained yet (docs/fixed/perf.md).
  static ScaledGain make_one_product(double c, int max_shift) {
    ScaledGain g = make(c, max_shift);
    if constexpr (kIsFixed<S>) {
      if (g.scaled) {
        const double k = c * 4294967296.0;  // |k| < 2^31: |c| < 1/2
        const double r = k >= 0.0 ? k + 0.5 : k - 0.5;
        g.c = r >= 2147483647.0 ? 2147483647 : (r <= -2147483647.0 ? -2147483647 : static_cast<std::int32_t>(r));
        g.q32 = true;
      }
    }
    return g;
  }
  /// (x * mant) * 2^-m; where the scaling is exact that is x * c bit for bit (one multiply, no
  /// branch). In fixed point from make_one_product, x c rounded once: the high word of
  /// x c_Q0.32 + 2^31.
  S apply(S x) const {
    if constexpr (kExactPow2Scaling<S>) {
      return S(x * c);
    } else if constexpr (kIsFixed<S>) {
      if (!q32) return scaled ? S((x * mant) * unscale) : S(x * mant);
      const std::int64_t p = static_cast<std::int64_t>(x.raw()) * c + (std::int64_t{1} << 31);
      return S::from_raw(static_cast<std::int32_t>(p >> 32));  // |p >> 32| <= 2^30: never clamps
    } else {
      return scaled ? S((x * mant) * unscale) : S(x * mant);
    }
  }
};

}  // namespace fw::wing

namespace fw::wing {

/// c * y^k for a constant c of any magnitude (1e-5 ... 2e7 in the wing's K-filter inputs):
///  - |c| >= 1: (g y)^k with g = |c|^(1/k) (sign applied last), so no constant exceeds ~30 and
///    every intermediate (g y)^i lies between g y and the result;
///  - |c| < 1: (mant y) y ... y * 2^-m (ScaledGain), every intermediate <= the result's
///    magnitude times 2^m <= |y|.
/// Equal to c * y^k in float/double up to k roundings.
template <typename S>
struct PowGain {
  S g = S(0);
  ScaledGain<S> small{};
  bool large = false, negative = false;
  unsigned k = 1;

  static PowGain make(double c, unsigned power) {
    PowGain p;
    p.k = power;
    const double a = c < 0.0 ? -c : c;
    p.negative = c < 0.0;
    p.large = a >= 1.0;
    if (p.large) {
      p.g = S(fw::exp(fw::log(a) / static_cast<double>(power)));
    } else {
      p.small = ScaledGain<S>::make(c);
    }
    return p;
  }
  S apply(S y) const { return power(y, k); }
  /// apply() for a power K known at compile time (k == K): the loops unroll.
  template <unsigned K>
  S apply_k(S y) const {
    return power(y, K);
  }

 private:
  S power(S y, unsigned n) const {
    if constexpr (kExactPow2Scaling<S>) {
      if (!large) {  // (c y) y ... y: the same bits as (mant y) y ... y 2^-m
        S r = small.c * y;
        for (unsigned i = 1; i < n; ++i) r = r * y;
        return r;
      }
    }
    if (large) {
      const S v = g * y;
      S r = v;
      for (unsigned i = 1; i < n; ++i) r = r * v;
      return negative ? S(-r) : r;
    }
    S r = small.mant * y;
    for (unsigned i = 1; i < n; ++i) r = r * y;
    return small.scaled ? S(r * small.unscale) : r;
  }
};

}  // namespace fw::wing
