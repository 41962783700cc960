// fw::Dual (forward-mode AD used for u_bar1_dot): derivatives of the elementary functions
// against their closed forms, Eigen fixed-size vectors of Duals, float and multi-direction,
// and the fixed-point product rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "fw/control/uuv/dual.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/fixed_formats.hpp"
#include "fw/core/smooth_norm.hpp"

using D1 = fw::Dual<double, 1>;
using D2 = fw::Dual<double, 2>;

TEST(UuvDual, ElementaryRules) {
  const D1 x = D1::variable(0.7, 1.0);
  const D1 y = fw::sqrt(x * x + D1(0.3)) / (D1(2.0) - fw::sin(x)) + fw::exp(-x) * fw::cos(x);
  // d/dx of sqrt(x^2+0.3)/(2 - sin x) + e^-x cos x
  const double a = 0.7;
  const double s = std::sqrt(a * a + 0.3);
  const double num = a / s * (2.0 - std::sin(a)) + s * std::cos(a);
  const double expect = num / ((2.0 - std::sin(a)) * (2.0 - std::sin(a))) - std::exp(-a) * (std::cos(a) + std::sin(a));
  EXPECT_NEAR(y.a, s / (2.0 - std::sin(a)) + std::exp(-a) * std::cos(a), 1e-15);
  EXPECT_NEAR(y.d[0], expect, 1e-14);
}

TEST(UuvDual, AbsHasSignDerivative) {
  const D1 n = fw::abs(D1::variable(-2.0, 1.0));
  const D1 p = fw::abs(D1::variable(3.0, 1.0));
  EXPECT_EQ(n.a, 2.0);
  EXPECT_EQ(n.d[0], -1.0);
  EXPECT_EQ(p.d[0], 1.0);
  // |v| v is C1: derivative 2|v|.
  const D1 v = D1::variable(-0.4, 1.0);
  EXPECT_NEAR((fw::abs(v) * v).d[0], 0.8, 1e-15);
}

TEST(UuvDual, EigenVectorsAndTwoDirections) {
  fw::Vec3<D2> y;
  y(0) = D2::variable(1.0, 1.0, 0);
  y(1) = D2::variable(-2.0, 1.0, 1);
  y(2) = D2(0.5);
  const D2 n = fw::sqrt(y.squaredNorm() + D2(1e-3));  // ||y||_s of (4.22)
  const fw::Vec3<double> yv(1.0, -2.0, 0.5);
  const fw::Vec3<double> g = fw::smooth_norm_gradient(yv, 1e-3);  // (4.25)
  EXPECT_NEAR(n.a, fw::norm_s(yv, 1e-3), 1e-15);
  EXPECT_NEAR(n.d[0], g(0), 1e-15);
  EXPECT_NEAR(n.d[1], g(1), 1e-15);
  const fw::Mat3<D2> m = fw::skew(y);
  const fw::Vec3<D2> my = m * y;  // y x y = 0 with zero derivative
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(my(i).a, 0.0, 1e-15);
    EXPECT_NEAR(my(i).d[0], 0.0, 1e-15);
  }
}

TEST(UuvDual, FloatScalar) {
  using F = fw::Dual<float, 1>;
  const F x = F::variable(2.0f, 1.0f);
  const F y = fw::sqrt(x) * x;  // x^1.5 -> 1.5 sqrt(x)
  EXPECT_NEAR(y.d[0], 1.5f * std::sqrt(2.0f), 1e-6f);
  EXPECT_TRUE(fw::isfinite(y));
  EXPECT_FALSE(fw::isfinite(F(1.0f) / F(0.0f)));
}

// Fixed point: the derivative parts of a product, d a' + a d', are the exact sum of the two raw
// products rounded once to nearest (ties up) and clamped to the rails, for operands anywhere
// in the format (their int64 sum cannot overflow); the value part is the ordinary product.
TEST(UuvDual, FixedProductDerivativeIsTheExactSumRoundedOnce) {
  using Fx = fw::UuvFixed;
  using DF = fw::Dual<Fx, 2>;
  constexpr int kF = Fx::kFrac;
  std::mt19937_64 rng(5);
  const auto draw = [&](int bits) {
    const auto v = static_cast<std::int64_t>(rng() >> (64 - bits)) - (std::int64_t{1} << (bits - 1));
    return Fx::from_raw(std::clamp<std::int64_t>(v, -2147483647, 2147483647));
  };
  long differs_from_two_roundings = 0, clamped = 0;
  for (int i = 0; i < 20000; ++i) {
    const int bits = i % 4 == 0 ? 32 : 20;  // anywhere in the format, or near the origin
    DF x, y;
    x.a = draw(bits);
    y.a = draw(bits);
    for (int k = 0; k < 2; ++k) {
      x.d[k] = draw(bits);
      y.d[k] = draw(bits);
    }
    const DF p = x * y;
    ASSERT_EQ(p.a.raw(), (x.a * y.a).raw());
    for (int k = 0; k < 2; ++k) {
      const __int128 s = static_cast<__int128>(x.d[k].raw()) * y.a.raw() + static_cast<__int128>(x.a.raw()) * y.d[k].raw();
      __int128 r = (s + (static_cast<__int128>(1) << (kF - 1))) >> kF;
      if (r > 2147483647 || r < -2147483647) ++clamped;
      r = std::clamp<__int128>(r, -2147483647, 2147483647);
      ASSERT_EQ(p.d[k].raw(), static_cast<std::int64_t>(r)) << i << " " << k;
      if (p.d[k] != x.d[k] * y.a + x.a * y.d[k]) ++differs_from_two_roundings;
    }
  }
  std::printf("[dual-fixed] 40000 derivative parts equal the 128-bit reference; %ld differ from two rounded "
              "products and a sum, %ld clamped at a rail\n", differs_from_two_roundings, clamped);
  EXPECT_GT(differs_from_two_roundings, 1000);
  EXPECT_GT(clamped, 100);
}
