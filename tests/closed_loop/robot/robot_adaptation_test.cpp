// Does the adaptation matter? The shipped adaptation scenarios (robot-vfc-adapt,
// robot-nf-adapt) run with the update law on and with θ̂ frozen at θ̂(0); these tests assert
// the measured difference (docs/robot.md "Does the adaptation matter") with a margin, and
// that the frozen run really keeps θ̂ = θ̂(0). If the update law were disconnected (both
// runs identical) or had the wrong sign (estimates run away), they fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sim/robot/scenario.hpp"

namespace {
double at(const sim::robot::Metrics& m, const std::string& k) { return m.values.at(k); }
}  // namespace

// VFC from the shipped estimates θ̂1(0) = [0.5, -0.5, 0.5, 5, 5]: with adaptation the RMS
// contour error and RMS |η1| over the last 10 s are below half of the frozen run's
// (measured: 0.707 vs 2.586 mm, 0.0229 vs 0.0862 rad/s).
TEST(RobotAdaptation, VfcAdaptationHalvesContourAndFieldError) {
  const sim::robot::ScenarioConfig cfg = sim::robot::vfc_adapt_config();
  const sim::robot::Metrics m = sim::robot::run_with_frozen<double>(cfg, "");
  std::printf("%s\n", m.headline.c_str());
  const double c_on = at(m, "contour_err_rms_last_window_m"), c_off = at(m, "frozen_contour_err_rms_last_window_m");
  const double e_on = at(m, "eta1_rms_last_window_rad_s"), e_off = at(m, "frozen_eta1_rms_last_window_rad_s");
  std::printf("contour rms on %.4g off %.4g m; eta1 rms on %.4g off %.4g rad/s\n", c_on, c_off, e_on, e_off);
  EXPECT_TRUE(m.ok);
  EXPECT_LT(c_on, 0.5 * c_off);
  EXPECT_LT(e_on, 0.5 * e_off);
  EXPECT_LT(at(m, "contour_err_max_last_window_m"), 0.5 * at(m, "frozen_contour_err_max_last_window_m"));
  for (int i = 0; i < 5; ++i) {
    const std::string n = std::to_string(i + 1);
    EXPECT_EQ(at(m, "frozen_theta_hat" + n + "_min"), cfg.node.vfc.theta0[i]);
    EXPECT_EQ(at(m, "frozen_theta_hat" + n + "_max"), cfg.node.vfc.theta0[i]);
    EXPECT_LT(std::fabs(at(m, "theta_hat" + n + "_end")), 20.0);
  }
  // The estimates move toward the plant: p2 from -0.5 toward +0.469, fd1 from 5 toward 6.8.
  EXPECT_GT(at(m, "theta_hat2_end"), -0.3);
  EXPECT_GT(at(m, "theta_hat4_end"), 5.3);
}

// NF from θ̂2(0) = θ/2 ((2.44) holds, V2(0) = 0.958): both runs reach x* and keep the same
// clearance (the equilibrium x* does not depend on θ̂, Y2(q, 0) θ̃ = 0); adaptation reaches the
// 1 mm ball at least 0.2 s earlier (measured 1.28 vs 1.64 s). 5 s of the 20 s scenario.
TEST(RobotAdaptation, NfAdaptationReachesGoalEarlier) {
  sim::robot::ScenarioConfig cfg = sim::robot::nf_adapt_config();
  cfg.duration_s = 5.0;
  const sim::robot::Metrics m = sim::robot::run_with_frozen<double>(cfg, "");
  std::printf("%s\n", m.headline.c_str());
  EXPECT_TRUE(m.ok);
  EXPECT_LT(at(m, "condition_2_44_value"), 1.0);
  EXPECT_GT(at(m, "condition_2_44_value"), 0.9);
  const double t_on = at(m, "t_reach_goal_s"), t_off = at(m, "frozen_t_reach_goal_s");
  ASSERT_GT(t_on, 0.0);
  ASSERT_GT(t_off, 0.0);
  EXPECT_LT(t_on, t_off - 0.2);
  EXPECT_LT(at(m, "final_error_m"), 1e-3);
  EXPECT_LT(at(m, "frozen_final_error_m"), 1e-3);
  EXPECT_GT(at(m, "min_clearance_m"), 0.01);
  for (int i = 0; i < 5; ++i) {
    const std::string n = std::to_string(i + 1);
    EXPECT_EQ(at(m, "frozen_theta_hat" + n + "_min"), cfg.node.nf.theta0[i]);
    EXPECT_EQ(at(m, "frozen_theta_hat" + n + "_max"), cfg.node.nf.theta0[i]);
  }
}
