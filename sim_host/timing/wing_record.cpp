// Recordings of wing-u20 / wing-u15-lco: the scenario's plant and controller parameters
// (sim::wing::make_config) in closed loop with the replay rig (fw::app::WingNode<double>
// behind the CAN codec). The parameters go to the target as generated code (replay_config).
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include <cstdio>
#include <sstream>

#include "../../tests/target/common/replay/wing_rig.hpp"
#include "record_registry.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

namespace sim::timing {

namespace {

std::string hexd(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

fw::wing::FlutterParams params_of(const wing::ScenarioConfig& c) {
  fw::wing::FlutterParams p;  // as sim_host/scenarios/wing/wing_scenario.cpp run_t()
  p.ab = c.ctl.ab;
  p.act = c.ctl.act;
  p.travel = c.ctl.travel;
  return p;
}

std::string config_cpp(const fw::wing::FlutterParams& p) {
  std::ostringstream o;
  o << "#include \"fw/control/wing/flutter_controller.hpp\"\n"
    << "namespace replay {\nvoid replay_config(fw::wing::FlutterParams& p) {\n";
  const auto& w = p.ab.wing;
  auto d = [&](const char* n, double v) { o << "  p." << n << " = " << hexd(v) << ";\n"; };
  d("ab.wing.b", w.b); d("ab.wing.kh", w.kh); d("ab.wing.ch", w.ch); d("ab.wing.ca", w.ca);
  d("ab.wing.rho", w.rho); d("ab.wing.cla", w.cla); d("ab.wing.clb", w.clb); d("ab.wing.cmb", w.cmb);
  d("ab.wing.m", w.m); d("ab.wing.Ia", w.Ia); d("ab.wing.a", w.a); d("ab.wing.x_cg", w.x_cg);
  for (int i = 0; i < 5; ++i) o << "  p.ab.wing.kappa[" << i << "] = " << hexd(w.kappa[i]) << ";\n";
  d("ab.U", p.ab.U); d("ab.filter_pole", p.ab.filter_pole); d("ab.c11", p.ab.c11); d("ab.d11", p.ab.d11);
  d("ab.c22", p.ab.c22); d("ab.d22", p.ab.d22); d("ab.gamma1", p.ab.gamma1); d("ab.gamma2", p.ab.gamma2);
  d("ab.yd", p.ab.yd); d("ab.dt", p.ab.dt); d("ab.initial_fraction", p.ab.initial_fraction);
  d("ab.theta_bar_max", p.ab.theta_bar_max); d("ab.adapt_e2_max", p.ab.adapt_e2_max);
  o << "  p.act.mode = static_cast<fw::wing::ActuatorMode>(" << static_cast<int>(p.act.mode) << ");\n";
  d("act.p1", p.act.p1); d("act.p2", p.act.p2); d("act.wf", p.act.wf); d("act.zeta_f", p.act.zeta_f);
  d("act.lambda", p.act.lambda); d("act.ku", p.act.ku); d("act.lambda_e2", p.act.lambda_e2);
  d("act.U", p.act.U); d("act.travel", p.act.travel); d("act.dt", p.act.dt);
  d("travel", p.travel);
  o << "  p.freeze_on_saturation = " << (p.freeze_on_saturation ? "true" : "false") << ";\n}\n}  // namespace replay\n";
  return o.str();
}

template <class RigT>
Recording record_wing(const std::string& name, std::size_t steps) {
  const wing::ScenarioConfig c = wing::make_config(name);
  const fw::wing::FlutterParams p = params_of(c);
  wing::WingPlant plant(c.plant);
  Recording rec = record_closed_loop<RigT>(
      name, steps, p,
      [&](std::size_t k, std::int32_t* w) {
        const hal::WingSensorMsg m = plant.sense();
        const std::int32_t pitch[3] = {m.pitch_urad, m.pitch_valid, 0};
        const std::int32_t flap[4] = {m.flap_angle_urad, m.flap_rate_10urad_s, m.flap_valid, 0};
        encode_or_throw(hal::can::Node::kWing, 0, pitch, static_cast<std::uint32_t>(k), w);
        encode_or_throw(hal::can::Node::kWing, 1, flap, static_cast<std::uint32_t>(k), w + replay::kWordsPerFrame);
        const double t = static_cast<double>(k) * c.dt;
        w[2 * replay::kWordsPerFrame] = t >= c.control_on_time - 1e-9 ? 1 : 0;
      },
      [&](std::size_t, const std::int32_t* u) {
        hal::WingActuatorMsg a;
        a.flap_cmd_urad = u[0];
        plant.actuate(a);
        plant.advance(c.dt);
      });
  rec.config_cpp = config_cpp(p);
  return rec;
}

}  // namespace

Recording record_wing_u20(std::size_t steps) { return record_wing<replay::WingU20Rig>("wing-u20", steps); }
Recording record_wing_u15_lco(std::size_t steps) { return record_wing<replay::WingU15Rig>("wing-u15-lco", steps); }
HostReplay replay_wing(const Recording& r) {
  const auto p = params_of(wing::make_config(r.name));
  return r.name == "wing-u20" ? host_replay<replay::WingU20Rig>(r, p) : host_replay<replay::WingU15Rig>(r, p);
}

}  // namespace sim::timing
