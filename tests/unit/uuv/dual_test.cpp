// fw::Dual (forward-mode AD used for u_bar1_dot): derivatives of the elementary functions
// against their closed forms, Eigen fixed-size vectors of Duals, float and multi-direction.
#include <gtest/gtest.h>

#include <cmath>

#include "fw/control/uuv/dual.hpp"
#include "fw/core/eigen.hpp"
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
