#include <limits>

#include "fw/core/saturation.hpp"
#include "fwtest/fwtest.hpp"

TEST(Saturation, ClampsAndRejectsNaN) {
  EXPECT_EQ(fw::saturate(5.0, 2.0), 2.0);
  EXPECT_EQ(fw::saturate(-5.0, 2.0), -2.0);
  EXPECT_EQ(fw::saturate(1.5, 2.0), 1.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fw::saturate(nan, 2.0), 0.0);
  EXPECT_EQ(fw::saturate(inf, 2.0), 2.0);
  EXPECT_EQ(fw::saturate(-inf, 2.0), -2.0);
  EXPECT_EQ(fw::saturate(nan, 1.0, 3.0), 1.0);  // safe value 0 clamped into range
}

TEST(Saturation, VectorReportsLimiting) {
  fw::Vec2<float> v;
  v << 3.0f, 0.5f;
  fw::Vec2<float> lim;
  lim << 1.0f, 1.0f;
  EXPECT_TRUE(fw::saturate(v, lim));
  EXPECT_EQ(v(0), 1.0f);
  EXPECT_EQ(v(1), 0.5f);
  EXPECT_FALSE(fw::saturate(v, lim));
}

TEST(Saturation, RateLimit) {
  EXPECT_NEAR(fw::rate_limit(1.0, 0.0, 10.0, 1e-3), 0.01, 1e-15);
  EXPECT_NEAR(fw::rate_limit(-1.0, 0.0, 10.0, 1e-3), -0.01, 1e-15);
  EXPECT_NEAR(fw::rate_limit(0.005, 0.0, 10.0, 1e-3), 0.005, 1e-15);
}
