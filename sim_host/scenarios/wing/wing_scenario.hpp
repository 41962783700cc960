// Wing scenarios (thesis 3.51, figs 3.2-3.4): config (serialised whole into scenario.json),
// the lockstep in-process run, and the measured figures.
#pragma once

#include <string>
#include <vector>

#include "fw/control/wing/flutter_controller.hpp"
#include "wing_plant.hpp"

namespace sim::wing {

struct ScenarioConfig {
  std::string name = "wing-u20";
  double U = 20.0;
  double duration = 20.0;        ///< [s]
  double control_on_time = 0.0;  ///< control (flap + update laws) from this time on [s]
  double dt = 1e-3;              ///< loop period [s] (1 kHz)
  double settle_tol = 1e-3;      ///< |alpha| band for the settling time [rad]
  PlantConfig plant{};
  fw::wing::FlutterController<double>::Params ctl{};  ///< gains (cast to the run's scalar)
};

/// wing-u20 / wing-u15-lco with the project's chosen values.
ScenarioConfig make_config(const std::string& name);

/// The thesis's simulation conditions for (3.39): an ideal flap (no servo, no travel and no
/// rate limit: the plant's flap angle is the command) and the thesis's update laws without
/// this project's additions (no adaptation gate, no freeze on saturation, no projection in
/// practice: |thb| <= 1e6). The controller's actuator extension is off (u = beta_d); the
/// travel becomes 1000 rad (a bound inside the int32 µrad command word; a run that reaches
/// it is reported as such) and the node's plausibility ranges of pitch and flap 1000 rad.
void apply_ideal_actuator(ScenarioConfig& c);

/// Loop rate other than the shipped 1 kHz (controller discretisation and plant period; the
/// plant keeps 10 RK4 substeps per period).
void set_loop_rate(ScenarioConfig& c, double rate_hz);

struct Metrics {
  bool ok = false;
  double settle_alpha = -1;   ///< first time after which |alpha| < tol for good [s] (-1: never)
  double settle_h = -1;       ///< same for |h| < 1e-3 m
  double max_abs_beta = 0;    ///< max |flap angle| while control on [rad]
  double max_abs_u = 0;       ///< max |flap command| [rad]
  double max_flap_rate = 0;
  double final_alpha = 0, final_h = 0;  ///< max |.| over the last second
  double lco_amp = 0;         ///< open-loop phase: (max - min)/2 of alpha over [t_on - 3 s, t_on]
  double lco_mean = 0;
  double lco_freq = 0;        ///< [Hz] from upward mean crossings
  double suppress_time = -1;  ///< settle_alpha - control_on_time
  double v2_max_rise = 0;     ///< max over k of V2(k) - min_{j<=k} V2(j) while control on
  double v2_rel_rise = 0;     ///< v2_max_rise / V2(t_on)
  double v2_start = 0, v2_end = 0;
  double last_saturation = -1;    ///< last time the flap command was at the travel limit [s]
  double v2_rel_rise_unsat = 0;   ///< v2 rise (as v2_rel_rise) after last_saturation, relative to V2 there
  double theta_norm_max = 0;  ///< max of the normalised estimate norm
  double thb0_end = 0, thb1_end = 0;  ///< |theta0_bar|, |theta1_bar| at the end of the run
  double max_abs_alpha_on = 0;  ///< max |alpha| while control on [rad]
  double iae_alpha = 0;         ///< integral of |alpha| dt while control on [rad s]
  int safe_periods = 0;
  bool finite = true;
};

struct RunOutput {
  Metrics m;
};

/// Run a scenario in-process (wing_definition.hpp) with scalar "double"|"float"|"fixed";
/// writes DIR/trace.csv, scenario.json, timing.json when out_dir is non-empty.
RunOutput run_scenario(const ScenarioConfig& c, const std::string& scalar, const std::string& out_dir);

/// scenario.json text.
std::string config_json(const ScenarioConfig& c, const std::string& scalar);

}  // namespace sim::wing
