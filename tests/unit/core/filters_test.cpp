#include "fw/core/butterworth.hpp"
#include "fwtest/fwtest.hpp"

// Unity DC gain; at the corner frequency a Butterworth (zeta = 1/sqrt 2) has |H| = 1/sqrt 2
// (exact for the pre-warped bilinear design).
TEST(Butterworth, DcGainAndCornerMagnitude) {
  const double dt = 1e-3;
  const double wn = 2.0 * 3.14159265358979 * 20.0;
  fw::SecondOrderLowPass<double> f(wn, 0.7071067811865476, dt);
  f.reset(0.0);
  double y = 0.0;
  for (int k = 0; k < 2000; ++k) y = f.step(1.0);
  EXPECT_NEAR(y, 1.0, 1e-9);

  f.reset(0.0);
  double peak = 0.0;
  for (int k = 0; k < 4000; ++k) {
    y = f.step(std::sin(wn * k * dt));
    if (k > 3000) peak = y > peak ? y : peak;
  }
  EXPECT_NEAR(peak, 0.70710678, 2e-3);
}

TEST(Butterworth, ResetGivesSteadyState) {
  fw::SecondOrderLowPass<float> f(100.0, 0.9, 1e-3);
  f.reset(2.5f);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(f.step(2.5f), 2.5f, 1e-5f);
}

// The filtered backward difference of a ramp converges to the ramp's slope.
TEST(BackwardDifference, RampSlope) {
  const double dt = 1e-3;
  fw::BackwardDifferenceFilter<double> d(2.0 * 3.14159265358979 * 30.0, 0.9, dt);
  d.reset(0.0);
  double v = 0.0;
  for (int k = 1; k <= 1000; ++k) v = d.step(0.7 * k * dt);
  EXPECT_NEAR(v, 0.7, 1e-9);
}
