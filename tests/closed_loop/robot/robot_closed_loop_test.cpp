// Closed loops of thesis chapter 2 with stated thresholds.
//  1. The scenarios exactly as `hil run robot-vfc|robot-nf` runs them (plant with 4096-count
//     encoders, filtered backward-difference velocity, torque limits, node + ControlLoop),
//     double and float controller.
//  2. The Lyapunov functions with ideal sensing (controller fed the plant's true q, q̇, no
//     torque limits): V1 (2.21) and V2 (2.36) are non-increasing up to the discretisation
//     error of the 1 kHz zero-order hold + trapezoid, which shrinks with dt.
//  3. The simulator's dynamics equal the firmware's model at the true parameters.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/core/fixed_formats.hpp"
#include "sim/robot/plant.hpp"
#include "sim/robot/scenario.hpp"

namespace {
using D2 = fw::Vec2<double>;
constexpr double kPi = 3.14159265358979323846;

const sim::robot::Metrics& vfc_metrics(bool use_float) {
  static const sim::robot::Metrics d = sim::robot::run_scenario<double>(sim::robot::vfc_config(), "");
  static const sim::robot::Metrics f = sim::robot::run_scenario<float>(sim::robot::vfc_config(), "");
  return use_float ? f : d;
}
const sim::robot::Metrics& nf_metrics(bool use_float) {
  static const sim::robot::Metrics d = sim::robot::run_scenario<double>(sim::robot::nf_config(), "");
  static const sim::robot::Metrics f = sim::robot::run_scenario<float>(sim::robot::nf_config(), "");
  return use_float ? f : d;
}

void check_vfc(const sim::robot::Metrics& m) {
  const auto& v = m.values;
  std::printf("%s\n", m.headline.c_str());
  EXPECT_TRUE(m.ok);
  // The end effector reaches the contour (within 5 mm) in the first 2 s and stays on it:
  // max |‖x − xc‖ − r0| over the last 10 s below 5 mm.
  EXPECT_GE(v.at("t_reach_contour_5mm_s"), 0.0);
  EXPECT_LT(v.at("t_reach_contour_5mm_s"), 2.0);
  EXPECT_LT(v.at("contour_err_max_last_window_m"), 5e-3);
  // It circulates: lap time within 10 % of 2π r0 / c0 = 5.03 s, at least 5 laps in 30 s.
  EXPECT_NEAR(v.at("lap_time_s"), 2.0 * kPi * 0.2 / 0.25, 0.5);
  EXPECT_GT(v.at("laps_total"), 5.0);
  // η1 → 0 (true η1 = q̇ − ϑ(q)): below 0.2 rad/s over the last 10 s (quantised encoders).
  EXPECT_LT(v.at("eta1_abs_max_last_window_rad_s"), 0.2);
  EXPECT_LT(v.at("eta1_abs_max_all_rad_s"), 3.0);
  // Estimates bounded.
  for (int i = 1; i <= 5; ++i) {
    EXPECT_LT(std::fabs(v.at("theta_hat" + std::to_string(i) + "_min")), 20.0);
    EXPECT_LT(std::fabs(v.at("theta_hat" + std::to_string(i) + "_max")), 20.0);
  }
  // V1 decreases overall (its per-step rises come from quantisation and the velocity filter).
  EXPECT_LT(v.at("V_end"), 0.6 * v.at("V0"));
  EXPECT_EQ(v.at("safe_periods"), 0.0);
}

void check_nf(const sim::robot::Metrics& m) {
  const auto& v = m.values;
  std::printf("%s\n", m.headline.c_str());
  EXPECT_TRUE(m.ok);
  EXPECT_LT(v.at("final_error_m"), 1e-3);  // x → x*
  EXPECT_GE(v.at("t_reach_goal_s"), 0.0);
  EXPECT_LT(v.at("t_reach_goal_s"), 3.0);
  EXPECT_GT(v.at("min_clearance_m"), 0.01);            // never within 10 mm of an obstacle or the boundary
  EXPECT_GT(v.at("min_workspace_clearance_m"), 0.01);  // workspace respected
  EXPECT_LT(v.at("condition_2_44_value"), 1.0);        // (2.44) holds at t = 0
  EXPECT_LT(v.at("V_end"), v.at("V0"));
  EXPECT_LT(v.at("V_max_rise_per_step"), 1e-5);  // V2 non-increasing up to quantisation effects
  EXPECT_EQ(v.at("safe_periods"), 0.0);
}
}  // namespace

TEST(RobotVfcClosedLoop, ScenarioDouble) { check_vfc(vfc_metrics(false)); }
TEST(RobotVfcClosedLoop, ScenarioFloat) { check_vfc(vfc_metrics(true)); }
TEST(RobotNfClosedLoop, ScenarioDouble) { check_nf(nf_metrics(false)); }
TEST(RobotNfClosedLoop, ScenarioFloat) { check_nf(nf_metrics(true)); }

namespace {
struct LyapunovRun {
  double v0 = 0.0, v_end = 0.0, max_rise = 0.0;
  std::array<double, 2> x_end{0.0, 0.0};
};

/// Controller on the plant's true state, no limits, ZOH at dt for T seconds.
template <class Ctrl>
LyapunovRun lyapunov_run(const sim::robot::ScenarioConfig& cfg, const typename Ctrl::Params& p, double dt, double t_end) {
  sim::robot::PlantParams pp = cfg.plant;
  pp.tau_max1 = pp.tau_max2 = 1e9;
  sim::robot::Plant plant(pp);
  plant.reset(cfg.q0);
  typename Ctrl::Params pc = p;
  pc.dt = dt;
  Ctrl c(pc);
  const auto ta = plant.theta();
  fw::robot::Theta<double> th;
  for (int i = 0; i < 5; ++i) th(i) = ta[static_cast<std::size_t>(i)];
  LyapunovRun r;
  double prev = 0.0;
  const long n = std::lround(t_end / dt);
  for (long k = 0; k <= n; ++k) {
    const D2 q(plant.q()[0], plant.q()[1]), qd(plant.qd()[0], plant.qd()[1]);
    const auto o = c.step({q, qd});
    EXPECT_EQ(o.status, fw::robot::Status::kOk);
    const double v = c.lyapunov(q, qd, th);  // θ̂ after this period's update (the one applied)
    if (k == 0) r.v0 = v;
    if (k > 0) r.max_rise = std::max(r.max_rise, v - prev);
    prev = v;
    hal::RobotActuatorMsg cmd;
    for (int i = 0; i < 2; ++i) cmd.torque_mNm[i] = static_cast<std::int32_t>(std::lround(o.tau(i) * 1e3));
    plant.actuate(cmd);
    plant.advance(dt);
  }
  r.v_end = prev;
  r.x_end = plant.x();
  return r;
}
}  // namespace

// V̇1 = −η1ᵀ(K + ρ‖∂V/∂q‖²)η1 ≤ 0 (2.23): sampled at 1 kHz the per-step rise is a
// discretisation effect: tiny against V1(0), and it shrinks when dt does.
TEST(RobotVfcClosedLoop, LyapunovV1NonIncreasingWithIdealSensing) {
  using Vfc = fw::robot::AdaptiveVelocityField<double>;
  const auto cfg = sim::robot::vfc_config();
  const LyapunovRun a = lyapunov_run<Vfc>(cfg, cfg.node.vfc, 1e-3, 10.0);
  const LyapunovRun b = lyapunov_run<Vfc>(cfg, cfg.node.vfc, 2.5e-4, 10.0);
  std::printf("V1: %.6g -> %.6g, max rise/step %.3g (dt 1 ms), %.3g (dt 0.25 ms)\n", a.v0, a.v_end, a.max_rise,
              b.max_rise);
  EXPECT_LT(a.v_end, 0.8 * a.v0);  // θ̃ need not vanish (no persistent excitation): V1 plateaus
  EXPECT_LT(a.max_rise, 1e-4 * a.v0);
  EXPECT_LT(b.max_rise, 0.3 * a.max_rise + 1e-15);
}

// V̇2 ≤ −½‖∇φ‖² − (γk − ½)‖ηs‖² (2.38): same check for the NF controller; and x → x*.
TEST(RobotNfClosedLoop, LyapunovV2NonIncreasingWithIdealSensing) {
  using Nf = fw::robot::AdaptiveNavigation<double>;
  const auto cfg = sim::robot::nf_config();
  const LyapunovRun a = lyapunov_run<Nf>(cfg, cfg.node.nf, 1e-3, 5.0);
  const LyapunovRun b = lyapunov_run<Nf>(cfg, cfg.node.nf, 2.5e-4, 5.0);
  std::printf("V2: %.6g -> %.6g, max rise/step %.3g (dt 1 ms), %.3g (dt 0.25 ms); goal error %.3g m\n", a.v0,
              a.v_end, a.max_rise, b.max_rise, std::hypot(a.x_end[0] - cfg.node.nf.world.goal1, a.x_end[1] - cfg.node.nf.world.goal2));
  EXPECT_LT(a.v_end, 0.2 * a.v0);
  EXPECT_LT(a.max_rise, 1e-6 * a.v0);
  EXPECT_LT(b.max_rise, 0.3 * a.max_rise + 1e-15);
  EXPECT_LT(std::hypot(a.x_end[0] - cfg.node.nf.world.goal1, a.x_end[1] - cfg.node.nf.world.goal2), 1e-4);
}

// The plant's Lagrangian dynamics equal the firmware model (2.45)-(2.47) at the true θ.
TEST(RobotPlant, DynamicsMatchFirmwareModel) {
  const sim::robot::Plant plant;
  const auto ta = plant.theta();
  fw::robot::Theta<double> th;
  for (int i = 0; i < 5; ++i) th(i) = ta[static_cast<std::size_t>(i)];
  for (int n = 0; n < 100; ++n) {
    const double a = 0.37 * n;
    const D2 q(std::sin(a), 2.0 * std::cos(1.3 * a)), qd(3.0 * std::cos(a), -2.0 * std::sin(0.7 * a)),
        tau(10.0 * std::sin(2.1 * a), 5.0 * std::cos(a));
    D2 qdd;
    ASSERT_TRUE(fw::robot::forward_dynamics(th, q, qd, tau, qdd));
    const auto p = plant.accel({q(0), q(1)}, {qd(0), qd(1)}, {tau(0), tau(1)});
    EXPECT_NEAR(p[0], qdd(0), 1e-10 * (1.0 + std::fabs(qdd(0))));
    EXPECT_NEAR(p[1], qdd(1), 1e-10 * (1.0 + std::fabs(qdd(1))));
  }
  // Encoder quantisation: 4096 counts per revolution, nearest count.
  sim::robot::Plant pl;
  pl.reset({2.0 * kPi / 4096.0 * 10.4, -2.0 * kPi / 4096.0 * 3.6});
  const hal::RobotSensorMsg m = pl.sense();
  EXPECT_EQ(m.encoder_counts[0], 10);
  EXPECT_EQ(m.encoder_counts[1], -4);
  // Torque limits.
  hal::RobotActuatorMsg cmd;
  cmd.torque_mNm[0] = 100000;
  cmd.torque_mNm[1] = -100000;
  pl.actuate(cmd);
  EXPECT_EQ(pl.tau()[0], pl.params().tau_max1);
  EXPECT_EQ(pl.tau()[1], -pl.params().tau_max2);
}

// scenario.json names the controller scalar the run used, for each of the three.
TEST(RobotScenario, ScenarioJsonNamesTheScalarOfTheRun) {
  const std::string base = (std::filesystem::temp_directory_path() / "robot_scenario_scalar").string();
  std::filesystem::remove_all(base);
  auto cfg = sim::robot::vfc_config();
  cfg.duration_s = 0.01;
  sim::robot::run_scenario<double>(cfg, base + "/double");
  sim::robot::run_scenario<float>(cfg, base + "/float");
  sim::robot::run_scenario<fw::RobotFixed>(cfg, base + "/fixed");
  for (const char* scalar : {"double", "float", "fixed"}) {
    std::ifstream j(base + "/" + scalar + "/scenario.json");
    const std::string js((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
    EXPECT_NE(js.find(std::string("\"scalar\": \"") + scalar + "\""), std::string::npos) << scalar << ": " << js.substr(0, 80);
  }
}

// The scenario writes trace.csv (header + one row per period, true state and applied input)
// and scenario.json with the true plant parameters and the NF goal.
TEST(RobotScenario, WritesTraceAndConfig) {
  const std::string dir = (std::filesystem::temp_directory_path() / "robot_scenario_test").string();
  std::filesystem::remove_all(dir);
  auto cfg = sim::robot::nf_config();
  cfg.duration_s = 0.5;
  sim::robot::run_scenario<float>(cfg, dir);
  std::ifstream t(dir + "/trace.csv");
  std::string header, line;
  std::getline(t, header);
  EXPECT_EQ(header.rfind("t,q1,q2,qd1,qd2,tau1,tau2,x1,x2,", 0), 0U);
  for (const char* col : {"th1", "th5", "eta1", "V", "phi", "safe", "clearance"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  while (std::getline(t, line)) ++rows;
  EXPECT_EQ(rows, 501);
  std::ifstream j(dir + "/scenario.json");
  const std::string js((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"p1_true\"", "\"p2_true\"", "\"p3_true\"", "\"goal_m\"", "\"substeps\"", "\"theta0\"",
                          "\"obstacle_cx_m\"", "\"velocity_wn_rad_s\"", "\"adapt\"", "\"gradient_V\"",
                          "\"payload_kg\"", "\"compare_frozen\""})
    EXPECT_NE(js.find(key), std::string::npos) << key;
}
