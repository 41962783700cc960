// Wing scenarios and analysis for the hil runner.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "registry.hpp"
#include "run_support.hpp"
#include "wing_analysis.hpp"
#include "wing_scenario.hpp"

namespace sim::wing {

namespace {

void apply_options(ScenarioConfig& c, const hil::RunOptions& o) {
  if (o.duration_s > 0) c.duration = o.duration_s;
  for (const auto& kv : o.extra) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "init-fraction") c.ctl.ab.initial_fraction = std::stod(v);
    else if (k == "rate-hz") {
      set_loop_rate(c, std::stod(v));
    } else if (k == "ideal") {
      if (v != "0") apply_ideal_actuator(c);
    } else if (k == "law") {
      c.ctl.ab.law = v == "normalised" ? fw::wing::UpdateLaw::kNormalisedGradient : fw::wing::UpdateLaw::kThesisGradient;
    } else if (k == "nu") {
      c.ctl.ab.nu = std::stod(v);
    } else if (k == "theta-min") {
      c.ctl.ab.theta_bar_min = std::stod(v);
    } else if (k == "theta-max") {
      c.ctl.ab.theta_bar_max = std::stod(v);
    } else if (k == "gamma1") {
      c.ctl.ab.gamma1 = std::stod(v);
    } else if (k == "gamma2") {
      c.ctl.ab.gamma2 = std::stod(v);
    }
    else if (k == "actuator") {
      c.ctl.act.mode = v == "cascade" ? fw::wing::ActuatorMode::kCascade
                       : v == "none"  ? fw::wing::ActuatorMode::kNone
                                      : fw::wing::ActuatorMode::kInterconnected;
    } else if (k == "gamma") {
      c.ctl.ab.gamma1 = std::stod(v);
      c.ctl.ab.gamma2 = std::stod(v);
    } else if (k == "servo") {
      c.plant.servo = v != "0";
    } else if (k == "freeze") {
      c.ctl.freeze_on_saturation = v != "0";
    } else if (k == "servo-wn") {
      c.plant.servo_wn = std::stod(v);
      c.ctl.act.p1 = c.plant.p1();
      c.ctl.act.p2 = c.plant.p2();
    } else if (k == "freeze-e2") {
      c.ctl.ab.adapt_e2_max = std::stod(v);
    } else if (k == "ku") {
      c.ctl.act.ku = std::stod(v);
    } else if (k == "lambda") {
      c.ctl.act.lambda = std::stod(v);
    } else if (k == "d22") {
      c.ctl.ab.d22 = std::stod(v);
    } else if (k == "c22") {
      c.ctl.ab.c22 = std::stod(v);
    } else if (k == "c11") {
      c.ctl.ab.c11 = std::stod(v);
    } else if (k == "lambda-e2") {
      c.ctl.act.lambda_e2 = std::stod(v);
    } else if (k == "wf") {
      c.ctl.act.wf = std::stod(v);
    } else if (k == "filter-pole") {
      c.ctl.ab.filter_pole = std::stod(v);
    } else {
      std::fprintf(stderr, "wing: unknown option --%s (see docs/wing.md)\n", kv.c_str());
    }
  }
}

hil::RunResult result_of(const ScenarioConfig& c, const Metrics& m);

hil::RunResult run_named(const std::string& name, const hil::RunOptions& o) {
  ScenarioConfig c = make_config(name);
  apply_options(c, o);
  const RunOutput r = run_scenario(c, o.scalar, o.out_dir);
  hil::make_plots("plot_wing.py", o.out_dir, o);
  return result_of(c, r.m);
}

hil::RunResult result_of(const ScenarioConfig& c, const Metrics& m) {
  hil::RunResult res;
  res.ok = m.ok;
  char buf[256];
  // A settling time below 0 means the run never settled: said as "never".
  auto when = [](const char* pre, double t) {
    char w[48];
    if (t < 0) std::snprintf(w, sizeof w, "never");
    else std::snprintf(w, sizeof w, "%s %.2f s", pre, t);
    return std::string(w);
  };
  if (c.control_on_time > 0) {
    std::snprintf(buf, sizeof buf, "LCO %.3f rad @ %.2f Hz; suppressed to |alpha|<%.0e %s, max|beta| %.3f rad",
                  m.lco_amp, m.lco_freq, c.settle_tol, when("in", m.suppress_time).c_str(), m.max_abs_beta);
  } else {
    std::snprintf(buf, sizeof buf, "|alpha|<%.0e %s, |h|<1e-3 %s, max|beta| %.3f rad", c.settle_tol,
                  when("after", m.settle_alpha).c_str(), when("after", m.settle_h).c_str(), m.max_abs_beta);
  }
  res.headline = buf;
  res.metrics = {{"settle_alpha_s", m.settle_alpha}, {"settle_h_s", m.settle_h},
                 {"max_abs_beta_rad", m.max_abs_beta}, {"max_abs_u_rad", m.max_abs_u},
                 {"max_flap_rate_rad_s", m.max_flap_rate}, {"final_alpha_rad", m.final_alpha},
                 {"final_h_m", m.final_h}, {"lco_amplitude_rad", m.lco_amp}, {"lco_mean_rad", m.lco_mean},
                 {"lco_frequency_hz", m.lco_freq}, {"suppression_time_s", m.suppress_time},
                 {"v2_start", m.v2_start}, {"v2_end", m.v2_end}, {"v2_max_rise", m.v2_max_rise},
                 {"v2_rel_rise", m.v2_rel_rise},
                 {"last_saturation_s", m.last_saturation}, {"v2_rel_rise_after_last_saturation", m.v2_rel_rise_unsat}, {"theta_norm_max", m.theta_norm_max},
                 {"theta_bar0_norm_end", m.thb0_end}, {"theta_bar1_norm_end", m.thb1_end},
                 {"max_abs_alpha_on_rad", m.max_abs_alpha_on}, {"iae_alpha_rad_s", m.iae_alpha},
                 {"safe_periods", static_cast<double>(m.safe_periods)}};
  return res;
}

/// One side-by-side scenario: the same base scenario run once per variant, each into
/// DIR/<label>/ (trace.csv, scenario.json, plots), plus DIR/wing_compare.png.
struct Variant {
  std::string label;
  void (*apply)(ScenarioConfig&);
};

hil::RunResult run_compare(const std::string& base, double duration, void (*common)(ScenarioConfig&),
                           const std::vector<Variant>& vs, const hil::RunOptions& o) {
  hil::RunResult all;
  all.ok = true;
  std::string head;
  for (const auto& v : vs) {
    ScenarioConfig c = make_config(base);
    c.duration = duration;
    common(c);
    v.apply(c);
    c.name = base + "/" + v.label;
    apply_options(c, o);
    const std::string dir = o.out_dir + "/" + v.label;
    std::filesystem::create_directories(dir);
    const RunOutput r = run_scenario(c, o.scalar, dir);
    const hil::RunResult one = result_of(c, r.m);
    all.ok = all.ok && r.m.finite;  // a comparison passes when every variant ran to the end finite
    head += (head.empty() ? "" : "; ") + v.label + ": " + one.headline;
    for (const auto& kv : one.metrics) all.metrics[v.label + "." + kv.first] = kv.second;
  }
  hil::make_plots("plot_wing.py", o.out_dir, o);
  all.headline = head;
  return all;
}

void zero_estimates(ScenarioConfig& c) { c.ctl.ab.initial_fraction = 0.0; }
void forty_percent(ScenarioConfig& c) { c.ctl.ab.initial_fraction = 0.4; }
void thesis_law(ScenarioConfig&) {}
void known_sign_box(ScenarioConfig& c) { c.ctl.ab.theta_bar_min = 0.5; }
void adaptive(ScenarioConfig&) {}
void frozen(ScenarioConfig& c) {
  c.ctl.ab.gamma1 = 0.0;
  c.ctl.ab.gamma2 = 0.0;
}

}  // namespace

void register_scenarios(hil::Registry& reg) {
  reg.add({"wing-u20", "wing", "U = 20 m/s, control on at t = 0, alpha(0) = 0.1 rad (thesis fig 3.2)",
           [](const hil::RunOptions& o) { return run_named("wing-u20", o); }});
  reg.add({"wing-u15-lco", "wing", "U = 15 m/s, open loop 15 s (LCO), then control (figs 3.3-3.4)",
           [](const hil::RunOptions& o) { return run_named("wing-u15-lco", o); }});
  reg.add({"wing-u20-zero-box", "wing",
           "U = 20, zero initial estimates (3.51), shipped actuator: thesis law vs known-sign box 0.5..4 (side by side)",
           [](const hil::RunOptions& o) {
             return run_compare("wing-u20", 20.0, zero_estimates, {{"thesis", thesis_law}, {"box", known_sign_box}}, o);
           }});
  reg.add({"wing-u15-zero-box", "wing",
           "U = 15 LCO switch-on, zero initial estimates, shipped actuator: thesis law vs known-sign box (side by side)",
           [](const hil::RunOptions& o) {
             return run_compare("wing-u15-lco", 40.0, zero_estimates, {{"thesis", thesis_law}, {"box", known_sign_box}}, o);
           }});
  reg.add({"wing-u20-adapt40", "wing",
           "U = 20, estimates at 40 % of nominal, 60 s: adaptation on (gamma 0.003) vs frozen (side by side)",
           [](const hil::RunOptions& o) {
             return run_compare("wing-u20", 60.0, forty_percent, {{"adaptive", adaptive}, {"frozen", frozen}}, o);
           }});
  reg.add_analysis("wing", [](const std::vector<std::string>& a) { return analyze(a); });
}

}  // namespace sim::wing
