// The uuv-track scenario as a library call (used by `hil run uuv-track`, `uuv-sweep` and
// the closed-loop tests): the thesis simulation (4.47)-(4.49), run in-process by the UUV's
// scenario definition (sim/uuv/definition.hpp; docs/architecture.md "Scenario structure").
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "fw/app/uuv_config.hpp"
#include "fw/control/uuv/practical.hpp"
#include "fw/control/uuv/robust_tracking.hpp"
#include "hal/uuv_msgs.hpp"
#include "sim/uuv/plant.hpp"

namespace sim::uuv {

struct TrackConfig {
  std::string name = "uuv-track";  ///< scenario name (scenario.json)
  /// Loop rate. The shipped scenario runs at 400 Hz (scenario_config() below): at 1 kHz the
  /// CAN traffic does not fit 50 % of the bus (docs/can.md "Bus load"). The struct default
  /// stays the 1 kHz analysis configuration of the unit tests and the target tables.
  double rate_hz = 1000.0;
  double duration_s = 120.0;
  std::string scalar = "double";
  // Controller (thesis (4.49)); robust bounding-function coefficients (RobustTracking).
  double kr = 600.0, kz = 600.0, mu = 700.0, delta1 = 0.1, eps = 0.001, eps1 = 0.01, eps2 = 0.01;
  double guess = 0.5;           ///< theta_hat = guess x true value (thesis: 50 %)
  double rho1_c[3] = {1.0, 100.0, 100.0};
  double rho2_c[4] = {1.0, 25.0, 90.0, 40.0};
  double g1_max = -1.0;         ///< robust gain caps; < 0: from the rate (0.8/dt - kr)
  double g2_max = -1.0;         ///<                        (0.5 J_min/dt - kz)
  double rho2_ud = 0.0;         ///< |J| bound of the u_bar1_dot mismatch term of rho2 (0: off)
  double tau_v = 0.0, tau_w = 0.0;  ///< low-pass on the measured v, w, s (0: off)
  double tau_p = 0.0;               ///< complementary position filter, s (0: off)
  // Initial condition (4.47), p(0) = v(0) = w(0) = 0.
  double q0[4] = {0.9486, 0.1826, 0.1826, 0.1826};
  double p0[3] = {0.0, 0.0, 0.0};  ///< thesis: p(0) = 0 (inferred); offsets show the ball entry
  PlantParams plant{};
  double ball_m = 0.07;         ///< ball radius whose entry time is reported
  double settle_s = 60.0;       ///< steady-state window starts here
  /// Pass also requires no saturated command and max |w| <= w_gate_radps (practical scenarios);
  /// gate_steady_only: only for t >= settle_s (navigation-noise runs: the start-up offset of
  /// the navigation bias may bind the torque).
  bool gate_limits = false;
  bool gate_steady_only = false;
  double w_gate_radps = 0.0;
};

struct TrackRow {
  double t;
  PlantState x;
  double pd[3];
  double u1;          ///< applied thrust
  double u2[3];       ///< applied torques
  double ep[3], r[3], z[3];
  double ep_norm, V, rho1, rho2;
  double u1_cmd, u2_cmd[3];  ///< controller output before saturation
  double ubar1[3], ubar1_dot[3];
  bool sat_u1, sat_u2, plant_limited, safe;
  int reason;
};

struct TrackSummary {
  bool finite = true;
  double ball_m = 0.0;            ///< configured ball
  double entry_s = -1.0;          ///< first t after which |ep| <= ball_m for good (-1: never)
  double ss_max_ep = 0.0;         ///< max |ep| for t >= settle_s (measured radius)
  double ss_rms_ep = 0.0;
  double predicted_ep = 0.0;      ///< max over t >= settle_s of |(M - I) R' pd'| / mu
  double max_ep = 0.0;
  double max_u1 = 0.0, max_u2 = 0.0;            ///< applied
  double max_u1_cmd = 0.0, max_u2_cmd = 0.0;    ///< requested
  double ss_max_u1 = 0.0, ss_max_u2 = 0.0;      ///< applied, t >= settle_s
  double ss_rms_u2 = 0.0;                       ///< rms |u2|, t >= settle_s
  double ss_rms_u1 = 0.0;                       ///< rms u1, t >= settle_s
  double ss_rms_w = 0.0, ss_max_w = 0.0;        ///< rms and max |w|, t >= settle_s
  double ss_sign_changes_hz = 0.0;  ///< torque sign changes per second, t >= settle_s (max over axes)
  double ss_sat_u2_s = 0.0;         ///< time with a saturated torque, t >= settle_s
  double ss_reversals_hz = 0.0;     ///< torque reversals between -1 and +1 N m per second, t >= settle_s (max over axes)
  double predicted_ep_delta = 0.0;  ///< max over t >= settle_s of |(M - I) R' pd' + delta| / mu
  double ss_u2_over100_s = 0.0;                 ///< time with max |u2_i| > 100 N m, t >= settle_s
  double sat_u1_s = 0.0, sat_u2_s = 0.0;        ///< time with a saturated command
  double last_sat_s = 0.0;                      ///< last instant any command saturated
  double max_v = 0.0, max_w = 0.0;
  double v_increase_outside = 0.0;  ///< max V(k+1)-V(k) over periods with |ep| > ball_m, t >= 1 s
  long safe_periods = 0;
  long periods = 0;
};

/// uuv-track as shipped (`hil run uuv-track`, uuv-sweep, the CAN node, the demo): the node's
/// rate and z-loop robust-gain cap are the firmware's (fw/app/uuv_config.hpp: 400 Hz, the
/// rate whose CAN traffic fits 50 % of a 1 Mbit/s bus; g2_max = 1000, docs/uuv.md "Loop
/// rate"). g1_max stays the rate rule (0.8/dt - kr = 0 at 400 Hz, uuv_config::kG1Max), so a
/// `rate=` option rescales it; tests/unit/uuv/uuv_config_test.cpp checks that the parameters
/// derived here equal uuv_config::track_params.
inline TrackConfig scenario_config() {
  TrackConfig c;
  c.rate_hz = fw::app::uuv_config::kRateHz;
  c.g2_max = fw::app::uuv_config::kG2Max;
  return c;
}

/// The practical configuration (fw/control/uuv/practical.hpp) on the real vehicle's
/// actuator limits (vehicle_params()), at the node's 400 Hz: scenario uuv-practical.
inline TrackConfig practical_config() {
  namespace pr = fw::uuv::practical;
  TrackConfig c;
  c.name = "uuv-practical";
  c.rate_hz = 1e6 / static_cast<double>(hal::kUuvPeriodUs);
  c.kr = pr::kKr;
  c.kz = pr::kKz;
  c.mu = pr::kMu;
  c.delta1 = pr::kDelta1;
  c.eps = pr::kEps;
  c.eps1 = pr::kEps1;
  c.eps2 = pr::kEps2;
  c.g1_max = pr::kG1Max;
  c.g2_max = pr::kG2Max;
  c.tau_v = pr::kTauV;
  c.tau_w = pr::kTauW;
  c.tau_p = pr::kTauP;
  c.plant = vehicle_params();
  c.ball_m = pr::kBallM;
  c.gate_limits = true;
  c.w_gate_radps = pr::kRateBoundRadps;
  return c;
}

/// Navigation solution of a DVL-aided INS at the node's rate (docs/uuv.md "Navigation noise"):
/// white noise and constant biases on p, v, w and the attitude.
inline void set_dvl_ins_noise(PlantParams& p) {
  p.sigma_p = 0.005;
  p.sigma_v = 0.003;
  p.sigma_w = 5e-4;
  p.sigma_q = 1e-4;
  const double bp[3] = {0.05, -0.05, 0.02}, bv[3] = {0.002, -0.001, 0.001}, bw[3] = {5e-5, -5e-5, 5e-5},
               ba[3] = {3.5e-4, -3.5e-4, 1.75e-3};
  for (int i = 0; i < 3; ++i) {
    p.bias_p[i] = bp[i];
    p.bias_v[i] = bv[i];
    p.bias_w[i] = bw[i];
    p.bias_att[i] = ba[i];
  }
}

/// Position from acoustic fixes at `hz` (sigma 5 cm) with dead reckoning in between, on top
/// of the DVL/INS noise (no continuous position measurement).
inline void set_position_fixes(PlantParams& p, double hz) {
  set_dvl_ins_noise(p);
  p.sigma_p = 0.0;
  p.fix_rate_hz = hz;
  p.sigma_fix = 0.05;
}

/// The controller parameters of a scenario configuration (thesis gains, 50 % guesses of the
/// plant's h, g, J, the sampled-data caps of the robust gains, the period 1 / rate_hz), for
/// any controller scalar. One definition for the in-process runner, the CAN node and the tests.
template <typename S>
inline typename fw::uuv::RobustTracking<S>::Params controller_params(const TrackConfig& c) {
  typename fw::uuv::RobustTracking<S>::Params p;
  p.dt = S(1.0 / c.rate_hz);
  p.kr = S(c.kr);
  p.kz = S(c.kz);
  p.mu = S(c.mu);
  p.delta1 = S(c.delta1);
  p.eps = S(c.eps);
  p.eps1 = S(c.eps1);
  p.eps2 = S(c.eps2);
  for (int i = 0; i < 3; ++i) {
    p.m[i] = S(c.plant.m[i]);
    p.j[i] = S(c.plant.j[i]);
    p.u2_max[i] = S(c.plant.u2_max[i]);
  }
  p.u1_max = S(c.plant.u1_max);
  for (int i = 0; i < 6; ++i) {
    p.th1_hat[i] = S(c.guess * c.plant.h[i]);
    p.th2_hat[i] = S(c.guess * c.plant.g[i]);
  }
  for (int i = 0; i < 3; ++i) p.th2_hat[6 + i] = S(c.guess * c.plant.j[i]);
  // Sampled-data caps of the robust gains (RobustTracking header): scale with the rate.
  const double jmin = std::min({c.plant.j[0], c.plant.j[1], c.plant.j[2]});
  p.g1_max = S(c.g1_max >= 0.0 ? c.g1_max : std::max(0.0, 0.8 * c.rate_hz - c.kr));
  p.g2_max = S(c.g2_max >= 0.0 ? c.g2_max : std::max(0.0, 0.5 * jmin * c.rate_hz - c.kz));
  for (int i = 0; i < 3; ++i) p.rho1_c[i] = S(c.rho1_c[i]);
  for (int i = 0; i < 4; ++i) p.rho2_c[i] = S(c.rho2_c[i]);
  p.rho2_ud = S(c.rho2_ud);
  p.tau_v = S(c.tau_v);
  p.tau_w = S(c.tau_w);
  p.tau_p = S(c.tau_p);
  return p;
}

/// Run the scenario; write DIR/trace.csv + DIR/scenario.json if out_dir is non-empty;
/// `rows` (optional) receives every period.
TrackSummary run_track(const TrackConfig& cfg, const std::string& out_dir, std::vector<TrackRow>* rows = nullptr);

/// Apply `key=value` options (rate, mu, kr, kz, delta1, eps1, eps2, guess, ball, settle,
/// u1max, u2max, substeps, noise (0/1: the noisy navigation model of docs/uuv.md), ...; docs/uuv.md).
/// An unknown option or a value outside its range (non-finite, negative gain, rate <= 0, ...)
/// throws sim::cli::BadArgument with one line.
void apply_options(TrackConfig& cfg, const std::vector<std::string>& kv);

}  // namespace sim::uuv
