// fw::Counted<T>: every operation is counted once, the value equals plain T arithmetic, Eigen
// fixed-size expressions are counted with their textbook operation counts.
#include <gtest/gtest.h>

#include "fw/core/butterworth.hpp"
#include "fw/core/counting_scalar.hpp"
#include "fw/core/eigen.hpp"

using C = fw::CountedDouble;

TEST(CountingScalar, CountsEachOperationOnce) {
  fw::reset_flop_counts();
  const C a(1.5), b(2.25);
  C r = a * b + a / b - fw::sqrt(b);
  r += C(1);
  const bool lt = a < b;
  EXPECT_TRUE(lt);
  const auto n = fw::flop_counts();
  EXPECT_EQ(n.mul, 1U);
  EXPECT_EQ(n.div, 1U);
  EXPECT_EQ(n.add, 3U);
  EXPECT_EQ(n.sqrt, 1U);
  EXPECT_EQ(n.cmp, 1U);
  EXPECT_EQ(n.flops(), 6U);
  EXPECT_DOUBLE_EQ(static_cast<double>(r), 1.5 * 2.25 + 1.5 / 2.25 - std::sqrt(2.25) + 1.0);
}

TEST(CountingScalar, TranscendentalsCountedAsCalls) {
  fw::reset_flop_counts();
  const C x(0.3);
  const C y = fw::sin(x) + fw::cos(x) + fw::exp(x) + fw::atan2(x, C(1)) + fw::tanh(x) + fw::log(C(2));
  EXPECT_EQ(fw::flop_counts().trans, 6U);
  EXPECT_EQ(fw::flop_counts().add, 5U);
  EXPECT_NEAR(static_cast<double>(y),
              std::sin(0.3) + std::cos(0.3) + std::exp(0.3) + std::atan2(0.3, 1.0) + std::tanh(0.3) + std::log(2.0),
              1e-15);
}

TEST(CountingScalar, EigenMatVecHasTextbookCount) {
  fw::Mat3<C> m;
  fw::Vec3<C> v;
  for (int i = 0; i < 3; ++i) {
    v(i) = C(i + 1);
    for (int j = 0; j < 3; ++j) m(i, j) = C(i * 3 + j);
  }
  fw::reset_flop_counts();
  const fw::Vec3<C> y = m * v;
  // 3 rows x (3 mul + 2 add) = 9 mul, 6 add.
  EXPECT_EQ(fw::flop_counts().mul, 9U);
  EXPECT_EQ(fw::flop_counts().add, 6U);
  EXPECT_DOUBLE_EQ(static_cast<double>(y(2)), 6.0 * 1 + 7.0 * 2 + 8.0 * 3);
  fw::reset_flop_counts();
  const C d = v.dot(v);
  EXPECT_EQ(fw::flop_counts().mul, 3U);
  EXPECT_EQ(fw::flop_counts().add, 2U);
  EXPECT_DOUBLE_EQ(static_cast<double>(d), 14.0);
  fw::reset_flop_counts();
  const C nrm = v.norm();
  EXPECT_EQ(fw::flop_counts().sqrt, 1U);
  EXPECT_NEAR(static_cast<double>(nrm), std::sqrt(14.0), 1e-15);
}

TEST(CountingScalar, CountedValuesEqualPlainDouble) {
  // A core from fw/core run with Counted<double> and double gives bit-identical results.
  fw::Mat2<C> a;
  a << C(4), C(1), C(2), C(3);
  fw::Mat2<C> inv;
  ASSERT_TRUE(fw::inverse2(a, inv, C(1e-9)));
  fw::Mat2<double> ad;
  ad << 4, 1, 2, 3;
  fw::Mat2<double> invd;
  ASSERT_TRUE(fw::inverse2(ad, invd, 1e-9));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(static_cast<double>(inv(i, j)), invd(i, j));
}
