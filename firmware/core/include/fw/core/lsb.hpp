// Integer protocol units <-> controller scalar, for every scalar of the project.
//
//   S x = fw::from_lsb<S>(n, unit_per_lsb);            // n LSB -> n * unit_per_lsb
//   std::int32_t n = fw::to_lsb<S>(x, unit_per_lsb);   // round(x / unit_per_lsb), clamped
//
// double/float: exactly the expressions the nodes wrote before (S(n) * S(lsb), and
// x * S(1/lsb) rounded half away from zero, clamped to +-2e9), so their results are unchanged.
// fw::Fixed<F>: `S(n) * S(lsb)` is wrong in fixed point (S(n) saturates for n = 1e6 urad, and
// S(2^-30) is 0 in Q15.16), so the conversion is one int64 multiply by a constant mantissa
// and a shift, C = round(lsb 2^(F+s)) in [2^30, 2^31). With a constant `unit_per_lsb` the
// mantissa/shift computation folds at compile time (always_inline): no double arithmetic
// reaches the M3 image (checked with nm for __aeabi_d*).
#pragma once

#include <cstdint>

#include "fw/core/fixed.hpp"

namespace fw {

namespace lsb_detail {

/// k = m * 2^-s with m in [2^30, 2^31] (m = 0 for k <= 0). __builtin_frexp folds for a
/// constant k, so with a constant unit this is compile-time arithmetic.
struct MantShift {
  std::int64_t m;
  int s;
};
__attribute__((always_inline)) inline MantShift mant_shift(double k) {
  if (!(k > 0.0)) return {0, 0};
  int e = 0;
  const double f = __builtin_frexp(k, &e);  // k = f 2^e, f in [0.5, 1)
  const double m = f * 2147483648.0;  // in [2^30, 2^31)
  auto mi = static_cast<std::int64_t>(m);
  if (m - static_cast<double>(mi) >= 0.5) ++mi;  // round to nearest (m > 0)
  return {mi, 31 - e};
}

/// round(v m 2^-s), half away from zero (the float path's rounding), |v| < 2^32; results
/// beyond +-2^62 are clamped there (callers saturate further).
__attribute__((always_inline)) inline std::int64_t scale(std::int64_t v, MantShift ms) {
  const std::int64_t p = v * ms.m;  // |p| < 2^63
  if (ms.s <= 0) {
    const int sh = -ms.s;
    if (sh == 0) return p;
    if (sh >= 31) return p == 0 ? 0 : (p > 0 ? (std::int64_t{1} << 62) : -(std::int64_t{1} << 62));
    const std::int64_t lim = std::int64_t{1} << (62 - sh);
    if (p > lim) return std::int64_t{1} << 62;
    if (p < -lim) return -(std::int64_t{1} << 62);
    return p * (std::int64_t{1} << sh);
  }
  if (ms.s >= 63) return 0;
  const std::int64_t half = std::int64_t{1} << (ms.s - 1);
  return p >= 0 ? (p + half) >> ms.s : -((-p + half) >> ms.s);
}

}  // namespace lsb_detail

template <typename S>
struct LsbConv {
  static S from(std::int32_t n, double unit_per_lsb) { return S(n) * S(unit_per_lsb); }
  static std::int32_t to(S x, double unit_per_lsb) {
    S n = x * S(1.0 / unit_per_lsb);
    const S lim = S(2.0e9);
    if (n > lim) n = lim;
    if (n < -lim) n = -lim;
    return static_cast<std::int32_t>(n >= S(0) ? n + S(0.5) : n - S(0.5));
  }
};

template <int F>
struct LsbConv<Fixed<F>> {
  __attribute__((always_inline)) static inline Fixed<F> from(std::int32_t n, double unit_per_lsb) {
    const lsb_detail::MantShift ms = lsb_detail::mant_shift(unit_per_lsb * static_cast<double>(std::int64_t{1} << F));
    return Fixed<F>::from_raw(lsb_detail::scale(n, ms));
  }
  __attribute__((always_inline)) static inline std::int32_t to(Fixed<F> x, double unit_per_lsb) {
    const lsb_detail::MantShift ms =
        lsb_detail::mant_shift(1.0 / (unit_per_lsb * static_cast<double>(std::int64_t{1} << F)));
    const std::int64_t v = lsb_detail::scale(x.raw(), ms);
    constexpr std::int64_t lim = 2000000000;
    return static_cast<std::int32_t>(v > lim ? lim : (v < -lim ? -lim : v));
  }
};

/// A scale chosen at run time (e.g. the loop period), converted once: operator() has no
/// double arithmetic for any S (the constructor has; call it outside the step).
template <typename S>
class LsbScale {
 public:
  explicit LsbScale(double unit_per_lsb = 1.0) : k_(S(unit_per_lsb)) {}
  S operator()(std::int32_t n) const { return S(n) * k_; }

 private:
  S k_;
};

/// Fixed point: operator() is lsb_detail::scale(n, m 2^-s) bit for bit. The usual case, a
/// right shift (1 <= s < 63), is decided at construction: the mantissa kept as an int32 (m = 2^31
/// is stored as 2^30 with s − 1, the same rational) so the product is one 32 × 32 → 64 multiply,
/// and round half away from zero as (p + 2^(s−1) − [p < 0]) >> s with an arithmetic shift,
/// which equals scale()'s −((−p + 2^(s−1)) >> s) for p < 0. Left shifts and s >= 63 keep
/// scale()'s general path. 16 bytes, as the mantissa and shift alone.
template <int F>
class LsbScale<Fixed<F>> {
 public:
  explicit LsbScale(double unit_per_lsb = 1.0) {
    const lsb_detail::MantShift ms = lsb_detail::mant_shift(unit_per_lsb * static_cast<double>(std::int64_t{1} << F));
    std::int64_t m = ms.m;
    int s = ms.s;
    if (m == (std::int64_t{1} << 31)) {
      m >>= 1;
      --s;
    }
    right_ = s >= 1 && s < 63;
    if (right_) {
      wide_ = std::int64_t{1} << (s - 1);
      m32_ = static_cast<std::int32_t>(m);
      shift_ = static_cast<std::int16_t>(s);
    } else {
      wide_ = ms.m;
      shift_ = static_cast<std::int16_t>(ms.s);  // |s| < 2^11 for every finite double unit
    }
  }
  Fixed<F> operator()(std::int32_t n) const {
    if (right_) {
      const std::int64_t p = static_cast<std::int64_t>(n) * m32_;
      return Fixed<F>::from_raw((p + wide_ - static_cast<std::int64_t>(p < 0)) >> shift_);
    }
    return Fixed<F>::from_raw(lsb_detail::scale(n, lsb_detail::MantShift{wide_, shift_}));
  }

 private:
  std::int64_t wide_ = 0;   ///< right_: 2^(shift_ − 1); otherwise the general path's mantissa
  std::int32_t m32_ = 0;    ///< right_: the mantissa, < 2^31
  std::int16_t shift_ = 0;  ///< s (the general path's s otherwise)
  bool right_ = false;
};
static_assert(sizeof(LsbScale<Fixed<16>>) == 16, "a run-time scale is one mantissa-and-shift pair");

template <typename S>
inline S from_lsb(std::int32_t n, double unit_per_lsb) {
  return LsbConv<S>::from(n, unit_per_lsb);
}
template <typename S>
inline std::int32_t to_lsb(S x, double unit_per_lsb) {
  return LsbConv<S>::to(x, unit_per_lsb);
}

}  // namespace fw
