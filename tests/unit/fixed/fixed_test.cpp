// fw::Fixed<F> (firmware/core/include/fw/core/fixed.hpp): conversions, arithmetic against
// double, saturation and the sticky counter, math accuracy over each function's used range,
// Eigen fixed-size algebra. Dual test: GoogleTest on host, the same source on mps2-an385
// (Cortex-M3, soft float) under QEMU.
//
// Fixed values are always compared through to_double(): the target framework's
// EXPECT_NEAR only understands arithmetic types.
#include <cmath>
#include <cstdint>

#include "fixed_report.hpp"
#include <Eigen/Geometry>

#include "fw/core/eigen.hpp"
#include "fw/core/fixed.hpp"
#include "fw/core/lsb.hpp"
#include "fw/core/saturation.hpp"
#include "fwtest/fwtest.hpp"

namespace {

using Q16 = fw::Fixed<16>;
using Q24 = fw::Fixed<24>;
using Q8 = fw::Fixed<8>;

/// Deterministic uniform numbers in [lo, hi] (LCG, no <random> on the target).
struct Lcg {
  std::uint32_t s = 12345U;
  double next(double lo, double hi) {
    s = s * 1664525U + 1013904223U;
    return lo + (hi - lo) * (static_cast<double>(s >> 8) / 16777216.0);
  }
};

/// Tracks max abs error and max rel error (rel only where |ref| >= rel_floor).
struct ErrStat {
  double max_abs = 0.0;
  double max_rel = 0.0;
  double rel_floor = 1e-3;
  void add(double got, double ref) {
    const double e = std::fabs(got - ref);
    if (e > max_abs) max_abs = e;
    if (std::fabs(ref) >= rel_floor && e / std::fabs(ref) > max_rel) max_rel = e / std::fabs(ref);
  }
};

template <typename Q>
const char* qname() {
  if (Q::kFrac == 16) return "Q15.16";
  if (Q::kFrac == 24) return "Q7.24";
  if (Q::kFrac == 8) return "Q23.8";
  return "Q?";
}

// Compile-time conversions: S(0.25) is a constant expression (no runtime double code).
static_assert(Q16(0.25).raw() == (1 << 14), "S(0.25) folds at compile time");
static_assert(Q16(-1.5).raw() == -(3 << 15), "negative constants");
static_assert(Q16(1).raw() == (1 << 16), "integer constructor");
static_assert(Q24(0.1).raw() == 1677722, "rounding to nearest: 0.1 * 2^24 = 1677721.6");
static_assert((Q16(1.5) * Q16(2.0)).raw() == (3 << 16), "constexpr multiply");
static_assert(std::is_trivially_copyable_v<Q16> && std::is_trivially_default_constructible_v<Q16>,
              "State structs of Fixed stay trivially copyable");
static_assert(sizeof(Q16) == 4, "int32 storage");

}  // namespace

TEST(Fixed, ConversionRoundTripAndRounding) {
  Lcg g;
  for (int i = 0; i < 2000; ++i) {
    const double v = g.next(-30000.0, 30000.0);
    const Q16 q(v);
    EXPECT_LE(std::fabs(q.to_double() - v), 0.5 * Q16::lsb());
  }
  EXPECT_EQ(Q16(0.5 * Q16::lsb() * 0.999).raw(), 0);
  EXPECT_EQ(Q16(0.5 * Q16::lsb() * 1.001).raw(), 1);
  EXPECT_EQ(Q16(-0.5 * Q16::lsb() * 1.001).raw(), -1);
  EXPECT_EQ(static_cast<double>(Q16(3.25)), 3.25);
  EXPECT_EQ(static_cast<double>(fw::Fixed<20>(Q16(3.25))), 3.25);  // format change, exact
  EXPECT_EQ(Q8(Q16::from_raw(0x180)).raw(), 2);  // 1.5 LSB of Q8 rounds to nearest (2)
}

TEST(Fixed, ConversionSaturatesAndCounts) {
  fw::fixed_reset_saturation_count();
  volatile double big = 1e6;  // runtime value: a constexpr one would be a compile error
  const Q16 q(static_cast<double>(big));
  EXPECT_EQ(q.raw(), 2147483647);
  EXPECT_FALSE(fw::isfinite(q));
  EXPECT_EQ(fw::fixed_saturation_count(), 1U);
  volatile double nan = std::nan("");
  EXPECT_EQ(Q16(static_cast<double>(nan)).raw(), 0);
  EXPECT_EQ(fw::fixed_saturation_count(), 2U);
  volatile int bigi = 40000;
  EXPECT_EQ(Q16(static_cast<int>(bigi)).raw(), 2147483647);
  EXPECT_EQ(Q16(-static_cast<int>(bigi)).raw(), -2147483647);
  EXPECT_EQ(fw::fixed_saturation_count(), 4U);
  EXPECT_TRUE(fw::isfinite(Q16(32767.0)));
}

TEST(Fixed, ArithmeticMatchesDoubleWithinHalfLsb) {
  Lcg g;
  fw::fixed_reset_saturation_count();
  double max_add = 0.0, max_mul = 0.0, max_div = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const Q16 a(g.next(-150.0, 150.0));
    const Q16 b(g.next(-150.0, 150.0));
    const double da = a.to_double(), db = b.to_double();
    max_add = std::fmax(max_add, std::fabs((a + b).to_double() - (da + db)));
    max_add = std::fmax(max_add, std::fabs((a - b).to_double() - (da - db)));
    max_mul = std::fmax(max_mul, std::fabs((a * b).to_double() - da * db));
    if (std::fabs(db) > 1e-2) max_div = std::fmax(max_div, std::fabs((a / b).to_double() - da / db));
  }
  EXPECT_EQ(max_add, 0.0);  // exact
  EXPECT_LE(max_mul, 0.5 * Q16::lsb());
  EXPECT_LE(max_div, 0.5 * Q16::lsb() + 1e-12);
  EXPECT_EQ(fw::fixed_saturation_count(), 0U);
  // Both division paths (32-bit UDIV and 64-bit) agree with double.
  EXPECT_NEAR((Q16(0.75) / Q16(0.125)).to_double(), 6.0, 0.0);
  EXPECT_NEAR((Q16(20000.0) / Q16(3.0)).to_double(), 20000.0 / 3.0, 0.5 * Q16::lsb());
  EXPECT_NEAR((Q16(-1.0) / Q16(3.0)).to_double(), -1.0 / 3.0, 0.5 * Q16::lsb());
  // Unary minus and compound assignment.
  Q16 c(2.5);
  c *= Q16(-2.0);
  c += Q16(1.0);
  c /= Q16(2.0);
  EXPECT_EQ(c.to_double(), -2.0);
  EXPECT_EQ((-c).to_double(), 2.0);
  EXPECT_TRUE(Q16(1.0) < Q16(1.5) && Q16(-2.0) <= Q16(-2.0) && Q16(3.0) > Q16(-3.0));
  EXPECT_TRUE(Q16(1.0) != Q16(1.5) && Q16(0.25) == Q16(0.25) && Q16(0.0) >= Q16(-0.0));
}

TEST(Fixed, SaturationInsteadOfWrap) {
  fw::fixed_reset_saturation_count();
  const Q16 big(30000.0);
  const Q16 s = big + big;
  EXPECT_EQ(s.raw(), 2147483647);  // would wrap negative in int32
  EXPECT_FALSE(fw::isfinite(s));
  EXPECT_EQ((-big - big).raw(), -2147483647);
  EXPECT_EQ((big * Q16(-2.0)).raw(), -2147483647);
  EXPECT_EQ((big / Q16(0.5)).raw(), 2147483647);
  EXPECT_EQ(fw::fixed_saturation_count(), 4U);
  EXPECT_EQ((Q16(1.0) / Q16(0.0)).raw(), 2147483647);
  EXPECT_EQ((Q16(-1.0) / Q16(0.0)).raw(), -2147483647);
  EXPECT_EQ((Q16(0.0) / Q16(0.0)).raw(), 0);
  EXPECT_EQ(fw::fixed_saturation_count(), 7U);
  EXPECT_EQ(fw::sqrt(Q16(-1.0)).raw(), 0);
  EXPECT_EQ(fw::log(Q16(0.0)).raw(), -2147483647);
  EXPECT_EQ(fw::exp(Q16(11.0)).raw(), 2147483647);  // e^11 > 32768
  EXPECT_EQ(fw::fixed_saturation_count(), 10U);
  // The rail is the largest magnitude: unary minus of it is exact, abs too.
  EXPECT_EQ((-s).raw(), -2147483647);
  EXPECT_EQ(fw::abs(-s).raw(), 2147483647);
  // Values just inside the range stay finite and exact.
  EXPECT_TRUE(fw::isfinite(Q16(16383.5) + Q16(16383.5)));
  EXPECT_EQ((Q16(16383.5) + Q16(16383.5)).to_double(), 32767.0);
  // fw::saturate maps a rail (an overflow) to the actuator limit, as it does +-Inf.
  EXPECT_EQ(fw::saturate(s, Q16(-10.0), Q16(10.0)).to_double(), 10.0);
  EXPECT_EQ(fw::saturate(-s, Q16(-10.0), Q16(10.0)).to_double(), -10.0);
}

namespace {

template <typename Q, typename FnQ, typename FnD>
ErrStat sweep(const char* name, double lo, double hi, int n, FnQ fq, FnD fd) {
  ErrStat st;
  st.rel_floor = 1000.0 * Q::lsb();
  for (int i = 0; i <= n; ++i) {
    const Q x(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n));
    st.add(fq(x).to_double(), fd(x.to_double()));
  }
  fixedtest::report(qname<Q>(), name, lo, hi, st.max_abs, st.max_rel, Q::lsb());
  return st;
}

template <typename Q>
void check_math(double trig_range, double exp_lo, double log_hi, double lsb_tol) {
  const double l = Q::lsb();
  fw::fixed_reset_saturation_count();
  auto e = sweep<Q>("sqrt", 0.0, log_hi, 3000, [](Q x) { return fw::sqrt(x); },
                    [](double x) { return std::sqrt(x); });
  EXPECT_LE(e.max_abs, 0.5 * l + 1e-12);
  e = sweep<Q>("sin", -trig_range, trig_range, 3000, [](Q x) { return fw::sin(x); },
               [](double x) { return std::sin(x); });
  EXPECT_LE(e.max_abs, lsb_tol * l + 1e-9 * trig_range);
  e = sweep<Q>("cos", -trig_range, trig_range, 3000, [](Q x) { return fw::cos(x); },
               [](double x) { return std::cos(x); });
  EXPECT_LE(e.max_abs, lsb_tol * l + 1e-9 * trig_range);
  // exp up to the top of the format (ln of the largest value): relative accuracy matters.
  const double exp_hi = std::log(Q::max().to_double()) - 1e-3;
  e = sweep<Q>("exp", exp_lo, exp_hi, 3000, [](Q x) { return fw::exp(x); },
               [](double x) { return std::exp(x); });
  {
    // exp: |err| <= lsb_tol LSB + 4e-9 |exp(x)| at every point.
    bool ok = true;
    for (int i = 0; i <= 3000; ++i) {
      const Q x(exp_lo + (exp_hi - exp_lo) * i / 3000.0);
      const double ref = std::exp(x.to_double());
      if (std::fabs(fw::exp(x).to_double() - ref) > lsb_tol * l + 4e-9 * ref) ok = false;
    }
    EXPECT_TRUE(ok);
  }
  e = sweep<Q>("log", l, log_hi, 3000, [](Q x) { return fw::log(x); },
               [](double x) { return std::log(x); });
  EXPECT_LE(e.max_abs, lsb_tol * l);
  // log near the bottom of the range: every power of two down to 1 LSB.
  for (int k = 0; k < Q::kFrac; ++k) {
    const Q x = Q::from_raw(std::int64_t{1} << k);
    EXPECT_NEAR(fw::log(x).to_double(), std::log(x.to_double()), lsb_tol * l);
  }
  e = sweep<Q>("tanh", -20.0 < -Q::max().to_double() ? -Q::max().to_double() : -20.0,
               20.0 > Q::max().to_double() ? Q::max().to_double() : 20.0, 3000,
               [](Q x) { return fw::tanh(x); }, [](double x) { return std::tanh(x); });
  EXPECT_LE(e.max_abs, lsb_tol * l);
  {
    // atan2 over a polar grid of radii 1e-2 .. 100 (clamped to the format), all quadrants.
    ErrStat st;
    st.rel_floor = 1000.0 * l;
    const double rmax = Q::max().to_double() * 0.5 < 100.0 ? Q::max().to_double() * 0.5 : 100.0;
    for (int i = 0; i < 720; ++i) {
      const double ang = -3.14159 + 6.28318 * i / 720.0;
      for (double r : {1e-2, 0.3, 1.0, 7.0, rmax}) {
        const Q y(r * std::sin(ang)), x(r * std::cos(ang));
        st.add(fw::atan2(y, x).to_double(), std::atan2(y.to_double(), x.to_double()));
      }
    }
    fixedtest::report(qname<Q>(), "atan2", -3.14159, 3.14159, st.max_abs, st.max_rel, l);
    EXPECT_LE(st.max_abs, lsb_tol * l + 2e-9);
    EXPECT_EQ(fw::atan2(Q(0.0), Q(0.0)).raw(), 0);
    EXPECT_NEAR(fw::atan2(Q(0.0), Q(-1.0)).to_double(), 3.14159265358979, 0.5 * l + 1e-9);
    EXPECT_NEAR(fw::atan2(Q(-1.0), Q(0.0)).to_double(), -1.5707963267949, 0.5 * l + 1e-9);
  }
  EXPECT_EQ(fw::fixed_saturation_count(), 0U);
}

}  // namespace

// Used ranges: angles (robot joints, UUV attitude) within +-4 pi, exp of the VFC's
// -mu|f| and the NF's log-domain terms, sqrt/log over the whole positive format.
TEST(FixedMath, AccuracyQ15_16) { check_math<Q16>(100.0, -12.0, 32767.0, 1.0); }
TEST(FixedMath, AccuracyQ7_24) { check_math<Q24>(12.6, -12.0, 127.0, 2.0); }
TEST(FixedMath, AccuracyQ23_8) { check_math<Q8>(1000.0, -6.0, 8.0e6, 1.0); }

TEST(FixedMath, TrigIdentitiesAndLargeArguments) {
  // sin^2 + cos^2 = 1 within a few LSB; large arguments (1000 rad) stay accurate thanks to
  // the binary-angle reduction (error grows as |x| * 2^-32 relative).
  double worst = 0.0;
  for (int i = -500; i <= 500; ++i) {
    const Q16 x(static_cast<double>(i) * 2.0);
    const Q16 s = fw::sin(x), c = fw::cos(x);
    worst = std::fmax(worst, std::fabs((s * s + c * c).to_double() - 1.0));
    EXPECT_NEAR(s.to_double(), std::sin(x.to_double()), 1.0 * Q16::lsb() + 1e-9 * 1000.0);
  }
  EXPECT_LE(worst, 4.0 * Q16::lsb());
}

// fw::sincos (one argument reduction, used by the arm kinematics' ArmTrig) returns exactly
// fw::sin and fw::cos, for every format and over many turns, incl. the octant boundaries.
template <typename Q>
int sincos_mismatches(double range, int n) {
  int bad = 0;
  for (int i = -n; i <= n; ++i) {
    const Q x(range * static_cast<double>(i) / static_cast<double>(n));
    for (int d = -1; d <= 1; ++d) {
      const Q xi = Q::from_raw(static_cast<std::int64_t>(x.raw()) + d);
      Q s, c;
      fw::sincos(xi, s, c);
      bad += (s.raw() == fw::sin(xi).raw() && c.raw() == fw::cos(xi).raw()) ? 0 : 1;
    }
  }
  return bad;
}
TEST(FixedMath, SincosEqualsSinAndCos) {
  EXPECT_EQ(sincos_mismatches<Q16>(100.0, 1500), 0);
  EXPECT_EQ(sincos_mismatches<Q24>(12.6, 1500), 0);
  EXPECT_EQ(sincos_mismatches<Q8>(1000.0, 1500), 0);
  // the raw comparison can fail: an argument 4 LSB off is seen at most points
  int differ = 0;
  for (int i = 1; i <= 100; ++i) {
    const Q16 x(0.05 * i);
    Q16 s, c;
    fw::sincos(Q16::from_raw(x.raw() + 4), s, c);
    differ += (s.raw() != fw::sin(x).raw() || c.raw() != fw::cos(x).raw()) ? 1 : 0;
  }
  EXPECT_GT(differ, 90);
}

// The 32-bit sqrt and division (docs/fixed/perf.md) against the routines they replaced,
// kept here verbatim as references: the 64-bit digit-by-digit square root and the 64-bit
// division round((a << F) / b). Bit-identical results (and saturations) are required.
namespace {
/// 32-bit integer generator (xorshift32; deterministic, no <random> on the target).
struct RawGen {
  std::uint32_t s;
  explicit RawGen(std::uint32_t seed) : s(seed) {}
  std::uint32_t next() {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  }
};
namespace ref64 {
std::uint32_t sqrt_digit_by_digit(std::uint64_t v) {
  std::uint64_t rem = v, res = 0;
  std::uint64_t bit = std::uint64_t{1} << ((63 - __builtin_clzll(v)) & ~1);
  while (bit != 0) {
    if (rem >= res + bit) {
      rem -= res + bit;
      res = (res >> 1) + bit;
    } else {
      res >>= 1;
    }
    bit >>= 2;
  }
  if (rem > res) ++res;
  return static_cast<std::uint32_t>(res);
}
template <int F>
std::int32_t div(std::int32_t a, std::int32_t b) {
  if (b == 0) return a > 0 ? 2147483647 : (a < 0 ? -2147483647 : 0);
  const bool neg = (a < 0) != (b < 0);
  const std::uint32_t ua = a < 0 ? 0U - static_cast<std::uint32_t>(a) : static_cast<std::uint32_t>(a);
  const std::uint32_t ub = b < 0 ? 0U - static_cast<std::uint32_t>(b) : static_cast<std::uint32_t>(b);
  const std::uint64_t q = ((static_cast<std::uint64_t>(ua) << F) + (ub >> 1)) / ub;
  const std::int64_t m = static_cast<std::int64_t>(q > 0x7FFFFFFFULL ? 0x7FFFFFFFULL : q);
  return static_cast<std::int32_t>(neg ? -m : m);
}
/// 2^-bits .. 1 of the int32 range, both signs, never INT32_MIN.
std::int32_t random_raw(RawGen& g) {
  const int bits = static_cast<int>(g.next() % 31U) + 1;
  auto v = static_cast<std::int32_t>(g.next() >> (32 - bits));
  return (g.next() & 1U) != 0U ? -v : v;
}
}  // namespace ref64

template <typename Q>
int sqrt_mismatches(RawGen& g, int n) {
  int bad = 0;
  auto one = [&](std::int32_t raw) {
    if (raw <= 0) return;
    const std::uint64_t v = static_cast<std::uint64_t>(raw) << Q::kFrac;
    bad += fw::sqrt(Q::from_raw(raw)).raw() == static_cast<std::int32_t>(ref64::sqrt_digit_by_digit(v)) ? 0 : 1;
  };
  for (int i = 0; i < n; ++i) one(ref64::random_raw(g));
  for (int b = 0; b < 31; ++b) {
    for (int d = -2; d <= 2; ++d) one(static_cast<std::int32_t>((std::int64_t{1} << b) + d));
  }
  // around the rounding boundaries y^2 + y (x = raw 2^F is a multiple of 2^F: probe raws near them)
  for (std::int64_t y = 1; y < 46340; y = y * 5 / 4 + 1) {
    for (int d = -1; d <= 1; ++d) one(static_cast<std::int32_t>(y * y + y + d));
  }
  one(2147483647);
  return bad;
}
template <typename Q>
int div_mismatches(RawGen& g, int n) {
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const std::int32_t a = ref64::random_raw(g), b = ref64::random_raw(g);
    if (b == 0) continue;  // x / 0: SaturationInsteadOfWrap
    const std::uint32_t before = fw::fixed_saturation_count();
    const std::int32_t got = (Q::from_raw(a) / Q::from_raw(b)).raw();
    const std::int32_t want = ref64::div<Q::kFrac>(a, b);
    const bool saturated = want == 2147483647 || want == -2147483647;
    bad += (got == want && (fw::fixed_saturation_count() != before) == saturated) ? 0 : 1;
  }
  return bad;
}
}  // namespace
TEST(FixedMath, SqrtAndDivisionBitIdenticalTo64BitReference) {
  RawGen g(11);
  EXPECT_EQ(sqrt_mismatches<Q16>(g, 4000), 0);
  EXPECT_EQ(sqrt_mismatches<Q24>(g, 4000), 0);
  EXPECT_EQ(sqrt_mismatches<Q8>(g, 4000), 0);
  EXPECT_EQ(sqrt_mismatches<fw::Fixed<30>>(g, 4000), 0);
  EXPECT_EQ(div_mismatches<Q16>(g, 4000), 0);
  EXPECT_EQ(div_mismatches<Q24>(g, 4000), 0);
  EXPECT_EQ(div_mismatches<Q8>(g, 4000), 0);
  EXPECT_EQ(div_mismatches<fw::Fixed<30>>(g, 4000), 0);
  EXPECT_EQ(div_mismatches<fw::Fixed<1>>(g, 4000), 0);
  // the comparisons can fail: the reference rounds, truncation would differ
  int differ = 0;
  for (int i = 1; i <= 100; ++i) {
    const std::int32_t a = 1000003 * i, b = 7919 * i + 13;
    const auto trunc = static_cast<std::int32_t>((static_cast<std::int64_t>(a) << 8) / b);
    differ += trunc != ref64::div<8>(a, b) ? 1 : 0;
  }
  EXPECT_GT(differ, 10);
}

TEST(FixedMath, PowIntThroughGenericMultiply) {
  // fw::pow_int (scalar.hpp) works unchanged: repeated squaring with Fixed's operator*.
  const Q24 x(0.9);
  double ref = 1.0;
  for (unsigned n = 0; n <= 14; ++n) {
    EXPECT_NEAR(fw::pow_int(x, n).to_double(), ref, 8.0 * Q24::lsb());
    ref *= x.to_double();
  }
  EXPECT_NEAR(fw::pow_int(Q16(2.0), 14).to_double(), 16384.0, 0.0);
  fw::fixed_reset_saturation_count();
  EXPECT_FALSE(fw::isfinite(fw::pow_int(Q16(2.0), 15)));  // 32768 saturates
  EXPECT_GE(fw::fixed_saturation_count(), 1U);
}

TEST(FixedEigen, FixedSizeAlgebraMatchesDouble) {
  using M3 = Eigen::Matrix<Q16, 3, 3>;
  using V3 = Eigen::Matrix<Q16, 3, 1>;
  Lcg g;
  M3 a;
  V3 v, w;
  Eigen::Matrix3d ad;
  Eigen::Vector3d vd, wd;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      a(i, j) = Q16(g.next(-3.0, 3.0));
      ad(i, j) = a(i, j).to_double();
    }
    v(i) = Q16(g.next(-2.0, 2.0));
    w(i) = Q16(g.next(-2.0, 2.0));
    vd(i) = v(i).to_double();
    wd(i) = w(i).to_double();
  }
#ifndef FWTEST_TARGET
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  const M3 ab = a * a.transpose();
  const V3 av = a * v + w;
  const Q16 dot = v.dot(w);
  const Q16 sq = v.squaredNorm();
  const Q16 nrm = v.norm();
  const Q16 sum = a.sum();
  const V3 cr = v.cross(w);
  const M3 z = M3::Zero() + M3::Identity();
  const Eigen::Matrix<Q16, 1, 3> vt = v.transpose() * a;
  const Q16 maxabs = a.cwiseAbs().maxCoeff();
  const bool fin = fw::all_finite(a);
#ifndef FWTEST_TARGET
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  const Eigen::Matrix3d abd = ad * ad.transpose();
  const Eigen::Vector3d avd = ad * vd + wd;
  const Eigen::RowVector3d vtd = vd.transpose() * ad;
  const Eigen::Vector3d crd = vd.cross(wd);
  const double tol = 3.0 * 0.5 * Q16::lsb();  // one rounding per product term
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(ab(i, j).to_double(), abd(i, j), tol);
      EXPECT_EQ(z(i, j).to_double(), i == j ? 1.0 : 0.0);
    }
    EXPECT_NEAR(av(i).to_double(), avd(i), tol);
    EXPECT_NEAR(vt(i).to_double(), vtd(i), tol);
    EXPECT_NEAR(cr(i).to_double(), crd(i), 2.0 * 0.5 * Q16::lsb());
  }
  EXPECT_NEAR(dot.to_double(), vd.dot(wd), tol);
  EXPECT_NEAR(sq.to_double(), vd.squaredNorm(), tol);
  EXPECT_NEAR(nrm.to_double(), vd.norm(), 2.0 * Q16::lsb());
  EXPECT_NEAR(sum.to_double(), ad.sum(), 0.0);
  EXPECT_NEAR(maxabs.to_double(), ad.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(fin);
  M3 bad = a;
  bad(1, 2) = Q16(30000.0) * Q16(2.0);
  // Eigen's allFinite() is (x - x) == (x - x), which a rail passes (rail - rail = 0): the
  // firmware's check is fw::all_finite, which calls fw::isfinite per coefficient.
  EXPECT_FALSE(fw::all_finite(bad));
  fw::Mat2<Q16> m2, inv;
  m2 << Q16(2.0), Q16(1.0), Q16(1.0), Q16(3.0);
  ASSERT_TRUE(fw::inverse2(m2, inv, Q16(1e-3)));
  EXPECT_NEAR(inv(0, 0).to_double(), 0.6, Q16::lsb());
  EXPECT_NEAR(inv(0, 1).to_double(), -0.2, Q16::lsb());
}

TEST(FixedEigen, BiggerFixedSizeProductStaysCoefficientBased) {
  // 16x16: the size where a double product would route through GEMM without the threshold.
  using M16 = Eigen::Matrix<Q16, 16, 16>;
  M16 a = M16::Identity() * Q16(0.5);
  a(3, 7) = Q16(0.25);
#ifndef FWTEST_TARGET
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  const M16 b = a * a;
  const Eigen::Matrix<Q16, 16, 1> v = b * Eigen::Matrix<Q16, 16, 1>::Ones();
#ifndef FWTEST_TARGET
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  EXPECT_EQ(b(0, 0).to_double(), 0.25);
  EXPECT_EQ(b(3, 7).to_double(), 0.25);  // 0.5*0.25 + 0.25*0.5
  EXPECT_EQ(v(3).to_double(), 0.5);
}

// Protocol-unit conversions (fw/core/lsb.hpp): the float/double path is the nodes' former
// expression; the fixed path must not saturate on large LSB counts nor lose tiny LSBs.
TEST(FixedLsb, FromAndToProtocolUnits) {
  fw::fixed_reset_saturation_count();
  // 1.7 m in 10 um LSB = 170000 counts: S(170000) alone would saturate Q15.16.
  EXPECT_NEAR(fw::from_lsb<Q16>(170000, 1e-5).to_double(), 1.7, 0.5 * Q16::lsb());
  EXPECT_NEAR(fw::from_lsb<Q16>(-170000, 1e-5).to_double(), -1.7, 0.5 * Q16::lsb());
  // Quaternion Q1.30 LSB: 2^-30 is 0 in Q15.16, the product is not.
  EXPECT_NEAR(fw::from_lsb<Q16>(1018551494, 1.0 / 1073741824.0).to_double(), 0.9486, 0.5 * Q16::lsb() + 1e-9);
  // urad, encoder counts.
  EXPECT_NEAR(fw::from_lsb<Q24>(100000, 1e-6).to_double(), 0.1, 0.5 * Q24::lsb());
  EXPECT_NEAR(fw::from_lsb<Q16>(1000, 2.0 * 3.14159265358979 / 4096.0).to_double(), 1000.0 * 2.0 * 3.14159265358979 / 4096.0,
              0.5 * Q16::lsb());
  // To units: 38.5 N m in mN m = 38500 (> Q15.16 range as an intermediate), 999.99 N m in cN m.
  EXPECT_EQ(fw::to_lsb(Q16(38.5), 1e-3), 38500);
  EXPECT_EQ(fw::to_lsb(Q16(-38.5), 1e-3), -38500);
  EXPECT_EQ(fw::to_lsb(fw::Fixed<12>(999.99), 1e-2), 99999);
  EXPECT_EQ(fw::to_lsb(Q24(0.1), 1e-6), 100000);
  EXPECT_EQ(fw::to_lsb(Q24(-0.1), 1e-6), -100000);
  EXPECT_EQ(fw::fixed_saturation_count(), 0U);
  // Sweep against double: error <= 0.5 LSB of the destination plus the source's resolution.
  Lcg g;
  double worst_from = 0.0;
  int worst_to = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto n = static_cast<std::int32_t>(g.next(-2.0e6, 2.0e6));
    worst_from = std::fmax(worst_from, std::fabs(fw::from_lsb<Q16>(n, 1e-5).to_double() - n * 1e-5));
    const Q16 x(g.next(-30.0, 30.0));
    const long ref = std::lround(x.to_double() / 1e-3);
    const long got = fw::to_lsb(x, 1e-3);
    const int d = static_cast<int>(got > ref ? got - ref : ref - got);
    if (d > worst_to) worst_to = d;
  }
  EXPECT_LE(worst_from, 0.5 * Q16::lsb() + 1e-12);
  EXPECT_LE(worst_to, 0);
  // The float/double path is the plain expression.
  EXPECT_EQ(fw::from_lsb<double>(170000, 1e-5), 170000.0 * 1e-5);
  EXPECT_EQ(fw::to_lsb(38.5, 1e-3), 38500);
  EXPECT_EQ(fw::to_lsb(-38.5f, 1e-3), -38500);
  // Integer conversion of Fixed truncates toward zero like float.
  EXPECT_EQ(static_cast<std::int32_t>(Q16(-2.75)), -2);
  EXPECT_EQ(static_cast<std::int32_t>(Q16(2.75)), 2);
}

namespace {
/// LsbScale<Fixed<F>>(u)(n) against lsb_detail::scale (the compile-time conversions' path) over
/// the boundary counts and 500 random ones; returns the number of differing results.
template <int F>
int lsb_scale_mismatches(double unit) {
  volatile double vu = unit;  // a run-time scale, as the nodes construct it
  const fw::LsbScale<fw::Fixed<F>> conv(vu);
  const fw::lsb_detail::MantShift ms = fw::lsb_detail::mant_shift(vu * static_cast<double>(std::int64_t{1} << F));
  int bad = 0;
  auto check = [&](std::int32_t n) {
    bad += conv(n).raw() == fw::Fixed<F>::from_raw(fw::lsb_detail::scale(n, ms)).raw() ? 0 : 1;
  };
  const std::int32_t edge[] = {0, 1, -1, 2, -2, 3, -3, 1000, -1000, 32767, -32768, 0x7FFFFFFF, -0x7FFFFFFF - 1};
  for (std::int32_t n : edge) check(n);
  Lcg g;
  for (int i = 0; i < 500; ++i) check(static_cast<std::int32_t>(g.next(-2147483648.0, 2147483647.0)));
  for (int i = 0; i < 500; ++i) check(static_cast<std::int32_t>(g.next(-5000.0, 5000.0)));
  return bad;
}
}  // namespace

// The run-time scale's multiply-and-shift path (a 32-bit mantissa, the rounding as one add and
// an arithmetic shift) gives scale()'s result bit for bit: right shifts of 1..62, ties of both
// signs (odd n with a half-LSB product), the mantissa 2^31 case, left shifts and underflow to 0.
TEST(FixedLsb, RunTimeScaleEqualsTheGeneralPath) {
  const double units[] = {1e-5, 1e-6, 1.0 / 1073741824.0, 2.0 * 3.14159265358979 / 4096.0, 0.0025, 0.5, 0.25,
                          1.0, 3.0, 1e3, 32768.0, 1048576.0, (1.0 - 1.0 / 8589934592.0) / 1048576.0,
                          (1.0 - 1.0 / 8589934592.0) * 0.5, 1.0 / 1099511627776.0, 1e-25, 0.1 * 0.001, 4.2e-7};
  int bad = 0;
  for (double u : units) bad += lsb_scale_mismatches<16>(u) + lsb_scale_mismatches<24>(u) + lsb_scale_mismatches<8>(u);
  EXPECT_EQ(bad, 0);
}

#ifdef FWTEST_TARGET
#include "board/clocks.hpp"
// Instructions per call on the target (SysTick under QEMU -icount, 40 instructions per tick;
// the mean over 64 calls with varying arguments, loop and clock overhead subtracted).
namespace {
volatile std::int32_t g_sink = 0;
template <typename Fn>
std::uint32_t cost(Fn fn) {
  board::systick_start();
  const std::uint32_t a0 = board::systick_raw();
  for (int i = 0; i < 64; ++i) g_sink = g_sink + i;
  const std::uint32_t a1 = board::systick_raw();
  for (int i = 0; i < 64; ++i) g_sink = g_sink + fn(i).raw();
  const std::uint32_t a2 = board::systick_raw();
  const std::uint32_t base = board::systick_elapsed(a0, a1), t = board::systick_elapsed(a1, a2);
  return (t > base ? t - base : 0U) * board::kInsnPerSysTick / 64U;
}
}  // namespace

TEST(FixedCost, InstructionsPerCallOnTarget) {
  const Q16 a(1.2345), b(0.3);
  struct Row {
    const char* name;
    std::uint32_t n;
  };
  const Row rows[] = {
      {"mul", cost([&](int i) { return a * Q16::from_raw(b.raw() + i); })},
      {"div", cost([&](int i) { return a / Q16::from_raw(b.raw() + i); })},
      {"div_big", cost([&](int i) { return Q16(3000.0) / Q16::from_raw(b.raw() + i); })},
      {"sqrt", cost([&](int i) { return fw::sqrt(Q16::from_raw(a.raw() + 977 * i)); })},
      {"sin", cost([&](int i) { return fw::sin(Q16::from_raw(a.raw() + 977 * i)); })},
      {"exp", cost([&](int i) { return fw::exp(Q16::from_raw(-a.raw() + 977 * i)); })},
      {"log", cost([&](int i) { return fw::log(Q16::from_raw(a.raw() + 977 * i)); })},
      {"atan2", cost([&](int i) { return fw::atan2(Q16::from_raw(a.raw() - 977 * i), b); })},
      {"tanh", cost([&](int i) { return fw::tanh(Q16::from_raw(a.raw() - 977 * i)); })},
  };
  for (const Row& r : rows) {
    fwtest::write("[fixed-cost] Q15.16 ");
    fwtest::write(r.name);
    fwtest::write(" ");
    fwtest::write_int(r.n);
    fwtest::write(" instructions/call\n");
    EXPECT_LT(r.n, 2000U);
  }
}
#endif

// fw::mul / fw::dot / fw::squared_norm / inverse2's determinant with an inner dimension of 2:
// every entry is the exact sum of the two raw products rounded once to nearest (ties up, as
// operator*) and clamped to the rails, for operands anywhere in the format (the int64 sum
// cannot overflow: each product is below 2^62). Reference: the same definition computed in
// int64 (exact by that bound). The saturating two-product form (Eigen's a * b on Fixed) differs
// in the last bit for a share of the entries, which is what the test would see on it. float
// and double are Eigen's product, bit for bit.
namespace {
template <int F>
std::int32_t exact_two_product_sum(std::int32_t a0, std::int32_t b0, std::int32_t a1, std::int32_t b1) {
  const std::int64_t p = static_cast<std::int64_t>(a0) * b0 + static_cast<std::int64_t>(a1) * b1;
  // floor((p + 2^(F-1)) / 2^F) without forming p + 2^(F-1) near the int64 ends
  const std::int64_t q = (p >> F) + (((p & ((std::int64_t{1} << F) - 1)) >= (std::int64_t{1} << (F - 1))) ? 1 : 0);
  return static_cast<std::int32_t>(q > 2147483647 ? 2147483647 : (q < -2147483647 ? -2147483647 : q));
}
template <int F>
void check_two_term_products(int& bad, int& old_form_differs, int& saturated) {
  using Q = fw::Fixed<F>;
  RawGen g(0x2468ACE1U + F);
  for (int n = 0; n < 2000; ++n) {
    Eigen::Matrix<Q, 2, 2> a;
    Eigen::Matrix<Q, 2, 3> b;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) a(i, j) = Q::from_raw(ref64::random_raw(g));
      for (int j = 0; j < 3; ++j) b(i, j) = Q::from_raw(ref64::random_raw(g));
    }
    const Eigen::Matrix<Q, 2, 3> m = fw::mul(a, b);
    const Eigen::Matrix<Q, 2, 3> old = a * b;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 3; ++j) {
        const std::int32_t want = exact_two_product_sum<F>(a(i, 0).raw(), b(0, j).raw(), a(i, 1).raw(), b(1, j).raw());
        bad += m(i, j).raw() == want ? 0 : 1;
        old_form_differs += old(i, j).raw() == want ? 0 : 1;
        saturated += (want == 2147483647 || want == -2147483647) ? 1 : 0;
      }
    }
    // transposed operand, dot, squared norm and the determinant of inverse2
    const Eigen::Matrix<Q, 2, 1> v = b.col(0), w = b.col(1);
    const Eigen::Matrix<Q, 2, 1> atv = fw::mul(a.transpose(), v);
    for (int i = 0; i < 2; ++i)
      bad += atv(i).raw() == exact_two_product_sum<F>(a(0, i).raw(), v(0).raw(), a(1, i).raw(), v(1).raw()) ? 0 : 1;
    bad += fw::dot(v, w).raw() == exact_two_product_sum<F>(v(0).raw(), w(0).raw(), v(1).raw(), w(1).raw()) ? 0 : 1;
    bad += fw::squared_norm(v).raw() == exact_two_product_sum<F>(v(0).raw(), v(0).raw(), v(1).raw(), v(1).raw()) ? 0 : 1;
    const std::int32_t det = exact_two_product_sum<F>(a(0, 0).raw(), a(1, 1).raw(), -a(0, 1).raw(), a(1, 0).raw());
    Eigen::Matrix<Q, 2, 2> inv;
    if (fw::inverse2(a, inv, Q::epsilon())) {
      bad += inv(0, 0).raw() == (a(1, 1) * (Q(1) / Q::from_raw(det))).raw() ? 0 : 1;
    } else {
      bad += (det <= 1 && det >= -1) ? 0 : 1;  // refused exactly when |det| <= 1 LSB
    }
  }
}
}  // namespace

TEST(FixedEigen, TwoTermProductsAreTheExactSumRoundedOnce) {
  int bad = 0, old_differs = 0, saturated = 0;
  check_two_term_products<8>(bad, old_differs, saturated);
  check_two_term_products<16>(bad, old_differs, saturated);
  check_two_term_products<24>(bad, old_differs, saturated);
  EXPECT_EQ(bad, 0);
  EXPECT_GT(old_differs, 1000);  // the rounded-product form is not this definition
  EXPECT_GT(saturated, 100);     // the rails are exercised
  // float and double: Eigen's product, the same bits
  Lcg g;
  Eigen::Matrix<float, 2, 2> af;
  Eigen::Matrix<float, 2, 5> bf;
  Eigen::Matrix<double, 2, 2> ad;
  Eigen::Matrix<double, 2, 5> bd;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) af(i, j) = static_cast<float>(ad(i, j) = g.next(-3.0, 3.0));
    for (int j = 0; j < 5; ++j) bf(i, j) = static_cast<float>(bd(i, j) = g.next(-3.0, 3.0));
  }
  const Eigen::Matrix<float, 2, 5> mf = fw::mul(af.transpose(), bf), ef = af.transpose() * bf;
  const Eigen::Matrix<double, 2, 5> md = fw::mul(ad, bd), ed = ad * bd;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_EQ(mf(i, j), ef(i, j));
      EXPECT_EQ(md(i, j), ed(i, j));
    }
  }
  EXPECT_EQ(fw::dot(bd.col(0), bd.col(1)), bd.col(0).dot(bd.col(1)));
  EXPECT_EQ(fw::squared_norm(bf.col(2)), bf.col(2).squaredNorm());
}
