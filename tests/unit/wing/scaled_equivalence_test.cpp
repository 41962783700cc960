// The scaled formulation of the wing controller (AdaptiveBackstepping<S>, ScaledKFilterBank,
// the per-p2 servo command; docs/fixed/wing.md) is THE implementation for every scalar. This
// test proves it equal, in double, to the original formulation (ReferenceBackstepping +
// KFilterBank: raw filter states, raw theta = thb .* sigma, raw regressors), over the two
// scenarios' full length: the double closed loop (plant + FlutterController<double>) is run and,
// every period, the very same backstepping input (y, u_beta = U^2 beta, adapt) is fed to a
// ReferenceBackstepping<double>; u_beta, e1, e2, a2d, da2d/dy, a2d'_m, the estimates and the
// physical filter bank must agree to ~1e-9 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fw/control/wing/adaptive_backstepping_reference.hpp"
#include "fw/control/wing/flutter_controller.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

using namespace fw::wing;
using fw::Mat;
using fw::Vec;
using fw::Vec4;

namespace {

struct Agreement {
  double u = 0, u_scale = 0;          ///< max |u_beta scaled - reference|, max |u_beta|
  double e2 = 0, e2_scale = 0;
  double a2dm = 0, a2dm_scale = 0;    ///< a2d'_m
  double theta = 0;                   ///< max |theta_bar scaled - reference| (theta_bar = O(1))
  double bank_rel = 0;                ///< max over columns of |F scaled - F ref| / max |F ref col|
  double v2_rel = 0;                  ///< V2 via the scaled vs the reference state
  long steps = 0;
  bool ok = true;
};

Agreement run_equivalence(const std::string& scenario) {
  const sim::wing::ScenarioConfig c = sim::wing::make_config(scenario);
  sim::wing::WingPlant plant(c.plant);
  FlutterController<double> ctl(c.ctl);
  ReferenceBackstepping<double> ref(ctl.params().ab);
  const double U2 = c.U * c.U;
  const long n = std::lround(c.duration / c.dt);
  Agreement a;
  double col_max[kNumFilters] = {};
  double col_err[kNumFilters] = {};
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * c.dt;
    const bool on = t >= c.control_on_time - 1e-9;
    const hal::WingSensorMsg m = plant.sense();
    FlutterController<double>::Input in;
    in.y = m.pitch_urad * 1e-6;
    in.beta = m.flap_angle_urad * 1e-6;
    in.beta_dot = m.flap_rate_10urad_s * 1e-5;
    in.control_on = on;
    // the backstepping input FlutterController::step forms
    ReferenceBackstepping<double>::Input bi;
    bi.y = in.y;
    bi.u_beta = U2 * in.beta;
    bi.adapt = on && !(ctl.params().freeze_on_saturation && ctl.state().saturated);
    const auto o = ctl.step(in);
    const auto r = ref.step(bi);
    if (o.ab.status != fw::StepStatus::kOk || !r.ok) {
      a.ok = false;
      break;
    }
    a.u = std::max(a.u, std::fabs(o.ab.u_beta - r.u_beta));
    a.u_scale = std::max(a.u_scale, std::fabs(r.u_beta));
    a.e2 = std::max(a.e2, std::fabs(o.ab.e2 - r.e2));
    a.e2_scale = std::max(a.e2_scale, std::fabs(r.e2));
    a.a2dm = std::max(a.a2dm, std::fabs(o.ab.a2d_dot_m - r.a2d_dot_m));
    a.a2dm_scale = std::max(a.a2dm_scale, std::fabs(r.a2d_dot_m));
    EXPECT_EQ(o.ab.e1, r.e1);
    const auto& ab = ctl.backstepping();
    const Vec<double, kNumTheta0> tb0 = ab.theta_bar0(), tb1 = ab.theta_bar1();
    for (int i = 0; i < kNumTheta0; ++i) {
      a.theta = std::max(a.theta, std::fabs(tb0(i) - ref.state().thb0[i]));
      a.theta = std::max(a.theta, std::fabs(tb1(i) - ref.state().thb1[i]));
    }
    if (k % 10 == 0) {
      const Mat<double, 4, kNumFilters> Fs = ab.filter_bank();
      const Mat<double, 4, kNumFilters> Fr = KFilterBank<double>::bank(ref.state().filt);
      for (int col = 0; col < kNumFilters; ++col) {
        col_max[col] = std::max(col_max[col], Fr.col(col).cwiseAbs().maxCoeff());
        col_err[col] = std::max(col_err[col], (Fs.col(col) - Fr.col(col)).cwiseAbs().maxCoeff());
      }
      LyapunovTruth tr;
      tr.theta0 = ab.model().theta0();
      tr.theta1 = ab.model().theta1();
      tr.x_tilde = Vec4<double>(0.01, 0.02, 0.03, 0.04);
      const double vs = ab.lyapunov_v2(tr, o.ab.e1, o.ab.e2), vr = ref.lyapunov_v2(tr, r.e1, r.e2);
      a.v2_rel = std::max(a.v2_rel, std::fabs(vs - vr) / std::fabs(vr));
    }
    hal::WingActuatorMsg cmd;
    cmd.flap_cmd_urad = static_cast<std::int32_t>(std::lround(o.flap_cmd * 1e6));
    plant.actuate(cmd);
    plant.advance(c.dt);
    ++a.steps;
  }
  for (int col = 0; col < kNumFilters; ++col)
    if (col_max[col] > 0) a.bank_rel = std::max(a.bank_rel, col_err[col] / col_max[col]);
  return a;
}

void report(const char* name, const Agreement& a) {
  std::printf(
      "[wing-equivalence] %s: %ld steps, max|du_beta| %.3g (of %.3g, rel %.3g), max|de2| %.3g (of %.3g), "
      "max|da2d'_m| %.3g (of %.3g), max|dtheta_bar| %.3g, filter bank rel %.3g, V2 rel %.3g\n",
      name, a.steps, a.u, a.u_scale, a.u / a.u_scale, a.e2, a.e2_scale, a.a2dm, a.a2dm_scale, a.theta, a.bank_rel,
      a.v2_rel);
}

void expect_equal(const Agreement& a, long steps) {
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.steps, steps);
  EXPECT_GT(a.u_scale, 1.0);  // the run exercises the controller
  EXPECT_LT(a.u, 1e-9 * a.u_scale);
  EXPECT_LT(a.e2, 1e-9 * a.e2_scale);
  EXPECT_LT(a.a2dm, 1e-9 * a.a2dm_scale);
  EXPECT_LT(a.theta, 1e-9);
  EXPECT_LT(a.bank_rel, 1e-9);
  EXPECT_LT(a.v2_rel, 1e-9);
}

}  // namespace

TEST(WingScaledFormulation, EqualsReferenceInDoubleU20) {
  const Agreement a = run_equivalence("wing-u20");
  report("wing-u20", a);
  expect_equal(a, 20000);
}

TEST(WingScaledFormulation, EqualsReferenceInDoubleU15Lco) {
  const Agreement a = run_equivalence("wing-u15-lco");
  report("wing-u15-lco", a);
  expect_equal(a, 40000);
}

// The comparison can fail: a reference with a perturbed gain (gamma2 + 1 %) is detected.
TEST(WingScaledFormulation, DetectsADifferentController) {
  sim::wing::ScenarioConfig c = sim::wing::make_config("wing-u20");
  FlutterController<double> ctl(c.ctl);
  BacksteppingParams pr = ctl.params().ab;
  pr.gamma2 *= 1.01;
  ReferenceBackstepping<double> ref(pr);
  double du = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    FlutterController<double>::Input in;
    in.y = 0.1 * std::exp(-0.5 * t) * std::cos(9.0 * t);
    in.beta = 0.02 * std::sin(5.0 * t);
    in.beta_dot = 0.1 * std::cos(5.0 * t);
    ReferenceBackstepping<double>::Input bi;
    bi.y = in.y;
    bi.u_beta = c.U * c.U * in.beta;
    bi.adapt = !ctl.state().saturated;
    const auto o = ctl.step(in);
    const auto r = ref.step(bi);
    du = std::max(du, std::fabs(o.ab.u_beta - r.u_beta) / std::max(1.0, std::fabs(r.u_beta)));
  }
  EXPECT_GT(du, 1e-6);
}
