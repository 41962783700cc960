// Zero initial estimates (thesis 3.51), the ideal-actuator mode, the known-sign projection
// box, and whether adaptation changes the outcome (docs/wing.md, sec. 9). Every threshold
// is a measured figure plus margin; each test fails if the mechanism it names is removed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wing_plant.hpp"
#include "wing_scenario.hpp"

using namespace sim::wing;

namespace {
void print(const char* tag, const Metrics& m) {
  std::printf("%s: settle %.3f s (suppress %.3f s), max|beta| %.4g, final|alpha| %.3g, |thb0| end %.4g, |thb1| end %.4g\n",
              tag, m.settle_alpha, m.suppress_time, m.max_abs_beta, m.final_alpha, m.thb0_end, m.thb1_end);
}
bool regulated(const ScenarioConfig& c, const Metrics& m) {
  return m.finite && m.suppress_time >= 0 && m.final_alpha < c.settle_tol;
}
}  // namespace

// Ideal actuator in the plant: the flap angle is the command, beyond the travel and at once.
TEST(WingIdealActuator, PlantAppliesCommandBeyondTravel) {
  PlantConfig pc;
  pc.servo = false;
  pc.unlimited = true;
  WingPlant ideal(pc);
  hal::WingActuatorMsg cmd;
  cmd.flap_cmd_urad = 3000000;  // 3 rad
  ideal.actuate(cmd);
  ideal.advance(1e-3);
  EXPECT_DOUBLE_EQ(ideal.z()[4], 3.0);
  pc.unlimited = false;  // --servo=0: no servo, travel still clamped
  WingPlant clamped(pc);
  clamped.actuate(cmd);
  clamped.advance(1e-3);
  EXPECT_DOUBLE_EQ(clamped.z()[4], pc.travel);
}

// With the shipped actuator (servo, +-0.26 rad, 10 rad/s, extension, gate), the thesis law
// from zero estimates does not regulate at U = 20 (measured: a growing oscillation, max
// |alpha| 0.73 rad over the last second); the
// known-sign box sign(nominal) thb in [0.5, 4] -- the initial 0 projected onto it, update
// law (3.30)/(3.41) otherwise -- regulates (measured 4.29 s, max|beta| 0.140). A box of
// [0.4, 4] does not (measured: 0.0076 rad residual oscillation): the prior must be that good.
TEST(WingZeroEstimates, ShippedActuatorThesisLawFailsKnownSignBoxRegulates) {
  ScenarioConfig c = make_config("wing-u20");
  c.ctl.ab.initial_fraction = 0.0;
  const Metrics thesis = run_scenario(c, "double", "").m;
  print("thesis law, zero", thesis);
  EXPECT_FALSE(regulated(c, thesis));
  EXPECT_GT(thesis.final_alpha, 0.3);

  c.ctl.ab.theta_bar_min = 0.5;
  const Metrics box = run_scenario(c, "double", "").m;
  print("box 0.5, zero", box);
  EXPECT_TRUE(regulated(c, box));
  EXPECT_LT(box.settle_alpha, 6.0);
  EXPECT_LE(box.max_abs_beta, c.plant.travel);
  EXPECT_GE(box.thb0_end, 0.5 * std::sqrt(19.0) - 1e-9);  // every estimate inside the box

  c.ctl.ab.theta_bar_min = 0.4;
  const Metrics weak = run_scenario(c, "double", "").m;
  print("box 0.4, zero", weak);
  EXPECT_FALSE(regulated(c, weak));
}

// The thesis's claim with its own conditions: an ideal flap (no servo, travel or rate limit),
// no gate/freeze/projection, zero estimates. At the shipped 1 kHz the estimates diverge for
// gamma = 10 (measured); at 10 kHz gamma = 10 regulates (measured 12.94 s) -- with a peak
// flap angle of 66.5 rad, i.e. only for a flap no wing has.
TEST(WingZeroEstimates, IdealActuatorRegulatesOnlyWithUnboundedFlapAndFastLoop) {
  ScenarioConfig c = make_config("wing-u20");
  apply_ideal_actuator(c);
  c.ctl.ab.initial_fraction = 0.0;
  c.ctl.ab.gamma1 = c.ctl.ab.gamma2 = 10.0;
  const Metrics slow = run_scenario(c, "double", "").m;
  print("ideal 1 kHz gamma 10", slow);
  EXPECT_FALSE(regulated(c, slow));
  set_loop_rate(c, 10000.0);
  const Metrics fast = run_scenario(c, "double", "").m;
  print("ideal 10 kHz gamma 10", fast);
  EXPECT_TRUE(regulated(c, fast));
  EXPECT_GT(fast.max_abs_beta, 10.0);  // measured 66.5 rad
  EXPECT_LT(fast.max_abs_beta, c.ctl.travel);  // not the command-word bound
}

// Adaptation on vs frozen, U = 20, estimates at 40 % of nominal, 60 s (scenario
// wing-u20-adapt40): frozen, a residual oscillation of 0.011 rad at 0.89 Hz remains; with
// the thesis law (gamma 0.003) |alpha| < 1e-3 after 29.18 s (measured). The estimates move
// by < 0.4 % of their true values: the frozen loop sits at the edge of stability.
TEST(WingAdaptation, ChangesTheOutcomeFromFortyPercent) {
  ScenarioConfig c = make_config("wing-u20");
  c.duration = 60.0;
  c.ctl.ab.initial_fraction = 0.4;
  const Metrics on = run_scenario(c, "double", "").m;
  print("adaptive 40 %", on);
  c.ctl.ab.gamma1 = c.ctl.ab.gamma2 = 0.0;
  const Metrics off = run_scenario(c, "double", "").m;
  print("frozen 40 %", off);
  EXPECT_TRUE(regulated(c, on));
  EXPECT_LT(on.settle_alpha, 40.0);
  EXPECT_FALSE(regulated(c, off));
  EXPECT_GT(off.final_alpha, 5e-3);  // measured 0.0111
}

// Every field of the scenario's controller configuration reaches the node: switching off
// the freeze-on-saturation changes the U = 15 switch-on (the flap saturates right away).
TEST(WingScenario, ControllerConfigurationReachesTheNode) {
  ScenarioConfig c = make_config("wing-u15-lco");
  c.duration = 17.0;
  const Metrics frozen_on_sat = run_scenario(c, "double", "").m;
  c.ctl.freeze_on_saturation = false;
  const Metrics adapt_on_sat = run_scenario(c, "double", "").m;
  EXPECT_NE(frozen_on_sat.theta_norm_max, adapt_on_sat.theta_norm_max);
  EXPECT_NE(frozen_on_sat.iae_alpha, adapt_on_sat.iae_alpha);
}
