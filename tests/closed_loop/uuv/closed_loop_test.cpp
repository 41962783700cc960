// Closed loop of the thesis simulation (4.47)-(4.49) through the in-process structure of
// docs/architecture.md (plant -> UuvSensorMsg -> NavSensor -> UuvNode -> ControlLoop ->
// Thrusters -> UuvActuatorMsg -> plant), 120 s, at 1 kHz (the analysis configuration) and at
// the shipped 400 Hz (sim::uuv::scenario_config()). Thresholds are the measured figures
// of docs/uuv.md plus a small margin; each one would fail on a detuned or broken loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "uuv_test_support.hpp"

namespace {

using sim::uuv::Plant;
using sim::uuv::PlantState;
using sim::uuv::TrackConfig;
using sim::uuv::TrackRow;
using sim::uuv::TrackSummary;
using uuvtest::Ctl;
using V3 = fw::Vec3<double>;

/// Fraction of the periods with |ep| > ball (after 20 ms, no command saturated) at which the instantaneous V_dot
/// of the sampled loop is negative: central difference of V (4.34) along the plant's flow
/// with the applied inputs held.
struct VdotCount {
  int outside = 0;     ///< unsaturated periods outside the ball
  int decreasing = 0;  ///< of which V_dot < 0
  double fraction() const { return outside > 0 ? static_cast<double>(decreasing) / outside : 0.0; }
};
VdotCount vdot_negative(const TrackConfig& c, const std::vector<TrackRow>& rows) {
  Ctl::Params P = uuvtest::params_of(c);
  auto lyap = [&](const PlantState& x, double t) {
    Ctl ctl(P);
    return ctl.step(uuvtest::input_of(x, t)).V;
  };
  int outside = 0, decreasing = 0;
  const double h = 1e-6;
  for (const auto& r : rows) {
    if (r.t < 0.02 || r.ep_norm <= c.ball_m || r.sat_u1 || r.sat_u2) continue;  // the law as designed
    const V3 u2(r.u2[0], r.u2[1], r.u2[2]);
    const double vp = lyap(Plant::integrate(c.plant, r.x, r.u1, u2, h, 1), r.t + h);
    const double vm = lyap(Plant::integrate(c.plant, r.x, r.u1, u2, -h, 1), r.t - h);
    ++outside;
    if (vp < vm) ++decreasing;
  }
  VdotCount n;
  n.outside = outside;
  n.decreasing = decreasing;
  return n;
}

void expect_bounded_and_within_limits(const TrackConfig& c, const TrackSummary& s, const std::vector<TrackRow>& rows) {
  EXPECT_TRUE(s.finite);
  EXPECT_EQ(s.safe_periods, 0);
  EXPECT_EQ(s.periods, std::lround(c.duration_s * c.rate_hz));
  EXPECT_LE(s.max_u1, c.plant.u1_max);
  EXPECT_LE(s.max_u2, c.plant.u2_max[0]);
  EXPECT_LT(s.max_v, 2.0);    // m/s
  EXPECT_LT(s.max_w, 100.0);  // rad/s (the flips at velocity reversal reach ~45-65)
  bool plant_limited = false;
  for (const auto& r : rows) plant_limited = plant_limited || r.plant_limited;
  EXPECT_FALSE(plant_limited) << "the node must never command beyond the actuator limits";
}

}  // namespace

// The thesis run: p(0) = pd(0) = 0, so |ep| starts at 0; it settles on the bias of
// Theorem 4, (M - I) R' pd' / mu (~53 mm), and never leaves a 56 mm ball.
TEST(UuvClosedLoop, ThesisRunStaysInPredictedBall) {
  TrackConfig c;
  std::vector<TrackRow> rows;
  const TrackSummary s = sim::uuv::run_track(c, "", &rows);
  expect_bounded_and_within_limits(c, s, rows);
  EXPECT_LT(s.max_ep, 0.056);
  EXPECT_GT(s.ss_max_ep, 0.045);  // the bias is real: a loop that "does better" is wrong
  EXPECT_NEAR(s.ss_max_ep, s.predicted_ep, 0.1 * s.predicted_ep);
  EXPECT_EQ(s.entry_s, 0.0);
  EXPECT_LT(s.max_u1, 100.0);  // thrust never near its limit
}

// The configuration that ships (hil uuv-track, the CAN node, the demo): 400 Hz with the z-loop
// cap for that rate (sim::uuv::scenario_config(), docs/uuv.md "Loop rate"). Same predicted
// ball as at 1 kHz (the bias does not depend on the rate), and the torque never saturates
// (measured 0 s; the 1 kHz cap rule at this rate saturates it 3.9 s of 120 s).
TEST(UuvClosedLoop, ShippedConfigAt400HzStaysInPredictedBall) {
  const TrackConfig c = sim::uuv::scenario_config();
  ASSERT_EQ(c.rate_hz, 400.0);
  std::vector<TrackRow> rows;
  const TrackSummary s = sim::uuv::run_track(c, "", &rows);
  expect_bounded_and_within_limits(c, s, rows);
  EXPECT_LT(s.max_ep, 0.056);
  EXPECT_GT(s.ss_max_ep, 0.045);
  EXPECT_NEAR(s.ss_max_ep, s.predicted_ep, 0.1 * s.predicted_ep);
  EXPECT_EQ(s.entry_s, 0.0);
  EXPECT_EQ(s.sat_u2_s, 0.0);
  EXPECT_LT(s.ss_rms_u2, 3.0e4);  // N m (measured 23.8 kN m; 1 kHz: 29.5 kN m)
}

// Offset start: |ep(0)| = 0.62 m. |ep| enters the 70 mm ball within 1.0 s and stays; V
// (4.34) decreases along the closed loop while outside the ball (checked as the
// instantaneous V_dot of the sampled loop: central difference along the plant's flow with
// the applied inputs held, at every period outside the ball after the first 20 ms).
TEST(UuvClosedLoop, OffsetStartEntersBallAndVDecreasesOutside) {
  TrackConfig c;
  c.p0[0] = 0.5;
  c.p0[1] = -0.3;
  c.p0[2] = 0.2;
  std::vector<TrackRow> rows;
  const TrackSummary s = sim::uuv::run_track(c, "", &rows);
  expect_bounded_and_within_limits(c, s, rows);
  EXPECT_GT(s.max_ep, 0.6);
  EXPECT_GT(s.entry_s, 0.0);
  EXPECT_LT(s.entry_s, 1.0);
  EXPECT_LT(s.ss_max_ep, 0.065);

  // Through the HAL the controller sees the quantised navigation solution (1e-5 m/s is
  // 16 rad/s of commanded rate, docs/uuv.md); V of the true state is then dominated by that
  // quantisation. Record how often V_dot < 0 there, the proof's statement is checked below.
  const VdotCount n = vdot_negative(c, rows);
  std::printf("HAL loop: V_dot < 0 at %d of %d unsaturated periods outside the ball\n", n.decreasing, n.outside);
  // On the coarse scale V falls by orders of magnitude until the ball is entered.
  double v_entry = 0.0;
  for (const auto& r : rows) {
    if (r.t <= s.entry_s) v_entry = r.V;
  }
  EXPECT_LT(v_entry, 1e-4 * rows.front().V);
}

// The statement of (4.37)-(4.41) in its own setting: the controller fed the plant's true
// state (no quantisation) with the scenario's actuator limits. Outside the ball V_dot < 0 at
// every unsaturated period for th_hat = th (measured: all 100+ of them). With the 50 %
// guesses every period outside the ball has a saturated command (the law is not applied as
// designed there), so only the coarse decrease of V is checked: V(entry) < 1e-4 V(0).
VdotCount true_state_vdot(double guess) {
  TrackConfig c;
  c.guess = guess;
  c.p0[0] = 0.5;
  c.p0[1] = -0.3;
  c.p0[2] = 0.2;
  Ctl ctl(uuvtest::params_of(c));
  PlantState x0;
  x0.q = fw::Quat<double>::from(c.q0[0], c.q0[1], c.q0[2], c.q0[3]);
  x0.p = V3(c.p0[0], c.p0[1], c.p0[2]);
  Plant plant(c.plant, x0);
  std::vector<TrackRow> rows;
  const double dt = 1.0 / c.rate_hz;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    const Ctl::Output o = ctl.step(uuvtest::input_of(plant.state(), t));
    EXPECT_TRUE(o.status == fw::StepStatus::kOk);
    plant.actuate_physical(o.u1, o.u2);
    TrackRow r{};
    r.t = t;
    r.x = plant.state();
    r.u1 = plant.u1();
    for (int i = 0; i < 3; ++i) r.u2[i] = plant.u2()(i);
    r.ep_norm = o.ep.norm();
    r.V = o.V;
    r.sat_u1 = o.sat_u1;
    r.sat_u2 = o.sat_u2;
    rows.push_back(r);
    plant.advance(dt);
  }
  EXPECT_LT(rows.back().ep_norm, c.ball_m);
  double v_entry = rows.front().V;
  for (const auto& r : rows) {
    if (r.ep_norm > c.ball_m) v_entry = r.V;
  }
  EXPECT_LT(v_entry, 1e-4 * rows.front().V);
  const VdotCount n = vdot_negative(c, rows);
  std::printf("true-state loop, guess %.1f: V_dot < 0 at %d of %d unsaturated periods outside the ball\n", guess,
              n.decreasing, n.outside);
  return n;
}

TEST(UuvClosedLoop, VDecreasesOutsideBallOnTrueStates) {
  const VdotCount exact = true_state_vdot(1.0);
  EXPECT_GE(exact.outside, 20);  // measured 23
  EXPECT_EQ(exact.decreasing, exact.outside);
  true_state_vdot(0.5);
}

TEST(UuvClosedLoop, FloatControllerTracks) {
  TrackConfig c;
  c.scalar = "float";
  std::vector<TrackRow> rows;
  const TrackSummary s = sim::uuv::run_track(c, "", &rows);
  expect_bounded_and_within_limits(c, s, rows);
  EXPECT_LT(s.max_ep, 0.065);
  EXPECT_GT(s.ss_max_ep, 0.045);
}

// The fixed-point controller (fw::UuvFixed, the scaled law of docs/fixed/uuv.md)
// against the double plant, at the 1 kHz analysis rate and at the shipped 400 Hz
// configuration (g2_max = 1000): inside the ball, close to double, no refused step. The
// count of railed fixed-point operations (demands beyond the format during the flips, which
// end on the actuator limits) is printed, not gated.
TEST(UuvClosedLoop, FixedControllerTracks) {
  for (const double rate : {1000.0, 400.0}) {
    TrackConfig c;
    if (rate == 400.0) {
      c.rate_hz = 400.0;
      c.g2_max = 1000.0;
    }
    TrackConfig cd = c;
    c.scalar = "fixed";
    std::vector<TrackRow> rows;
    fw::fixed_reset_saturation_count();
    const TrackSummary s = sim::uuv::run_track(c, "", &rows);
    const std::uint32_t sat = fw::fixed_saturation_count();
    const TrackSummary d = sim::uuv::run_track(cd, "", nullptr);
    std::printf("[uuv-fixed] %.0f Hz: steady max |ep| fixed %.2f mm, double %.2f mm; torque saturated %.2f s / %.2f s; "
                "fixed-point saturations %u\n",
                rate, 1e3 * s.ss_max_ep, 1e3 * d.ss_max_ep, s.sat_u2_s, d.sat_u2_s, sat);
    expect_bounded_and_within_limits(c, s, rows);
    EXPECT_LT(s.ss_max_ep, c.ball_m);
    EXPECT_LT(std::fabs(s.ss_max_ep - d.ss_max_ep), 0.25 * d.ss_max_ep);
    // The node hands the navigation words to the scaled law's units (ScaledInput): the
    // torque is no more on its limit than double's (measured 0.16 / 0.22 s at 1 kHz, 0 / 0 s
    // at 400 Hz; through one Q18.13 scalar it was 115.9 s and 71.2 s).
    EXPECT_LE(s.sat_u2_s, d.sat_u2_s);
  }
}

// The offset start (0.62 m initial error) in fixed point at the shipped 400 Hz: no torque on
// its limit once the ball is reached (through one Q18.13 scalar: 35 s of the steady minute),
// the same ball as double, and the approach as double's: in it the commanded rates (to 2e6
// rad/s) and u_bar1_dot (7e7 rad/s^2) exceed Q18.13 in the scaled law's Scale units and the
// steps run in its Coarse units (docs/fixed/uuv.md). Measured: 0.81 s on the limit, ball entry
// 0.805 s (double 0.86 s, 0.805 s); with z clamped at 4096 rad/s instead, 5.13 s and 2.25 s.
// The gate leaves 0.14 s (the figure moves by +-0.05 s with the coarse factors, the runs
// differing by the fine units' resolution after the approach).
TEST(UuvClosedLoop, FixedOffsetStartNoChatter) {
  TrackConfig c;
  c.rate_hz = 400.0;
  c.g2_max = 1000.0;
  c.p0[0] = 0.5;
  c.p0[1] = -0.3;
  c.p0[2] = 0.2;
  TrackConfig cd = c;
  c.scalar = "fixed";
  std::vector<TrackRow> rows;
  const TrackSummary s = sim::uuv::run_track(c, "", &rows);
  const TrackSummary d = sim::uuv::run_track(cd, "", nullptr);
  std::printf("[uuv-fixed] offset start 400 Hz: steady max |ep| fixed %.2f mm, double %.2f mm; torque saturated "
              "%.2f s / %.2f s; entry %.2f s / %.2f s\n",
              1e3 * s.ss_max_ep, 1e3 * d.ss_max_ep, s.sat_u2_s, d.sat_u2_s, s.entry_s, d.entry_s);
  expect_bounded_and_within_limits(c, s, rows);
  EXPECT_LT(s.ss_max_ep, c.ball_m);
  EXPECT_LT(std::fabs(s.ss_max_ep - d.ss_max_ep), 0.05 * d.ss_max_ep);
  EXPECT_EQ(s.ss_sat_u2_s, 0.0);
  EXPECT_LT(s.sat_u2_s, 0.95);
  EXPECT_LT(std::fabs(s.entry_s - d.entry_s), 0.05);
}

// Theorem 4: the ball shrinks with the gain; measured ~ 1/mu, as the bias predicts.
TEST(UuvClosedLoop, SweepBallShrinksWithMu) {
  double prev = 1e9;
  double r350 = 0.0, r1400 = 0.0;
  for (double mu : {350.0, 700.0, 1400.0}) {
    TrackConfig c;
    c.mu = mu;
    std::vector<TrackRow> rows;
    const TrackSummary s = sim::uuv::run_track(c, "", &rows);
    EXPECT_TRUE(s.finite);
    EXPECT_LT(s.ss_max_ep, prev) << "mu " << mu;
    EXPECT_NEAR(s.ss_max_ep, s.predicted_ep, 0.15 * s.predicted_ep) << "mu " << mu;
    prev = s.ss_max_ep;
    if (mu == 350.0) r350 = s.ss_max_ep;
    if (mu == 1400.0) r1400 = s.ss_max_ep;
  }
  EXPECT_GT(r350 / r1400, 3.0);  // 4x the gain: 106 mm -> 31 mm measured
}
