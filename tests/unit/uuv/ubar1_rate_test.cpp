// u_bar1_dot (Appendix C) against central differences of u_bar1 (4.21) along the plant's
// flow with the inputs held, at states taken from a closed-loop run of the thesis scenario.
#include <gtest/gtest.h>

#include <cmath>

#include "uuv_test_support.hpp"

namespace {

using sim::uuv::Plant;
using sim::uuv::PlantState;
using uuvtest::Ctl;

struct Case {
  double t;
  double guess;
};

// |fd - ad| relative to the size of the derivative.
double check_rate(const sim::uuv::TrackConfig& cfg, double t, const PlantState& x, bool true_model,
                  bool true_flow_only = false) {
  Ctl::Params P = uuvtest::params_of(cfg);
  const fw::Quat<double> q = x.q;
  const Ctl::Input in = uuvtest::input_of(x, t);
  // Derivative seeds: the model drift the controller uses, or the plant's true drift.
  fw::Vec3<double> drift = Ctl::v_dot_drift_model(P, x.v, x.w);
  if (true_model && !true_flow_only) {
    const fw::Vec<double, 13> d0 = Plant::deriv(cfg.plant, x.pack(), 0.0, fw::Vec3<double>::Zero());
    drift = d0.segment<3>(3);
  }
  const Ctl::RateTerms rt = Ctl::ubar1_with_rate(P, q, in.p, in.v, in.w, drift, in.ref);
  const double u1 = std::fmax(-cfg.plant.u1_max, std::fmin(cfg.plant.u1_max, rt.t.ubar1(0)));
  const fw::Vec3<double> ad = rt.rate0 + rt.rate_u * u1;
  // Held inputs: u1 as above, u2 arbitrary (u_bar1 does not depend on w_dot).
  fw::Vec3<double> u2(30.0, -20.0, 10.0);
  sim::uuv::PlantParams pp = cfg.plant;
  if (!true_model && !true_flow_only) {
    for (int i = 0; i < 6; ++i) pp.h[i] = cfg.guess * cfg.plant.h[i];  // the flow of the controller's model
  }
  const double h = 1e-5;
  auto ubar_at = [&](double s) {
    const PlantState y = Plant::integrate(pp, x, u1, u2, s, 4);
    const Ctl::Input iy = uuvtest::input_of(y, t + s);
    return Ctl::ubar1_terms<double>(P, y.q, iy.p, iy.v, iy.ref.pd, iy.ref.pd1, iy.ref.pd2).ubar1;
  };
  const fw::Vec3<double> fd = (ubar_at(h) - ubar_at(-h)) / (2.0 * h);
  return (fd - ad).norm() / (1.0 + ad.norm());
}

}  // namespace

// With theta1_hat = theta1 the controller's u_bar1_dot is the exact derivative along the
// plant; with the 50 % guess it is exact along the flow of the controller's model and, seeded
// with the plant's true drift, along the plant.
TEST(UuvUbar1Rate, MatchesFiniteDifferenceAlongTrajectory) {
  sim::uuv::TrackConfig cfg;
  const std::vector<double> times = {0.0, 0.002, 0.05, 0.5, 3.0, 20.0, 47.3};
  for (double g : {1.0, 0.5}) {
    cfg.guess = g;
    const auto rows = uuvtest::closed_loop_samples(cfg, times);
    ASSERT_EQ(rows.size(), times.size());
    for (const auto& row : rows) {
      EXPECT_LT(check_rate(cfg, row.t, row.x, false), 1e-5) << "model flow, guess " << g << " t " << row.t;
      EXPECT_LT(check_rate(cfg, row.t, row.x, true), 1e-5) << "true flow, guess " << g << " t " << row.t;
    }
    if (g == 0.5) {
      // The test can fail: the model-seeded rate is NOT the derivative along the true plant
      // when th1_hat != th1 (the mismatch d u_bar1/dv M^-1 Y1 th1_tilde of the header).
      double worst = 0.0;
      for (const auto& row : rows) worst = std::max(worst, check_rate(cfg, row.t, row.x, false, true));
      EXPECT_GT(worst, 1e-3);
    }
  }
}
