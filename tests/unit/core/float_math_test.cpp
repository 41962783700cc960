// fw::f32 sin/cos, exp and log (float_math.hpp) against the double library functions, rounded
// to the nearest float: the error in ulps of that float over dense samples of each fast range,
// the reduction's hardest arguments (next to k·π/2), the range ends and the special values.
// Dual test: the target run has GCC's fused multiply-adds in the polynomials, the host run
// has none; both must meet the same bounds. The target prints its measured maxima.
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>

#include "fw/core/float_math.hpp"
#include "fwtest/fwtest.hpp"

namespace {

#ifdef FWTEST_TARGET
constexpr int kSamples = 1 << 13;
#else
constexpr int kSamples = 1 << 22;
#endif

/// |got − ref| in units of the last place of ref rounded to float.
double ulp_error(float got, double ref) {
  const float rf = static_cast<float>(ref);
  const float a = std::fabs(rf);
  const double ulp = a == 0.0F ? static_cast<double>(std::numeric_limits<float>::denorm_min())
                               : static_cast<double>(std::nextafter(a, std::numeric_limits<float>::infinity())) - static_cast<double>(a);
  return std::fabs(static_cast<double>(got) - ref) / ulp;
}

/// x through a volatile, so the library calls on the reference side are not folded.
float opaque(float x) {
  volatile float v = x;
  return v;
}

bool same_bits(float a, float b) {
  std::uint32_t ua = fw::f32::detail::bits(a), ub = fw::f32::detail::bits(b);
  return ua == ub;
}

struct TrigError {
  double max_ulp = 0.0;  ///< over results whose absolute error exceeds 2^-27
  double max_abs = 0.0;
  void add(float x) {
    float s = 0.0F, c = 0.0F;
    fw::f32::sincos(x, s, c);
    const double rs = std::sin(static_cast<double>(x)), rc = std::cos(static_cast<double>(x));
    const double as = std::fabs(static_cast<double>(s) - rs), ac = std::fabs(static_cast<double>(c) - rc);
    max_abs = std::fmax(max_abs, std::fmax(as, ac));
    if (as > 0x1p-27) max_ulp = std::fmax(max_ulp, ulp_error(s, rs));
    if (ac > 0x1p-27) max_ulp = std::fmax(max_ulp, ulp_error(c, rc));
  }
};

#ifdef FWTEST_TARGET
void report(const char* what, double v) {
  fwtest::write(what);
  fwtest::write_double(v);
  fwtest::write("\n");
}
#else
void report(const char*, double) {}
#endif

}  // namespace

// sin and cos over |x| <= 200 (the fast range): ≤ 2.5 ulp wherever the absolute error is
// above 2^-27, and ≤ 2^-23 absolute everywhere (near a zero of sin or cos the reduced argument
// carries the reduction's absolute error, not a relative one).
TEST(FloatMath, SinCosWithinBoundOverTheFastRange) {
  TrigError e;
  const float hi = fw::f32::kTrigFastMax;
  for (int i = 0; i <= kSamples; ++i) e.add(opaque(-hi + 2.0F * hi * static_cast<float>(i) / kSamples));
  // Next to k·π/2: the reduced argument cancels to a few ulps; 4 floats either side of each.
  for (int k = -127; k <= 127; ++k) {
    float x = static_cast<float>(k * 1.5707963267948966);
    for (int j = 0; j < 4; ++j) x = std::nextafter(x, -1000.0F);
    for (int j = 0; j < 9; ++j, x = std::nextafter(x, 1000.0F)) e.add(opaque(x));
  }
  for (float x : {hi, -hi, 0.785398163F, -0.785398163F, 2.44140625e-4F, 2.44140625e-4F * 1.0001F}) e.add(opaque(x));
  report("[float-math] sin/cos max ulp ", e.max_ulp);
  report("[float-math] sin/cos max abs error ", e.max_abs);
  EXPECT_LE(e.max_ulp, 2.5);
  EXPECT_LE(e.max_abs, 0x1p-23);
}

TEST(FloatMath, SinCosSpecialValuesAndLibraryOutsideTheFastRange) {
  float s = 1.0F, c = 0.0F;
  fw::f32::sincos(opaque(0.0F), s, c);
  EXPECT_TRUE(same_bits(s, 0.0F));
  EXPECT_EQ(c, 1.0F);
  fw::f32::sincos(opaque(-0.0F), s, c);
  EXPECT_TRUE(same_bits(s, -0.0F));
  EXPECT_EQ(c, 1.0F);
  fw::f32::sincos(opaque(1.0e-6F), s, c);
  EXPECT_EQ(s, 1.0e-6F);
  EXPECT_EQ(c, 1.0F);
  for (float x : {200.5F, -201.0F, 1.0e4F, -3.0e8F, 3.4e38F}) {
    fw::f32::sincos(opaque(x), s, c);
    EXPECT_TRUE(same_bits(s, std::sin(opaque(x))));
    EXPECT_TRUE(same_bits(c, std::cos(opaque(x))));
  }
  for (float x : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::quiet_NaN()}) {
    fw::f32::sincos(opaque(x), s, c);
    EXPECT_TRUE(std::isnan(s));
    EXPECT_TRUE(std::isnan(c));
  }
  fw::f32::sincos(opaque(0.3F), s, c);
  EXPECT_TRUE(same_bits(fw::f32::sin(opaque(0.3F)), s));
  EXPECT_TRUE(same_bits(fw::f32::cos(opaque(0.3F)), c));
}

// exp over [−87, 88] (normal results): ≤ 1.5 ulp.
TEST(FloatMath, ExpWithinBoundOverTheFastRange) {
  double worst = 0.0;
  const float lo = fw::f32::kExpFastMin, hi = fw::f32::kExpFastMax;
  auto add = [&](float x) { worst = std::fmax(worst, ulp_error(fw::f32::exp(x), std::exp(static_cast<double>(x)))); };
  for (int i = 0; i <= kSamples; ++i) add(opaque(lo + (hi - lo) * static_cast<float>(i) / kSamples));
  // Small arguments, where the result's ulp is set by r alone.
  for (int i = -2000; i <= 2000; ++i) add(opaque(static_cast<float>(i) * 1.0e-4F));
  for (float x : {lo, hi, 0.0F, -0.0F, 0.34657359F, -0.34657359F}) add(opaque(x));
  report("[float-math] exp max ulp ", worst);
  EXPECT_LE(worst, 1.5);
  EXPECT_EQ(fw::f32::exp(opaque(0.0F)), 1.0F);
}

TEST(FloatMath, ExpSpecialValuesAndLibraryOutsideTheFastRange) {
  for (float x : {88.5F, 89.0F, -87.5F, -100.0F, -103.9F, -104.0F, -104.5F, -200.0F, -1.0e30F}) {
    EXPECT_TRUE(same_bits(fw::f32::exp(opaque(x)), std::exp(opaque(x))));
  }
  EXPECT_EQ(fw::f32::exp(opaque(std::numeric_limits<float>::infinity())), std::numeric_limits<float>::infinity());
  EXPECT_EQ(fw::f32::exp(opaque(-std::numeric_limits<float>::infinity())), 0.0F);
  EXPECT_TRUE(std::isnan(fw::f32::exp(opaque(std::numeric_limits<float>::quiet_NaN()))));
}

// log over every binade of the positive normal floats: ≤ 1.5 ulp.
TEST(FloatMath, LogWithinBoundOverThePositiveNormals) {
  double worst = 0.0;
  auto add = [&](float x) { worst = std::fmax(worst, ulp_error(fw::f32::log(x), std::log(static_cast<double>(x)))); };
  // A stride through the bit patterns of [FLT_MIN, FLT_MAX]: every binade, every region of m.
  const std::uint32_t first = 0x00800000U, last = 0x7F7FFFFFU;
  const std::uint32_t stride = (last - first) / static_cast<std::uint32_t>(kSamples) | 1U;
  for (std::uint32_t u = first; u <= last - stride; u += stride) add(opaque(fw::f32::detail::from_bits(u)));
  // Around 1 (log → 0, the relative error is the polynomial's) and the √½ split.
  for (int i = -2000; i <= 2000; ++i) add(opaque(1.0F + static_cast<float>(i) * 1.0e-5F));
  for (float x : {0.70710677F, 0.70710683F, 1.4142135F, 1.4142137F, 2.0F, 0.5F}) add(opaque(x));
  add(opaque(std::numeric_limits<float>::min()));
  add(opaque(std::numeric_limits<float>::max()));
  report("[float-math] log max ulp ", worst);
  EXPECT_LE(worst, 1.5);
  EXPECT_EQ(fw::f32::log(opaque(1.0F)), 0.0F);
}

TEST(FloatMath, LogSpecialValuesAndLibraryOutsideTheFastRange) {
  for (float x : {1.0e-40F, 1.4e-45F}) EXPECT_TRUE(same_bits(fw::f32::log(opaque(x)), std::log(opaque(x))));
  EXPECT_EQ(fw::f32::log(opaque(0.0F)), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(fw::f32::log(opaque(-0.0F)), -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(fw::f32::log(opaque(-1.0F))));
  EXPECT_EQ(fw::f32::log(opaque(std::numeric_limits<float>::infinity())), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(fw::f32::log(opaque(std::numeric_limits<float>::quiet_NaN()))));
}
