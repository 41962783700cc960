#include "fw/core/integrators.hpp"
#include "fwtest/fwtest.hpp"

namespace {
// Harmonic oscillator x'' = -x: exact solution cos t.
fw::Vec2<double> osc(double, const fw::Vec2<double>& x) {
  fw::Vec2<double> d;
  d << x(1), -x(0);
  return d;
}

template <typename Step>
double error_at_1s(double dt, Step step) {
  fw::Vec2<double> x;
  x << 1.0, 0.0;
  const int n = static_cast<int>(1.0 / dt + 0.5);
  for (int k = 0; k < n; ++k) x = step(x, k * dt, dt);
  return fw::abs(x(0) - std::cos(1.0));
}
}  // namespace

// Convergence orders: halving dt divides the error by ~2 (Euler) and ~16 (RK4).
TEST(Integrators, EulerIsFirstOrder) {
  auto step = [](const fw::Vec2<double>& x, double t, double dt) { return fw::euler_step(osc, x, t, dt); };
  const double r = error_at_1s(0.01, step) / error_at_1s(0.005, step);
  EXPECT_NEAR(r, 2.0, 0.1);
}

TEST(Integrators, Rk4IsFourthOrder) {
  auto step = [](const fw::Vec2<double>& x, double t, double dt) { return fw::rk4_step(osc, x, t, dt); };
  const double r = error_at_1s(0.05, step) / error_at_1s(0.025, step);
  EXPECT_NEAR(r, 16.0, 1.0);
  EXPECT_LT(error_at_1s(0.01, step), 1e-10);
}

// Trapezoid on a sampled derivative: x' = cos t from 0 to 1 -> sin 1, second order.
TEST(Integrators, TrapezoidIsSecondOrderOnSampledDerivative) {
  auto run = [](double dt) {
    fw::Trapezoid<double, 1> tr;
    tr.reset(fw::Vec<double, 1>::Zero());
    // Start primed with the derivative at t = 0 so the rule is the pure trapezoid.
    fw::Vec<double, 1> d;
    d << 1.0;
    tr.step(d, 0.0);
    const int n = static_cast<int>(1.0 / dt + 0.5);
    for (int k = 1; k <= n; ++k) {
      d << std::cos(k * dt);
      tr.step(d, dt);
    }
    return fw::abs(tr.value()(0) - std::sin(1.0));
  };
  const double r = run(0.01) / run(0.005);
  EXPECT_NEAR(r, 4.0, 0.2);
}
