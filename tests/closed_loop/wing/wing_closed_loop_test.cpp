// Both thesis simulations (3.51), figs 3.2-3.4, through the node, the loop and the plant
// (flap servo dynamics in the plant, interconnected actuator extension in the controller).
// Thresholds: measured figures (docs/wing.md, docs/fixed/wing.md) plus margin; scalars double,
// float and fixed (fw::WingFixed, Q15.16).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "wing_scenario.hpp"

using namespace sim::wing;

namespace {
void print(const char* tag, const Metrics& m) {
  std::printf("%s: settle_alpha %.3f s, settle_h %.3f s, max|beta| %.4f, lco %.4f rad @ %.3f Hz, suppress %.3f s, "
              "V2 %.4g -> %.4g (max rise %.3g, rel %.3g), |thb| max %.4f, last 1 s max|alpha| %.3g rad\n",
              tag, m.settle_alpha, m.settle_h, m.max_abs_beta, m.lco_amp, m.lco_freq, m.suppress_time, m.v2_start,
              m.v2_end, m.v2_max_rise, m.v2_rel_rise, m.theta_norm_max, m.final_alpha);
}
}  // namespace

class WingU20 : public ::testing::TestWithParam<const char*> {};

TEST_P(WingU20, RegulatesWithinThresholds) {
  const ScenarioConfig c = make_config("wing-u20");
  ASSERT_EQ(c.ctl.act.mode, fw::wing::ActuatorMode::kInterconnected);
  ASSERT_TRUE(c.plant.servo);
  const auto r = run_scenario(c, GetParam(), "");
  print(GetParam(), r.m);
  EXPECT_TRUE(r.m.finite);
  EXPECT_EQ(r.m.safe_periods, 0);
  EXPECT_GE(r.m.settle_alpha, 0.0);
  EXPECT_LT(r.m.settle_alpha, 6.0);      // measured 4.95 s
  EXPECT_GE(r.m.settle_h, 0.0);
  EXPECT_LT(r.m.settle_h, 5.0);          // measured 3.80 s
  EXPECT_LT(r.m.final_alpha, 1e-3);
  EXPECT_LT(r.m.final_h, 1e-3);
  EXPECT_LE(r.m.max_abs_beta, c.plant.travel + 1e-12);
  EXPECT_LT(r.m.theta_norm_max, 3.0);    // start 2.18 (= 0.5 sqrt(19)); bounded
  EXPECT_LT(r.m.v2_rel_rise, 1e-3);      // non-increasing within integration error
  EXPECT_LT(r.m.v2_end, 0.5 * r.m.v2_start);
}
INSTANTIATE_TEST_SUITE_P(Scalars, WingU20, ::testing::Values("double", "float", "fixed"));

class WingU15 : public ::testing::TestWithParam<const char*> {};

TEST_P(WingU15, LcoThenSuppression) {
  const ScenarioConfig c = make_config("wing-u15-lco");
  const auto r = run_scenario(c, GetParam(), "");
  print(GetParam(), r.m);
  EXPECT_TRUE(r.m.finite);
  EXPECT_GT(r.m.lco_amp, 0.1);           // measured 0.297 rad
  EXPECT_GT(r.m.lco_freq, 1.0);
  EXPECT_LT(r.m.lco_freq, 20.0);
  EXPECT_GE(r.m.suppress_time, 0.0);
  EXPECT_LT(r.m.suppress_time, 8.0);     // measured 6.2 s
  EXPECT_LT(r.m.final_alpha, 1e-3);
  EXPECT_LE(r.m.max_abs_beta, c.plant.travel + 1e-12);
  EXPECT_LT(r.m.theta_norm_max, 3.0);
  EXPECT_LT(r.m.v2_end, r.m.v2_start);
  // while the flap saturates the designed u_beta is not applied and V2 may rise (measured
  // rise 0.43 of V2(t_on)); after the last saturation it is non-increasing within
  // integration error (measured 1e-4 relative)
  EXPECT_GT(r.m.last_saturation, c.control_on_time);
  if (std::string(GetParam()) == "fixed") {
    // fixed point (Q15.16): V2 is evaluated in double from the fixed controller's filters and
    // estimates; after the last saturation it rises 5.7 % (measured): x~ = T z - xhat carries
    // the filters' rounding floor (xhat = xi0 + sum theta Xi with theta to 1.7e8) and the
    // estimates move by rounding-level steps weighted 1/gamma in V2 -- a monitoring floor,
    // not a loss of regulation (settling and final |alpha| are checked above)
    EXPECT_LT(r.m.v2_rel_rise_unsat, 0.2);
    EXPECT_EQ(r.m.safe_periods, 0);
  } else {
    EXPECT_LT(r.m.v2_rel_rise_unsat, 1e-3);
  }
}
INSTANTIATE_TEST_SUITE_P(Scalars, WingU15, ::testing::Values("double", "float", "fixed"));

// The thesis (3.51) initialises every estimate at 0. Measured: it does not regulate (see
// docs/wing.md). This test records that finding; if it starts to regulate, update the doc.
TEST(WingZeroEstimates, ThesisInitialisationDoesNotRegulate) {
  ScenarioConfig c = make_config("wing-u20");
  c.ctl.ab.initial_fraction = 0.0;
  const auto r = run_scenario(c, "double", "");
  print("zero-init", r.m);
  EXPECT_LT(r.m.settle_alpha, 0.0);
}
