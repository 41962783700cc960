// Fixed-point scalar for the FPU-less Cortex-M3 build.
//
//   fw::Fixed<F>   signed Q(31-F).F: int32 storage, value = raw * 2^-F, 1 <= F <= 30.
//
// Design decisions (see docs/fixed_point.md):
//  - Explicit conversions only. `S(0.25)` is an explicit constexpr constructor from double;
//    with a literal argument the compiler folds it, so no soft-float code reaches the step
//    (checked on the M3 image: no __aeabi_d* in the controller step). `to_double()` and an
//    explicit `operator double()` go the other way (host traces, tests).
//  - Saturation instead of wrap. Every operation that would leave the range clamps to a rail
//    +-(2^31-1) raw (the range is symmetric; INT32_MIN is never produced, so unary minus is
//    exact) and increments a sticky global counter (fixed_saturation_count()). The rails play
//    the role of +-Inf: fw::isfinite(x) is false exactly when x sits on a rail, so the
//    controllers' "never output NaN/Inf" checks and fw::saturate() send a saturated
//    computation to the safe output / the actuator limit. A rail is not absorbing (rail*0.5
//    is finite again); the counter is, which is what tests and the hil runs report.
//  - 64-bit intermediates: products are int32 x int32 -> int64 (one SMULL on the M3), rounded
//    to nearest; quotients use one 32-bit UDIV when the shifted dividend fits, else a long
//    division in 32-bit UDIV chunks (no 64-bit library division). Both bit-identical to
//    round((a << F) / b) in 64 bits (docs/fixed/perf.md).
//  - Math (sqrt, sin, cos, exp, log, atan2, tanh) is computed in an internal Q2.30 / int64
//    working precision and rounded once to Q.F; errors are stated and tested in
//    tests/unit/fixed (about 1 output LSB for F <= 24).
//  - Domain errors saturate and count: sqrt(x<0) = 0, log(x<=0) = -rail, x/0 = +-rail.
//  - No exceptions, no heap, no floating point except in the explicit conversions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace fw {

namespace fixed_detail {

/// Sticky saturation / domain-error counter (diagnostics; like errno it is global state and
/// does not feed back into any computation).
inline std::uint32_t g_saturations = 0;

// Host-only profile of every arithmetic result (FW_FIXED_PROFILE, on by default off-target):
// the largest magnitude produced (before saturation, in raw LSB) and the number of products
// of non-zero operands that rounded to 0 (resolution loss). It reads what the Q-format
// choice needs from a whole closed-loop run; it never changes a result. Off on the target.
#ifndef FW_FIXED_PROFILE
#if defined(__arm__)
#define FW_FIXED_PROFILE 0
#else
#define FW_FIXED_PROFILE 1
#endif
#endif
struct Profile {
  std::int64_t peak_raw = 0;         ///< max |result| in LSB, before saturation
  std::uint64_t mul_underflows = 0;  ///< a*b with a, b != 0 that rounded to 0
  std::uint64_t results = 0;         ///< results seen
};
inline Profile g_profile{};
inline void profile_result(std::int64_t r) {
  const std::int64_t a = r < 0 ? -r : r;
  if (a > g_profile.peak_raw) g_profile.peak_raw = a;
  ++g_profile.results;
}
inline void profile_underflow() { ++g_profile.mul_underflows; }

/// Not constexpr on purpose: a saturating constant expression (e.g. a constexpr S(1e9) that
/// does not fit the format) is a compile-time error instead of a silent clamp.
inline void note_saturation() { ++g_saturations; }

constexpr std::int32_t kRailPos = std::numeric_limits<std::int32_t>::max();
constexpr std::int32_t kRailNeg = -kRailPos;

constexpr std::int32_t sat32(std::int64_t v) {
  if (v > kRailPos) {
    note_saturation();
    return kRailPos;
  }
  if (v < kRailNeg) {
    note_saturation();
    return kRailNeg;
  }
  return static_cast<std::int32_t>(v);
}

/// Round-to-nearest arithmetic right shift of a 64-bit value (s >= 1).
constexpr std::int64_t rshift_round(std::int64_t v, int s) {
  return (v + (std::int64_t{1} << (s - 1))) >> s;
}

/// Index of the most significant set bit of v > 0.
inline int msb64(std::uint64_t v) { return 63 - __builtin_clzll(v); }
inline int msb32(std::uint32_t v) { return 31 - __builtin_clz(v); }

// ---- internal Q2.30 working precision (int64 holding Q30) ------------------------------
constexpr int kW = 30;
constexpr std::int64_t kOneW = std::int64_t{1} << kW;
constexpr std::int64_t q30(double v) {
  return static_cast<std::int64_t>(v * 1073741824.0 + (v >= 0 ? 0.5 : -0.5));
}
constexpr std::int64_t mulw(std::int64_t a, std::int64_t b) { return rshift_round(a * b, kW); }

constexpr std::int64_t kLn2W = q30(0.69314718055994530942);
/// log2(e) = (kLog2eHi + kLog2eLo 2^-30) 2^-30: 60 bits, so exp's argument scaling adds
/// < 1e-18 relative error (a single Q30 constant would cost up to 5e-9 at x = 10).
constexpr std::int64_t kLog2eHi = 1549082004;
constexpr std::int64_t kLog2eLo = 730005015;
constexpr std::int64_t kPiW = q30(3.14159265358979323846);
constexpr std::int64_t kHalfPiW = q30(1.57079632679489661923);
constexpr std::int64_t kSixthPiW = q30(0.52359877559829887308);
constexpr std::int64_t kSqrt3W = q30(1.73205080756887729353);
constexpr std::int64_t kTan15W = q30(0.26794919243112270647);  // tan(pi/12) = 2 - sqrt(3)
constexpr std::int64_t kSqrtHalfW = q30(0.70710678118654752440);
/// 2^32 / (2 pi): radians (Q0 scale) -> turns in Q32.
constexpr std::int64_t kInv2PiQ32 = 683565276;  // round(2^32 / (2 pi)) = 683565275.58

// Polynomial kernels: Horner in Q30 on int64 with constant coefficient tables (no division
// in the loops: on the M3 a 64-bit division is a library call of ~100+ instructions).
constexpr double kFact[] = {1.0, 1.0, 2.0, 6.0, 24.0, 120.0, 720.0, 5040.0, 40320.0, 362880.0, 3628800.0,
                            39916800.0, 479001600.0, 6227020800.0, 87178291200.0};
/// exp(z) = sum z^k / k!, k = 0..10.
constexpr std::int64_t kExpC[11] = {q30(1.0 / kFact[0]), q30(1.0 / kFact[1]), q30(1.0 / kFact[2]),
                                    q30(1.0 / kFact[3]), q30(1.0 / kFact[4]), q30(1.0 / kFact[5]),
                                    q30(1.0 / kFact[6]), q30(1.0 / kFact[7]), q30(1.0 / kFact[8]),
                                    q30(1.0 / kFact[9]), q30(1.0 / kFact[10])};
/// sin t = t sum (-1)^n z^n / (2n+1)!, z = t^2, n = 0..6; cos t = sum (-1)^n z^n / (2n)!, n = 0..7.
constexpr std::int64_t kSinC[7] = {q30(1.0 / kFact[1]),  q30(-1.0 / kFact[3]), q30(1.0 / kFact[5]),
                                   q30(-1.0 / kFact[7]), q30(1.0 / kFact[9]),  q30(-1.0 / kFact[11]),
                                   q30(1.0 / kFact[13])};
constexpr std::int64_t kCosC[8] = {q30(1.0 / kFact[0]),  q30(-1.0 / kFact[2]),  q30(1.0 / kFact[4]),
                                   q30(-1.0 / kFact[6]), q30(1.0 / kFact[8]),   q30(-1.0 / kFact[10]),
                                   q30(1.0 / kFact[12]), q30(-1.0 / kFact[14])};
/// 2 atanh(s) = 2 sum s^(2n+1) / (2n+1), n = 0..5; atan t = sum (-1)^n t^(2n+1) / (2n+1), n = 0..6.
constexpr std::int64_t kAtanhC[6] = {q30(1.0), q30(1.0 / 3), q30(1.0 / 5), q30(1.0 / 7), q30(1.0 / 9), q30(1.0 / 11)};
constexpr std::int64_t kAtanC[7] = {q30(1.0),      q30(-1.0 / 3), q30(1.0 / 5),  q30(-1.0 / 7),
                                    q30(1.0 / 9),  q30(-1.0 / 11), q30(1.0 / 13)};

template <std::size_t N>
inline std::int64_t horner_w(const std::int64_t (&c)[N], std::int64_t z) {
  std::int64_t p = c[N - 1];
#pragma GCC unroll 16
  for (std::size_t i = 1; i < N; ++i) p = c[N - 1 - i] + mulw(z, p);
  return p;
}

/// 2^f for f in [0, 1) given in Q30; result in Q30, in [2^30, 2^31).
/// Taylor series of exp(f ln2) to degree 10 (truncation < 4e-10).
inline std::int64_t exp2_frac_w(std::int64_t f) { return horner_w(kExpC, mulw(f, kLn2W)); }

/// log(m) for m in [sqrt(1/2), sqrt(2)] given in Q30; result in Q30.
/// 2 atanh(s), s = (m-1)/(m+1) in [-0.172, 0.172], odd series to s^11 (truncation < 2e-10).
inline std::int64_t log_mant_w(std::int64_t m) {
  const std::int64_t s = ((m - kOneW) * kOneW) / (m + kOneW);
  return 2 * mulw(s, horner_w(kAtanhC, mulw(s, s)));
}

/// sin and cos of theta in [0, pi/2] (Q30): the Taylor series run on [0, pi/4] only (the
/// other octant through sin t = cos(pi/2 - t)), where degree 13 / 14 truncates below 1e-12
/// and the tiny top coefficients' rounding does not matter (z = t^2 <= 0.62).
inline std::int64_t sin_oct_w(std::int64_t t) { return mulw(t, horner_w(kSinC, mulw(t, t))); }
inline std::int64_t cos_oct_w(std::int64_t t) { return horner_w(kCosC, mulw(t, t)); }
constexpr std::int64_t kQuarterPiW = q30(0.78539816339744830962);
inline std::int64_t sin_quarter_w(std::int64_t t) {
  return t <= kQuarterPiW ? sin_oct_w(t) : cos_oct_w(kHalfPiW - t);
}
inline std::int64_t cos_quarter_w(std::int64_t t) {
  return t <= kQuarterPiW ? cos_oct_w(t) : sin_oct_w(kHalfPiW - t);
}

/// atan(t) for t in [0, 1] (Q30). One argument reduction by pi/6 above tan(pi/12), then the
/// odd Taylor series to t^13 on [0, 0.268] (truncation < 1e-9).
inline std::int64_t atan_unit_w(std::int64_t t) {
  std::int64_t base = 0;
  if (t > kTan15W) {
    t = ((mulw(kSqrt3W, t) - kOneW) * kOneW) / (kSqrt3W + t);
    base = kSixthPiW;
  }
  return base + mulw(t, horner_w(kAtanC, mulw(t, t)));
}

}  // namespace fixed_detail

/// Number of saturations / domain errors since the last reset (sticky). Its difference across
/// one computation tells whether that computation left the format (the fixed-point UUV law
/// evaluates a step again in coarse units when it did); that holds only while no other code,
/// e.g. an interrupt handler, does fixed-point arithmetic in between.
inline std::uint32_t fixed_saturation_count() { return fixed_detail::g_saturations; }
inline void fixed_reset_saturation_count() { fixed_detail::g_saturations = 0; }
/// Host profile (see FW_FIXED_PROFILE); zeros on the target.
inline fixed_detail::Profile fixed_profile() { return fixed_detail::g_profile; }
inline void fixed_reset_profile() { fixed_detail::g_profile = fixed_detail::Profile{}; }

template <int F>
class Fixed {
  static_assert(F >= 1 && F <= 30, "fraction bits must be in [1, 30]");

 public:
  using Raw = std::int32_t;
  static constexpr int kFrac = F;
  static constexpr int kInt = 31 - F;  ///< integer bits (plus sign)

  // cppcheck-suppress uninitMemberVar ; deliberately trivial (uninitialised, like a double)
  Fixed() = default;  // trivial, like double: State structs stay trivially copyable

  /// Round to nearest, saturating; NaN maps to 0 (and counts).
  explicit constexpr Fixed(double v) : raw_(from_double(v)) {}
  explicit constexpr Fixed(float v) : raw_(from_double(static_cast<double>(v))) {}
  template <typename I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  explicit constexpr Fixed(I v) : raw_(from_int(v)) {}
  /// Change of format (rounding, saturating).
  template <int G, std::enable_if_t<G != F, int> = 0>
  explicit constexpr Fixed(Fixed<G> o) : raw_(convert<G>(o.raw())) {}

  static constexpr Fixed from_raw(std::int64_t r) {
#if FW_FIXED_PROFILE
    if (!__builtin_is_constant_evaluated()) fixed_detail::profile_result(r);
#endif
    return Fixed(RawTag{}, fixed_detail::sat32(r));
  }
  constexpr Raw raw() const { return raw_; }

  constexpr double to_double() const { return static_cast<double>(raw_) * kLsb; }
  constexpr float to_float() const { return static_cast<float>(to_double()); }
  explicit constexpr operator double() const { return to_double(); }
  explicit constexpr operator float() const { return to_float(); }
  /// Truncation toward zero, as for float -> int (nodes round with x + S(0.5) first).
  template <typename I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  explicit constexpr operator I() const {
    const std::int32_t t = raw_ >= 0 ? (raw_ >> F) : -((-raw_) >> F);
    return static_cast<I>(t);
  }

  static constexpr double lsb() { return kLsb; }
  static constexpr Fixed max() { return from_raw_unchecked(fixed_detail::kRailPos - 1); }
  static constexpr Fixed lowest() { return from_raw_unchecked(fixed_detail::kRailNeg + 1); }
  static constexpr Fixed rail() { return from_raw_unchecked(fixed_detail::kRailPos); }
  static constexpr Fixed epsilon() { return from_raw_unchecked(1); }

  // ---- arithmetic -------------------------------------------------------------------
  constexpr Fixed operator-() const { return from_raw_unchecked(-raw_); }
  constexpr Fixed operator+() const { return *this; }

  // Fast path: one ADDS/SUBS and an overflow test; the int64 saturating path only on
  // overflow (or a result of INT32_MIN, outside the symmetric range).
  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    std::int32_t r = 0;
    if (__builtin_add_overflow(a.raw_, b.raw_, &r) || r == fixed_detail::kRailNeg - 1) {
      return from_raw(static_cast<std::int64_t>(a.raw_) + b.raw_);
    }
    return checked_result(r);
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    std::int32_t r = 0;
    if (__builtin_sub_overflow(a.raw_, b.raw_, &r) || r == fixed_detail::kRailNeg - 1) {
      return from_raw(static_cast<std::int64_t>(a.raw_) - b.raw_);
    }
    return checked_result(r);
  }
  friend __attribute__((always_inline)) constexpr Fixed operator*(Fixed a, Fixed b) {
    const std::int64_t p = static_cast<std::int64_t>(a.raw_) * b.raw_;
#if FW_FIXED_PROFILE
    if (!__builtin_is_constant_evaluated() && p != 0 && fixed_detail::rshift_round(p, F) == 0) {
      fixed_detail::profile_underflow();
    }
#endif
    // u = p + 2^(F-1); the rounded result u >> F fits int32 iff the high word of u is in
    // [-2^(F-1), 2^(F-1)). Fast path (one unsigned compare on the high word, no 64-bit
    // range test): high word in [-(2^(F-1)-1), 2^(F-1)-1], where u >> F is in
    // (INT32_MIN, INT32_MAX] and sat32 would return it unchanged. The rest (incl. the
    // few in-range values next to INT32_MIN) takes the saturating path: same results.
    const std::int64_t u = p + (std::int64_t{1} << (F - 1));
    const auto hi = static_cast<std::uint32_t>(static_cast<std::uint64_t>(u) >> 32);
    constexpr std::uint32_t kHalf = std::uint32_t{1} << (F - 1);
    if (hi + (kHalf - 1U) <= 2U * kHalf - 2U) return checked_result(static_cast<Raw>(u >> F));
    return product_saturated(u);
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) { return from_raw(div_raw(a.raw_, b.raw_)); }

  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  // ---- comparisons ------------------------------------------------------------------
  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  static constexpr double kLsb = 1.0 / static_cast<double>(std::int64_t{1} << F);
  static constexpr double kScale = static_cast<double>(std::int64_t{1} << F);

  struct RawTag {};
  constexpr Fixed(RawTag, Raw r) : raw_(r) {}
  static constexpr Fixed from_raw_unchecked(Raw r) { return Fixed(RawTag{}, r); }
  /// The rounded product u >> F outside operator*'s fast path, out of line: operator* is
  /// inlined at every use, its rare saturating path is not.
  __attribute__((noinline, cold)) static constexpr Fixed product_saturated(std::int64_t u) { return from_raw(u >> F); }
  static constexpr Fixed checked_result(Raw r) {
#if FW_FIXED_PROFILE
    if (!__builtin_is_constant_evaluated()) fixed_detail::profile_result(r);
#endif
    return Fixed(RawTag{}, r);
  }
  static constexpr Raw from_double(double v) {
    if (!(v == v)) {
      fixed_detail::note_saturation();
      return 0;
    }
    const double s = v * kScale;
    if (s >= 2147483647.0) {
      fixed_detail::note_saturation();
      return fixed_detail::kRailPos;
    }
    if (s <= -2147483647.0) {
      fixed_detail::note_saturation();
      return fixed_detail::kRailNeg;
    }
    return static_cast<Raw>(s >= 0.0 ? s + 0.5 : s - 0.5);
  }
  template <typename I>
  static constexpr Raw from_int(I v) {
    constexpr std::int64_t lim = std::int64_t{1} << (31 - F);
    if constexpr (std::is_signed_v<I>) {
      if (static_cast<std::int64_t>(v) >= lim || static_cast<std::int64_t>(v) <= -lim) {
        fixed_detail::note_saturation();
        return v > 0 ? fixed_detail::kRailPos : fixed_detail::kRailNeg;
      }
      return static_cast<Raw>(static_cast<std::int64_t>(v) * (std::int64_t{1} << F));
    } else {
      if (static_cast<std::uint64_t>(v) >= static_cast<std::uint64_t>(lim)) {
        fixed_detail::note_saturation();
        return fixed_detail::kRailPos;
      }
      return static_cast<Raw>(static_cast<std::int64_t>(v) * (std::int64_t{1} << F));
    }
  }
  template <int G>
  static constexpr Raw convert(std::int32_t r) {
    if constexpr (G > F) {
      return static_cast<Raw>(fixed_detail::rshift_round(r, G - F));
    } else {
      return fixed_detail::sat32(static_cast<std::int64_t>(r) * (std::int64_t{1} << (F - G)));
    }
  }
  /// round((a << F) / b), saturating; b == 0 gives the rail of a's sign (0/0 gives 0).
  static constexpr std::int64_t div_raw(std::int32_t a, std::int32_t b) {
    if (b == 0) {
      fixed_detail::note_saturation();
      return a > 0 ? fixed_detail::kRailPos : (a < 0 ? fixed_detail::kRailNeg : 0);
    }
    const bool neg = (a < 0) != (b < 0);
    const std::uint32_t ua = a < 0 ? 0U - static_cast<std::uint32_t>(a) : static_cast<std::uint32_t>(a);
    const std::uint32_t ub = b < 0 ? 0U - static_cast<std::uint32_t>(b) : static_cast<std::uint32_t>(b);
    std::uint64_t q = 0;
    if (ua < (std::uint32_t{1} << (31 - F))) {
      // Dividend (ua << F) < 2^31 fits 32 bits: one hardware UDIV on the M3.
      const std::uint32_t n = ua << F;
      q = static_cast<std::uint64_t>((n + (ub >> 1)) / ub);
      // n + ub/2 cannot wrap: n < 2^31, ub/2 < 2^31.
    } else if (ua / ub >= (std::uint32_t{1} << (31 - F))) {
      q = 0xFFFFFFFFULL;  // quotient >= 2^31: saturates below
    } else if (ub >= 0x80000000U) {
      const std::uint64_t n = static_cast<std::uint64_t>(ua) << F;  // (not produced: |b| < 2^31)
      q = (n + (ub >> 1)) / ub;
    } else {
      // (ua << F) / ub by long division in chunks of k = clz(ub) bits, one 32-bit UDIV per
      // chunk (r < ub, so r << k < 2^32): 2 UDIVs for |b| ~ 1 in Q15.16, instead of the
      // library's 64-bit __udivmoddi4. q, r are the floor quotient and remainder; rounding
      // r >= ub - ub/2 equals the old floor((n + ub/2) / ub) (tests/unit/fixed, bit-exact).
      const int k = __builtin_clz(ub);
      std::uint32_t qq = ua / ub;
      std::uint32_t r = ua - qq * ub;
      int bits = F;
      while (bits > 0) {
        const int sh = bits < k ? bits : k;
        r <<= sh;
        const std::uint32_t d = r / ub;
        r -= d * ub;
        qq = (qq << sh) | d;
        bits -= sh;
      }
      q = static_cast<std::uint64_t>(qq) + (r >= ub - (ub >> 1) ? 1U : 0U);
    }
    const auto sq = static_cast<std::int64_t>(q > 0xFFFFFFFFULL ? 0xFFFFFFFFULL : q);
    return neg ? -sq : sq;
  }

  Raw raw_;
};

/// True for fw::Fixed<F> (selects the integer code paths of a core).
template <typename S>
struct is_fixed : std::false_type {};
template <int F>
struct is_fixed<Fixed<F>> : std::true_type {};
template <typename S>
inline constexpr bool kIsFixed = is_fixed<S>::value;

/// Exact multiply-accumulate (a DSP's wide accumulator): the sum of raw products a_i b_i, scale
/// 2^-2F, held in int64 and rounded once, when it is read. Nothing in between rounds or
/// saturates, so a dot product costs one SMLAL per term on the M3 instead of a rounded,
/// range-checked product and a checked add per term, and it is more accurate (one rounding
/// instead of one per operation).
/// The int64 cannot overflow exactly when the caller has proven sum_i |a_i raw| |b_i raw| plus
/// the rounding constant < 2^63; the usual proof is "bounded coefficients times any int32":
/// sum_i |coefficient_i raw| < 2^32. The caller checks that bound where the coefficients are
/// made and uses the saturating operators where it does not hold. add_to() saturates and
/// counts like every Fixed operation.
template <int F>
class FixedAcc {
 public:
  /// acc += a b, exact.
  constexpr void mac(Fixed<F> a, Fixed<F> b) { acc_ += static_cast<std::int64_t>(a.raw()) * b.raw(); }
  /// acc *= 2^K, exact (within the caller's bound).
  template <int K>
  constexpr void scale_up() {
    static_assert(K >= 0 && K < 32, "scale in [0, 32)");
    acc_ *= std::int64_t{1} << K;
  }
  /// x + acc 2^-(F + K), rounded to nearest (ties up, like operator*), saturating.
  template <int K>
  constexpr Fixed<F> add_to(Fixed<F> x) const {
    static_assert(K >= 0 && F + K < 63, "shift in [F, 63)");
    return Fixed<F>::from_raw(static_cast<std::int64_t>(x.raw()) + fixed_detail::rshift_round(acc_, F + K));
  }
 private:
  std::int64_t acc_ = 0;
};

/// a0 b0 + a1 b1 summed exactly and rounded once (FixedAcc). Each product of two int32 is below
/// 2^62 in magnitude, so the int64 sum of two and the rounding constant cannot overflow, whatever
/// the operands: no range analysis is needed. The result saturates and counts like every Fixed
/// operation.
template <int F>
constexpr Fixed<F> exact_sum2(Fixed<F> a0, Fixed<F> b0, Fixed<F> a1, Fixed<F> b1) {
  FixedAcc<F> acc;
  acc.mac(a0, b0);
  acc.mac(a1, b1);
  return acc.template add_to<0>(Fixed<F>(0));
}

// ---- math overloads (found by fw::xxx(S) in the controller templates) ------------------

template <int F>
constexpr Fixed<F> abs(Fixed<F> x) {
  return x.raw() < 0 ? -x : x;
}

/// False exactly when x sits on a saturation rail (the fixed-point analogue of +-Inf).
template <int F>
constexpr bool isfinite(Fixed<F> x) {
  return x.raw() != fixed_detail::kRailPos && x.raw() != fixed_detail::kRailNeg;
}

namespace fixed_detail {
/// round(sqrt(i + 0.5) 2^14), i = 4..15: a seed for sqrt of mh in [i 2^28, (i+1) 2^28).
constexpr std::uint16_t kSqrtSeed[16] = {0, 0, 0, 0, 34756, 38424, 41771, 44869, 47767, 50499,
                                         53090, 55561, 57926, 60199, 62388, 64504};

/// round(sqrt(v)) for 0 < v < 2^62, rounded to nearest (ties cannot occur: v is an integer),
/// in 32-bit operations (UDIV, UMULL) instead of a 64-bit digit-by-digit loop:
///  1. normalise by an even shift: m = v 2^sh in [2^62, 2^64), mh = m >> 32 in [2^30, 2^32);
///  2. y ~ sqrt(mh) in [2^15, 2^16] from a 16-entry seed (6 % error) and two integer Newton
///     steps y = (y + mh / y) / 2 (32-bit UDIV; error 2000 -> 61 -> < 1);
///  3. one Newton step on the full m, Y = (y 2^16 + m / (y 2^16)) / 2, the 48/17-bit quotient
///     as two 32-bit UDIVs (long division in 16-bit digits; error <= 4 + 1);
///  4. Y >> sh/2 and an exact correction against v: the result Y is the unique integer with
///     Y^2 - Y < v <= Y^2 + Y, i.e. (Y - 1/2)^2 < v < (Y + 1/2)^2.
/// The criterion in 4 is the old digit-by-digit routine's rounding (floor root r, rounded up
/// iff v - r^2 > r), so the results are bit-identical to it (tests/unit/fixed: all formats,
/// random and edge raws, against the old routine).
inline std::uint32_t sqrt_round_u64(std::uint64_t v) {
  const int sh = __builtin_clzll(v) & ~1;
  const std::uint64_t m = v << sh;
  const auto mh = static_cast<std::uint32_t>(m >> 32);
  std::uint32_t y = kSqrtSeed[mh >> 28];
  y = (y + mh / y) >> 1;
  y = (y + mh / y) >> 1;  // floor(sqrt(mh)) or one above: [2^15, 2^16]
  const std::uint32_t qh = mh / y;
  const std::uint32_t r = mh - qh * y;  // < y <= 2^16
  const std::uint32_t ql = ((r << 16) | (static_cast<std::uint32_t>(m) >> 16)) / y;
  const std::uint64_t q = (static_cast<std::uint64_t>(qh) << 16) + ql;  // floor(m / (y 2^16))
  const auto big = static_cast<std::uint32_t>(((static_cast<std::uint64_t>(y) << 16) + q) >> 1);  // ~ sqrt(m)
  const int half = sh >> 1;
  // round(big / 2^half) without forming big + 2^(half-1), which can wrap (big is within a few
  // units of 2^32 for mh next to 2^32).
  std::uint32_t res = (big >> half) + ((big >> (half - 1)) & 1U);
  // res is within 2 of the answer (measured: at most 1 step on 36.7 M values); the loops are
  // bounded anyway so that no input can make the step slow.
  for (int i = 0; i < 4 && static_cast<std::uint64_t>(res) * res + res < v; ++i) ++res;
  for (int i = 0; i < 4 && static_cast<std::uint64_t>(res) * res - res >= v; ++i) --res;
  return res;
}
}  // namespace fixed_detail

/// Rounded to nearest: round(sqrt(raw * 2^F)) (error <= 0.5 LSB), by a normalised integer
/// Newton iteration in 32-bit operations (fixed_detail::sqrt_round_u64). x < 0 is a domain
/// error: 0 and the counter.
template <int F>
Fixed<F> sqrt(Fixed<F> x) {
  if (x.raw() <= 0) {
    if (x.raw() < 0) fixed_detail::note_saturation();
    return Fixed<F>::from_raw(0);
  }
  const std::uint64_t v = static_cast<std::uint64_t>(x.raw()) << F;
  return Fixed<F>::from_raw(static_cast<std::int64_t>(fixed_detail::sqrt_round_u64(v)));
}

namespace fixed_detail {
/// exp(x) for raw Q.F input, result as int64 in Q.G (G <= 30), saturating at the int32 rail
/// only when the caller stores it; here it is capped to 2^62 to keep int64 safe.
template <int F>
std::int64_t exp_raw(std::int64_t raw, int out_frac) {
  // y = x log2(e) in Q(F+30); k = floor(y), f = frac(y) in Q30.
  const std::int64_t y = raw * kLog2eHi + ((raw * kLog2eLo) >> kW);
  const std::int64_t k = y >> (F + kW);
  const std::int64_t f = (y >> F) & (kOneW - 1);
  const std::int64_t p = exp2_frac_w(f);  // Q30 in [1, 2)
  const std::int64_t sh = k + out_frac - kW;  // result = p * 2^sh
  if (sh >= 0) {
    if (sh >= 31) return std::int64_t{1} << 62;
    return p << sh;
  }
  if (sh <= -62) return 0;
  return rshift_round(p, static_cast<int>(-sh));
}
}  // namespace fixed_detail

/// exp via 2^k * 2^f, 2^f by a degree-10 series in Q30. Saturates (and counts) above the
/// format's range; underflows to 0 silently (that is the correctly rounded result).
template <int F>
Fixed<F> exp(Fixed<F> x) {
  return Fixed<F>::from_raw(fixed_detail::exp_raw<F>(x.raw(), F));
}

/// Natural log: x = m 2^e with m in [sqrt(1/2), sqrt(2)], log m by the atanh series.
/// x <= 0 is a domain error: -rail and the counter.
template <int F>
Fixed<F> log(Fixed<F> x) {
  using namespace fixed_detail;
  if (x.raw() <= 0) {
    note_saturation();
    return Fixed<F>::from_raw(kRailNeg);
  }
  const auto u = static_cast<std::uint32_t>(x.raw());
  const int b = msb32(u);                 // x = u 2^-F, u in [2^b, 2^(b+1))
  std::int64_t m = static_cast<std::int64_t>(u) << (kW - b);  // Q30 in [1, 2)
  std::int64_t e = b - F;
  if (m > 2 * kSqrtHalfW) {  // > sqrt(2): halve
    m = (m + 1) >> 1;
    ++e;
  }
  const std::int64_t l = e * kLn2W + log_mant_w(m);  // Q30
  return Fixed<F>::from_raw(rshift_round(l, kW - F));
}

/// sin / cos: the argument is turned into turns in Q32 (a binary angle, exact mod 2 pi up to
/// the 2^-32-relative error of 1/(2 pi)), the quadrant taken from the top two bits, and a
/// Taylor series on [0, pi/2] evaluated in Q30.
namespace fixed_detail {
// 32-bit kernel of sin/cos (the hot path of the arm kinematics): on the octant [0, pi/4]
// every quantity is below 1, so Horner runs in Q31 on int32 with one SMULL per step
// (truncating products, error < 1e-9 over the 7/8 terms).
constexpr std::int32_t q31(double v) {
  return v >= 1.0 ? 2147483647 : static_cast<std::int32_t>(v * 2147483648.0 + (v >= 0 ? 0.5 : -0.5));
}
inline std::int32_t mul31(std::int32_t a, std::int32_t b) {
  return static_cast<std::int32_t>((static_cast<std::int64_t>(a) * b) >> 31);
}
constexpr std::int32_t kSin31[6] = {q31(1.0 / kFact[1]), q31(-1.0 / kFact[3]), q31(1.0 / kFact[5]),
                                    q31(-1.0 / kFact[7]), q31(1.0 / kFact[9]), q31(-1.0 / kFact[11])};
constexpr std::int32_t kCos31[7] = {q31(1.0),            q31(-1.0 / kFact[2]), q31(1.0 / kFact[4]),
                                    q31(-1.0 / kFact[6]), q31(1.0 / kFact[8]), q31(-1.0 / kFact[10]),
                                    q31(1.0 / kFact[12])};
template <std::size_t N>
inline std::int32_t horner31(const std::int32_t (&c)[N], std::int32_t z) {
  std::int32_t p = c[N - 1];
#pragma GCC unroll 16
  for (std::size_t i = 1; i < N; ++i) p = c[N - 1 - i] + mul31(z, p);
  return p;
}
/// t in [0, pi/4] as Q31 -> sin t, cos t in Q31.
inline std::int32_t sin_oct31(std::int32_t t) { return mul31(t, horner31(kSin31, mul31(t, t))); }
inline std::int32_t cos_oct31(std::int32_t t) { return horner31(kCos31, mul31(t, t)); }
/// pi/2 in Q30 (fits int32): t31 = f30 * (pi/2) for a Q30 fraction f30 <= 1/2 of a quarter turn.
constexpr std::int64_t kHalfPiQ30 = 1686629713;

/// x (raw Q.F radians) -> turns in Q32 (a binary angle: exact modulo one turn).
template <int F>
inline std::uint32_t turns_q32(std::int32_t raw) {
  const std::int64_t t = static_cast<std::int64_t>(raw) * static_cast<std::int64_t>(static_cast<std::int32_t>(kInv2PiQ32));
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(t >> F) & 0xFFFFFFFFULL);
}

/// sin of a binary angle a (Q32 turns), result in Q.F.
template <int F>
std::int64_t sin_turns_raw(std::uint32_t a) {
  const std::uint32_t quad = a >> 30;
  std::uint32_t f = a & 0x3FFFFFFFU;  // Q30 fraction of the quadrant
  // Within the quadrant: sin(q*pi/2 + th) for th = f*pi/2; second octant via pi/2 - th.
  const bool upper = f > 0x20000000U;
  if (upper) f = 0x40000000U - f;
  const auto th = static_cast<std::int32_t>((static_cast<std::int64_t>(f) * kHalfPiQ30) >> 29);  // Q31, <= pi/4
  // quadrant 0: sin th, 1: cos th, 2: -sin th, 3: -cos th; the upper octant swaps sin/cos.
  const bool use_cos = ((quad & 1U) != 0U) != upper;
  std::int32_t s = use_cos ? cos_oct31(th) : sin_oct31(th);
  if (quad >= 2U) s = -s;
  return rshift_round(s, 31 - F);
}

template <int F>
std::int64_t sincos_raw(std::int32_t raw, bool want_cos) {
  std::uint32_t a = turns_q32<F>(raw);
  if (want_cos) a += 0x40000000U;  // cos x = sin(x + pi/2)
  return sin_turns_raw<F>(a);
}
}  // namespace fixed_detail

template <int F>
Fixed<F> sin(Fixed<F> x) {
  return Fixed<F>::from_raw(fixed_detail::sincos_raw<F>(x.raw(), false));
}
template <int F>
Fixed<F> cos(Fixed<F> x) {
  return Fixed<F>::from_raw(fixed_detail::sincos_raw<F>(x.raw(), true));
}

/// sin and cos of the same argument with one argument reduction; bit-identical to
/// fw::sin(x) and fw::cos(x) (same binary angle, same kernel).
template <int F>
void sincos(Fixed<F> x, Fixed<F>& s, Fixed<F>& c) {
  const std::uint32_t a = fixed_detail::turns_q32<F>(x.raw());
  s = Fixed<F>::from_raw(fixed_detail::sin_turns_raw<F>(a));
  c = Fixed<F>::from_raw(fixed_detail::sin_turns_raw<F>(a + 0x40000000U));
}

/// sin and cos of a binary angle `turns` (2^-32 turn per LSB; the kernel of fw::sincos): for
/// a phase reduced exactly in integer arithmetic, e.g. a k dt of a periodic reference.
template <int F>
void sincos_turns(std::uint32_t turns, Fixed<F>& s, Fixed<F>& c) {
  s = Fixed<F>::from_raw(fixed_detail::sin_turns_raw<F>(turns));
  c = Fixed<F>::from_raw(fixed_detail::sin_turns_raw<F>(turns + 0x40000000U));
}

/// atan2 with the same conventions as std::atan2 (result in [-pi, pi], atan2(0, 0) = 0).
template <int F>
Fixed<F> atan2(Fixed<F> y, Fixed<F> x) {
  using namespace fixed_detail;
  const std::int64_t ax = x.raw() < 0 ? -static_cast<std::int64_t>(x.raw()) : x.raw();
  const std::int64_t ay = y.raw() < 0 ? -static_cast<std::int64_t>(y.raw()) : y.raw();
  if (ax == 0 && ay == 0) return Fixed<F>::from_raw(0);
  std::int64_t a = 0;
  if (ay <= ax) {
    a = atan_unit_w((ay << kW) / ax);
  } else {
    a = kHalfPiW - atan_unit_w((ax << kW) / ay);
  }
  if (x.raw() < 0) a = kPiW - a;
  if (y.raw() < 0) a = -a;
  return Fixed<F>::from_raw(rshift_round(a, kW - F));
}

/// tanh(x) = sign(x) (1 - e) / (1 + e), e = exp(-2|x|) in Q30; |x| >= 16 gives +-1 exactly
/// rounded for every F <= 30 (1 - tanh(16) < 3e-14).
template <int F>
Fixed<F> tanh(Fixed<F> x) {
  using namespace fixed_detail;
  const std::int64_t ax = x.raw() < 0 ? -static_cast<std::int64_t>(x.raw()) : x.raw();
  std::int64_t r = kOneW;
  if (ax < (std::int64_t{16} << F)) {
    const std::int64_t e = exp_raw<F>(-2 * ax, kW);
    r = ((kOneW - e) << kW) / (kOneW + e);
  }
  if (x.raw() < 0) r = -r;
  return Fixed<F>::from_raw(rshift_round(r, kW - F));
}

/// Common formats. Q15.16: states, angles, gains up to 3e4. Q11.20 / Q7.24: small
/// quantities needing resolution. Q23.8: large products (torques x gains).
using Q15_16 = Fixed<16>;
using Q11_20 = Fixed<20>;
using Q7_24 = Fixed<24>;
using Q23_8 = Fixed<8>;

}  // namespace fw

#include "fw/core/fixed_formats.hpp"

namespace std {
template <int F>
class numeric_limits<fw::Fixed<F>> {
 public:
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = true;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = false;
  static constexpr bool has_signaling_NaN = false;
  static constexpr int radix = 2;
  static constexpr int digits = 31;
  static constexpr int digits10 = 9;
  static constexpr int min_exponent = 0;
  static constexpr int max_exponent = 0;
  static constexpr fw::Fixed<F> min() { return fw::Fixed<F>::epsilon(); }
  static constexpr fw::Fixed<F> max() { return fw::Fixed<F>::max(); }
  static constexpr fw::Fixed<F> lowest() { return fw::Fixed<F>::lowest(); }
  static constexpr fw::Fixed<F> epsilon() { return fw::Fixed<F>::epsilon(); }
  static constexpr fw::Fixed<F> round_error() { return fw::Fixed<F>(0.5); }
  static constexpr fw::Fixed<F> infinity() { return fw::Fixed<F>::rail(); }
  static constexpr fw::Fixed<F> quiet_NaN() { return fw::Fixed<F>::rail(); }
  static constexpr fw::Fixed<F> denorm_min() { return fw::Fixed<F>::epsilon(); }
};
}  // namespace std
