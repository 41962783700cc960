// Single-precision sin/cos, exp and log for the range the controllers use, in float arithmetic
// only (no double, no tables): one argument reduction and one short polynomial each.
//
// newlib's sinf/cosf/expf/logf on a single-precision FPU are fdlibm's: sinf/cosf evaluate
// degree-13/14 kernels with a two-word reduced argument, logf a degree-14 series, each behind a
// generic range reduction and special-case tree; on the Cortex-M4F replays those calls were
// about a quarter of the robot's float step.
//
// Every multiply-add is an explicit fused one (detail::fma), so inside the fast ranges the
// results are the same bits on the host and on the target whatever the compiler's contraction
// setting: a host float run of a controller computes what its flash image computes here.
//
// Accuracy (tests/unit/core/float_math_test.cpp, dual: host and target, against the double
// functions over dense samples of each fast range and the reduction's worst cases): sin/cos
// ≤ 2.5 ulp of the result, or ≤ 2^-27 absolute near a zero of the function (≤ 2^-23 absolute
// everywhere); exp and log ≤ 1.5 ulp. The polynomials are the minimax fits of Cephes'
// sinf/cosf/expf/logf (S. L. Moshier); the reduction constants split π/2 and ln 2 so that k·C1
// (and k·C2) are exact for the ranges below. Outside the fast ranges (and for NaN, ±inf, zero,
// negatives, subnormals where they apply) each function returns the library's result, so every
// input has the library's special-value behaviour.
#pragma once

#include <cmath>
#include <cstdint>

namespace fw::f32 {

namespace detail {
inline std::uint32_t bits(float x) {
  std::uint32_t u;
  static_assert(sizeof u == sizeof x);
  __builtin_memcpy(&u, &x, sizeof u);
  return u;
}
inline float from_bits(std::uint32_t u) {
  float x;
  __builtin_memcpy(&x, &u, sizeof x);
  return x;
}
/// a·b + c with one rounding: VFMA on the Cortex-M4F, the library's exact fmaf elsewhere.
/// Every multiply-add below is written as one, so no contraction is left to the compiler and
/// the host's and the target's results are the same bits.
inline float fma(float a, float b, float c) { return __builtin_fmaf(a, b, c); }
/// Nearest integer of x·c (halves away from zero), |x·c| < 2^31: one fused x·c ± ½, truncated.
inline int round_product_to_int(float x, float c) { return static_cast<int>(fma(x, c, x < 0.0F ? -0.5F : 0.5F)); }
}  // namespace detail

/// |x| <= kTrigFastMax uses the fast reduction: k = round(x·2/π) <= 127, so k·kPio2C1 (17
/// significant bits) and k·kPio2C2 (14) are exact.
inline constexpr float kTrigFastMax = 200.0F;
inline constexpr float kPio2C1 = 0x1.921fp+0F;       // 1.5707855224609375, 17 bits
inline constexpr float kPio2C2 = 0x1.6a88p-17F;      // 1.0804273188114166e-05, 14 bits
inline constexpr float kPio2C3 = 0x1.0b4612p-34F;    // π/2 − C1 − C2, rounded
inline constexpr float kTwoOverPi = 0x1.45f306p-1F;

/// sin(r) and cos(r) for |r| <= π/4 (plus the reduction's rounding).
inline void sincos_kernel(float r, float& s, float& c) {
  using detail::fma;
  const float z = r * r;
  const float ps = fma(fma(-1.9515295891e-4F, z, 8.3321608736e-3F), z, -1.6666654611e-1F);
  s = fma(ps, z * r, r);
  const float pc = fma(fma(2.443315711809948e-5F, z, -1.388731625493765e-3F), z, 4.166664568298827e-2F);
  c = fma(pc, z * z, fma(-0.5F, z, 1.0F));
}

inline void sincos(float x, float& s, float& c) {
  const float ax = std::fabs(x);
  if (ax < 2.44140625e-4F) {  // |x| < 2^-12: sin x = x and cos x = 1 after rounding (x²/6 < 2^-26)
    s = x;
    c = 1.0F;
    return;
  }
  if (!(ax <= kTrigFastMax)) {  // large, inf, NaN: the library
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const int k = detail::round_product_to_int(x, kTwoOverPi);
  const float fk = static_cast<float>(k);
  const float r = detail::fma(-fk, kPio2C3, detail::fma(-fk, kPio2C2, detail::fma(-fk, kPio2C1, x)));
  float sr, cr;
  sincos_kernel(r, sr, cr);
  switch (static_cast<unsigned>(k) & 3U) {
    case 0U:
      s = sr;
      c = cr;
      break;
    case 1U:
      s = cr;
      c = -sr;
      break;
    case 2U:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

inline float sin(float x) {
  float s, c;
  sincos(x, s, c);
  return s;
}
inline float cos(float x) {
  float s, c;
  sincos(x, s, c);
  return c;
}

/// exp on [kExpFastMin, kExpFastMax]: n = round(x·log2 e) in [−126, 127] and the result is a
/// normal float; x = n·ln 2 + r with ln 2 = kLn2C1 + kLn2C2 (kLn2C1 has 9 significant bits).
inline constexpr float kExpFastMin = -87.0F;
inline constexpr float kExpFastMax = 88.0F;
inline constexpr float kLn2C1 = 0x1.63p-1F;         // 0.693359375, 9 bits
inline constexpr float kLn2C2 = -0x1.bd0106p-13F;   // ln 2 − kLn2C1, rounded
inline constexpr float kLog2e = 0x1.715476p+0F;

/// Below it e^x < 2^-150, which rounds to +0 (the library's result, without its call).
inline constexpr float kExpZeroBelow = -104.0F;

inline float exp(float x) {
  if (x < kExpZeroBelow) return 0.0F;  // also -inf
  if (!(x >= kExpFastMin && x <= kExpFastMax)) return std::exp(x);  // overflow, subnormal results, NaN
  using detail::fma;
  const int n = detail::round_product_to_int(x, kLog2e);
  const float fn = static_cast<float>(n);
  const float r = fma(-fn, kLn2C2, fma(-fn, kLn2C1, x));
  float q = fma(1.9875691500e-4F, r, 1.3981999507e-3F);
  q = fma(q, r, 8.3334519073e-3F);
  q = fma(q, r, 4.1665795894e-2F);
  q = fma(q, r, 1.6666665459e-1F);
  q = fma(q, r, 5.0000001201e-1F);
  const float p = fma(q, r * r, r + 1.0F);
  return p * detail::from_bits(static_cast<std::uint32_t>(n + 127) << 23U);
}

/// log of a positive normal finite x: x = m·2^e with m in [√½, √2), log x = log1p(m − 1) + e·ln 2.
inline float log(float x) {
  const std::uint32_t u = detail::bits(x);
  if (!(u >= 0x00800000U && u < 0x7F800000U)) return std::log(x);  // 0, negative, subnormal, inf, NaN
  int e = static_cast<int>(u >> 23U) - 126;
  float m = detail::from_bits((u & 0x007FFFFFU) | 0x3F000000U);  // [0.5, 1)
  if (m < 0.707106781186547524F) {
    --e;
    m = m + m - 1.0F;
  } else {
    m = m - 1.0F;
  }
  using detail::fma;
  const float z = m * m;
  float q = fma(7.0376836292e-2F, m, -1.1514610310e-1F);
  q = fma(q, m, 1.1676998740e-1F);
  q = fma(q, m, -1.2420140846e-1F);
  q = fma(q, m, 1.4249322787e-1F);
  q = fma(q, m, -1.6668057665e-1F);
  q = fma(q, m, 2.0000714765e-1F);
  q = fma(q, m, -2.4999993993e-1F);
  q = fma(q, m, 3.3333331174e-1F);
  const float fe = static_cast<float>(e);
  float y = fma(kLn2C2, fe, (q * m) * z);
  y = fma(-0.5F, z, y);
  return fma(kLn2C1, fe, m + y);
}

}  // namespace fw::f32
