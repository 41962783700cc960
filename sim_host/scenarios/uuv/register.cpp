// UUV scenarios of the `hil` runner:
//   uuv-track  the thesis simulation (4.47)-(4.49), 120 s; options --key=value of
//              sim::uuv::apply_options (rate, mu, kr, kz, u1max, u2max, noise, ...)
//   uuv-sweep  uuv-track for mu = 350, 700, 1400: the ball radius of Theorem 4 vs the gain
//   uuv-practical      the practical configuration (fw/control/uuv/practical.hpp) on the
//                      real vehicle's limits (300 N, 100 N m), clean navigation
//   uuv-practical-nav  the same on a DVL/INS solution (white noise and biases)
//   uuv-practical-fix  the same with acoustic position fixes at 2 Hz, dead reckoning between
#include <cstdio>
#include <string>

#include "registry.hpp"
#include "run_support.hpp"
#include "sim/can/scenario.hpp"
#include "sim/uuv/definition.hpp"

namespace sim::uuv {

namespace {

void add_metrics(hil::RunResult& r, const TrackSummary& s, const std::string& pre) {
  r.metrics[pre + "ball_m"] = s.ball_m;
  r.metrics[pre + "entry_s"] = s.entry_s;
  r.metrics[pre + "ss_max_ep_m"] = s.ss_max_ep;
  r.metrics[pre + "ss_rms_ep_m"] = s.ss_rms_ep;
  r.metrics[pre + "predicted_ep_m"] = s.predicted_ep;
  r.metrics[pre + "max_ep_m"] = s.max_ep;
  r.metrics[pre + "max_u1_N"] = s.max_u1;
  r.metrics[pre + "max_u2_Nm"] = s.max_u2;
  r.metrics[pre + "max_u1_cmd_N"] = s.max_u1_cmd;
  r.metrics[pre + "max_u2_cmd_Nm"] = s.max_u2_cmd;
  r.metrics[pre + "ss_max_u1_N"] = s.ss_max_u1;
  r.metrics[pre + "ss_max_u2_Nm"] = s.ss_max_u2;
  r.metrics[pre + "ss_rms_u2_Nm"] = s.ss_rms_u2;
  r.metrics[pre + "ss_u2_over100_s"] = s.ss_u2_over100_s;
  r.metrics[pre + "sat_u1_s"] = s.sat_u1_s;
  r.metrics[pre + "sat_u2_s"] = s.sat_u2_s;
  r.metrics[pre + "last_sat_s"] = s.last_sat_s;
  r.metrics[pre + "max_v_mps"] = s.max_v;
  r.metrics[pre + "max_w_radps"] = s.max_w;
  r.metrics[pre + "safe_periods"] = static_cast<double>(s.safe_periods);
  r.metrics[pre + "ss_rms_u1_N"] = s.ss_rms_u1;
  r.metrics[pre + "ss_rms_w_radps"] = s.ss_rms_w;
  r.metrics[pre + "ss_max_w_radps"] = s.ss_max_w;
  r.metrics[pre + "ss_sign_changes_hz"] = s.ss_sign_changes_hz;
  r.metrics[pre + "predicted_ep_delta_m"] = s.predicted_ep_delta;
  r.metrics[pre + "ss_sat_u2_s"] = s.ss_sat_u2_s;
  r.metrics[pre + "ss_reversals_hz"] = s.ss_reversals_hz;
}

hil::RunResult run_named(const std::string& name, const hil::RunOptions& o) {
  TrackConfig c;
  std::string err;
  if (!Definition::config(name, o.duration_s, o.extra, c, err)) {
    hil::RunResult r;
    r.headline = err;
    return r;
  }
  c.scalar = o.scalar;
  const TrackSummary s = run_track(c, o.out_dir);
  hil::RunResult r;
  // Pass: finite, never safe, |ep| in the ball from some time on and for all of t >= settle_s.
  r.ok = s.finite && s.entry_s >= 0.0 && s.entry_s <= c.settle_s && s.ss_max_ep <= c.ball_m && s.safe_periods == 0;
  if (c.gate_limits && !c.gate_steady_only)
    r.ok = r.ok && s.sat_u1_s == 0.0 && s.sat_u2_s == 0.0 && s.max_w <= c.w_gate_radps;
  if (c.gate_limits && c.gate_steady_only) r.ok = r.ok && s.ss_sat_u2_s == 0.0 && s.ss_max_w <= c.w_gate_radps;
  char buf[256];
  // pred: the ball of the error argument, max |(M - I) R' pd' + delta| / mu over t >= settle_s.
  std::snprintf(buf, sizeof buf, "|ep| in %.0f mm ball from t=%.2f s; steady max %.1f mm (pred %.1f); max |u1| %.0f N, |u2| %.0f N m",
                s.ball_m * 1e3, s.entry_s, s.ss_max_ep * 1e3, s.predicted_ep_delta * 1e3, s.max_u1, s.max_u2);
  if (c.gate_limits) {
    const std::string h = buf;
    std::snprintf(buf, sizeof buf, "%s; saturated %.2f s; max |w| %.2f rad/s", h.c_str(), s.sat_u1_s + s.sat_u2_s, s.max_w);
  }
  r.headline = buf;
  add_metrics(r, s, "");
  r.metrics["rate_hz"] = c.rate_hz;
  hil::make_plots("plot_uuv.py", o.out_dir, o);
  return r;
}

hil::RunResult run_sweep_scenario(const hil::RunOptions& o) {
  const double mus[] = {350.0, 700.0, 1400.0};
  hil::RunResult r;
  r.ok = true;
  std::string head;
  std::FILE* f = std::fopen((o.out_dir + "/sweep.csv").c_str(), "w");
  if (f != nullptr) std::fprintf(f, "mu,ss_max_ep_m,ss_rms_ep_m,predicted_ep_m,entry_s,max_u1_N,max_u2_Nm,ss_max_u1_N,ss_max_u2_Nm,ss_rms_u2_Nm,sat_u2_s\n");
  double prev = 1e9;
  for (double mu : mus) {
    TrackConfig c = scenario_config();
    c.scalar = o.scalar;
    apply_options(c, o.extra);
    c.mu = mu;
    c.ball_m = 0.1 * 700.0 / mu;  // the same multiple of the predicted radius for every mu
    if (o.duration_s > 0.0) c.duration_s = o.duration_s;
    const TrackSummary s = run_track(c, "");
    add_metrics(r, s, "mu" + std::to_string(static_cast<int>(mu)) + ".");
    if (f != nullptr)
      std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", mu, s.ss_max_ep,
                   s.ss_rms_ep, s.predicted_ep, s.entry_s, s.max_u1, s.max_u2, s.ss_max_u1, s.ss_max_u2, s.ss_rms_u2,
                   s.sat_u2_s);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%smu=%.0f: %.1f mm", head.empty() ? "" : ", ", mu, s.ss_max_ep * 1e3);
    head += buf;
    if (!(s.finite && s.ss_max_ep < prev)) r.ok = false;
    prev = s.ss_max_ep;
  }
  if (f != nullptr) std::fclose(f);
  r.headline = "steady max |ep|: " + head;
  hil::make_plots("plot_uuv.py", o.out_dir, o);
  return r;
}

}  // namespace

void register_scenarios(hil::Registry& reg) {
  for (const ScenarioEntry& e : scenario_table()) {
    const std::string name = e.name;
    hil::RunFn fn = [name](const hil::RunOptions& o) { return run_named(name, o); };
    if (e.config == nullptr) fn = run_sweep_scenario;
    char len[32];
    if (e.config != nullptr) std::snprintf(len, sizeof len, "%.0f s", e.config().duration_s);
    else std::snprintf(len, sizeof len, "3 x %.0f s", scenario_config().duration_s);  // mu = 350, 700, 1400
    const std::string base = e.config != nullptr ? name : "uuv-track";  // the sweep's runs are uuv-track's
    reg.add({name, "uuv", e.description, fn, len, e.config != nullptr, [base](const hil::RunOptions& o) {
               return sim::can::config_error<Definition>(base, o.duration_s, o.extra);
             }});
  }
}

}  // namespace sim::uuv

namespace sim::can {
/// The single-run UUV scenarios over CAN (the sweep is several runs, in-process only).
void register_uuv() {
  for (const sim::uuv::ScenarioEntry& e : sim::uuv::scenario_table())
    if (e.config != nullptr) can_scenarios().push_back(can_scenario<sim::uuv::Definition>(e.name, "uuv"));
}
}  // namespace sim::can
