// Registers the wing scenarios (wing_definition.hpp) and analysis with the hil runner, and the
// single-run ones with can_hil: both lists come from the one scenario table.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "registry.hpp"
#include "run_support.hpp"
#include "sim/can/scenario.hpp"
#include "wing_analysis.hpp"
#include "wing_definition.hpp"

namespace sim::wing {

namespace {

hil::RunResult result_of(const ScenarioConfig& c, const Metrics& m);

hil::RunResult run_named(const std::string& name, const hil::RunOptions& o) {
  ScenarioConfig c;
  std::string err;
  if (!Definition::config(name, o.duration_s, o.extra, c, err)) {
    hil::RunResult r;
    r.headline = err;
    return r;
  }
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
    apply_options(c, o.duration_s, o.extra);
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
  for (const ScenarioEntry& e : scenario_table()) {
    const std::string name = e.name;
    hil::RunFn fn;
    double len_s = 0.0;  // the simulated time of one run
    if (e.single_run) {
      ScenarioConfig c;
      std::string err;
      if (Definition::config(name, -1.0, {}, c, err)) len_s = c.duration;
      fn = [name](const hil::RunOptions& o) { return run_named(name, o); };
    } else if (name == "wing-u20-zero-box") {
      len_s = 20.0;
      fn = [](const hil::RunOptions& o) {
        return run_compare("wing-u20", 20.0, zero_estimates, {{"thesis", thesis_law}, {"box", known_sign_box}}, o);
      };
    } else if (name == "wing-u15-zero-box") {
      len_s = 40.0;
      fn = [](const hil::RunOptions& o) {
        return run_compare("wing-u15-lco", 40.0, zero_estimates, {{"thesis", thesis_law}, {"box", known_sign_box}}, o);
      };
    } else if (name == "wing-u20-adapt40") {
      len_s = 60.0;
      fn = [](const hil::RunOptions& o) {
        return run_compare("wing-u20", 60.0, forty_percent, {{"adaptive", adaptive}, {"frozen", frozen}}, o);
      };
    }
    char len[32];
    std::snprintf(len, sizeof len, "%s%.0f s", e.single_run ? "" : "2 x ", len_s);
    // The options of a side-by-side run are those of its base scenario.
    const std::string base = e.single_run ? name : name.rfind("wing-u15", 0) == 0 ? "wing-u15-lco" : "wing-u20";
    reg.add({name, "wing", e.description, fn, len, e.single_run, [base](const hil::RunOptions& o) {
               return sim::can::config_error<Definition>(base, o.duration_s, o.extra);
             }});
  }
  reg.add_analysis("wing", [](const std::vector<std::string>& a) { return analyze(a); });
}

}  // namespace sim::wing

namespace sim::can {
/// The single-run wing scenarios over CAN (the side-by-side comparisons stay in-process).
void register_wing() {
  for (const sim::wing::ScenarioEntry& e : sim::wing::scenario_table())
    if (e.single_run) can_scenarios().push_back(can_scenario<sim::wing::Definition>(e.name, "wing"));
}
}  // namespace sim::can
