// CAN scenarios wing-u20 / wing-u15-lco: the wing's in-process loop
// (sim_host/scenarios/wing/wing_scenario.cpp) over two processes. Plant: pitch + flap
// angle/rate frames, flap command back; node: fw::app::WingNode unchanged on CAN devices.
// V2 and xtilde_norm need the plant's true state and the node's K-filter bank in one place;
// they are not reproduced over CAN (nan in the CAN trace, excluded from the comparison and
// named in the headline).
#include <cmath>
#include <cstdio>

#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "fw/app/can_bindings.hpp"
#include "hal/wing_msgs.hpp"
#include "sim/can/runtime.hpp"
#include "sim/can/systems.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

namespace sim::can {
namespace {

constexpr hal::can::Node kNode = hal::can::Node::kWing;

const std::vector<std::string> kCols = {"t", "h", "alpha", "hd", "alphad", "beta", "betad", "u", "beta_d", "beta_c",
                                        "r", "e1", "e2", "V2", "xtilde_norm", "thb0_norm", "thb1_norm",
                                        "th0_inv_beta2", "th1_beta2", "th1_beta3", "th1_beta4", "th1_theta2",
                                        "th1_theta4", "control_on", "safe"};
const std::vector<std::string> kPlantCols = {"k", "t", "h", "alpha", "hd", "alphad", "beta", "betad", "u", "control_on"};
const std::vector<std::string> kNodeCols = {"k",          "beta_d",     "beta_c",     "r",          "e1",
                                            "e2",         "thb0_norm",  "thb1_norm",  "th0_inv_beta2",
                                            "th1_beta2",  "th1_beta3",  "th1_beta4",  "th1_theta2", "th1_theta4",
                                            "safe",       "safe_reason"};

wing::ScenarioConfig config(const std::string& name, const CanArgs& a) {
  wing::ScenarioConfig c = wing::make_config(name);
  if (a.duration > 0.0) c.duration = a.duration;
  return c;
}

int plant_main(const std::string& name, const CanArgs& a) {
  const wing::ScenarioConfig c = config(name, a);
  PlantSide side(a, kNode, c.dt, {hal::can::kMsgCommand0});
  if (!side.start(c.duration)) return 1;
  const auto& pm = *hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0));
  const auto& fm = *hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0 + 1));
  wing::WingPlant plant(c.plant);
  Csv pc;
  pc.open(a.out + "/plant.csv", kPlantCols);
  const long n = std::lround(c.duration / c.dt);
  std::vector<hal::can::Frame> frames(2);
  hal::WingActuatorMsg applied;
  bool finite = true;
  for (long k = 0; k < n; ++k) {
    if (side.interrupted()) break;  // finish() records the periods run
    const auto kk = static_cast<std::uint32_t>(k);
    const double t = static_cast<double>(k) * c.dt;
    const bool on = t >= c.control_on_time - 1e-9;
    const hal::WingSensorMsg m = plant.sense();
    const std::int32_t pr[3] = {m.pitch_urad, m.pitch_valid ? 1 : 0, 0};
    const std::int32_t fr[4] = {m.flap_angle_urad, m.flap_rate_10urad_s, m.flap_valid ? 1 : 0, 0};
    encode_sensor(pm, pr, static_cast<std::uint8_t>(kk % 16U), frames[0]);
    encode_sensor(fm, fr, static_cast<std::uint8_t>(kk % 16U), frames[1]);
    hal::can::Decoded cmd[1];
    bool got[1];
    const bool all = side.exchange(kk, frames, cmd, got);
    if (got[0]) applied.flap_cmd_urad = cmd[0].raw[0];
    if (!side.hold_ok(all)) applied = hal::WingActuatorMsg{};
    plant.actuate(applied);
    const auto& z = plant.z();
    pc.row({static_cast<double>(k), t, z[0], z[1], z[2], z[3], z[4], z[5], plant.command(), on ? 1.0 : 0.0});
    for (double v : z) finite = finite && std::isfinite(v);
    plant.advance(c.dt);
  }
  KvFile kv;
  kv.ok = finite;
  kv.headline = std::string("plant state finite in every period: ") + (finite ? "yes" : "no");
  kv.values["sim_time_s"] = static_cast<double>(n) * c.dt;
  side.finish(static_cast<std::uint32_t>(n), kv);
  return side.exit_code();
}

template <typename S>
int node_impl(const std::string& name, const CanArgs& a) {
  using Node = fw::app::WingNode<S>;
  const wing::ScenarioConfig c = config(name, a);
  NodeSide side(a, kNode);
  if (!side.start()) return 1;
  typename Node::Controller::Params cp;
  cp.ab = c.ctl.ab;
  cp.act = c.ctl.act;
  cp.travel = c.ctl.travel;
  fw::app::WingCanDevices dev(side.bus());
  Node node(dev.pitch, dev.flap, cp, S(c.dt));
  fw::app::LoopConfig lc;
  lc.period_ns = static_cast<std::uint32_t>(c.dt * 1e9 + 0.5);
  fw::app::ControlLoop<Node> loop(node, side.clock(), lc, &side.bus());
  Csv nc;
  nc.open(a.out + "/node.csv", kNodeCols);
  std::uint32_t k = 0;
  while (side.next(k)) {
    const double t = static_cast<double>(k) * c.dt;
    node.set_control_enabled(t >= c.control_on_time - 1e-9);  // the scenario's switch-on, on the node's period grid
    const fw::app::LoopReport rep = side.period(loop, k);
    const auto& ab = node.controller().backstepping();
    const auto& o = node.last_output();
    const auto th0 = ab.theta0_hat();
    const auto th1 = ab.theta1_hat();
    double nb0 = 0, nb1 = 0;
    for (int i = 0; i < fw::wing::kNumTheta0; ++i) {
      nb0 += th0(i) * th0(i) / (ab.sigma0()(i) * ab.sigma0()(i));
      nb1 += th1(i) * th1(i) / (ab.sigma1()(i) * ab.sigma1()(i));
    }
    nb0 = std::sqrt(nb0);
    nb1 = std::sqrt(nb1);
    nc.row({static_cast<double>(k), static_cast<double>(o.beta_d), static_cast<double>(o.act.beta_c),
            static_cast<double>(o.act.r), static_cast<double>(o.ab.e1), static_cast<double>(o.ab.e2), nb0, nb1, th0(0),
            th1(fw::wing::kNumTheta), th1(fw::wing::kNumTheta + 1), th1(fw::wing::kNumTheta + 2), th1(1), th1(3),
            rep.safe ? 1.0 : 0.0, static_cast<double>(rep.reason)});
  }
  side.finish(loop);
  return side.exit_code();
}

void add(const std::string& name) {
  CanScenario s;
  s.name = name;
  s.system = "wing";
  s.trace_columns = kCols;
  s.plant = [name](const CanArgs& a) { return plant_main(name, a); };
  s.node = [name](const CanArgs& a) {
    if (a.scalar == "float") return node_impl<float>(name, a);
    if (a.scalar == "fixed") return node_impl<fw::WingFixed>(name, a);
    return node_impl<double>(name, a);
  };
  s.derived = {"V2", "xtilde_norm"};  // not reproducible over CAN: nan
  s.make_deriver = [](const CanArgs&) -> CanScenario::Deriver {
    return [](const CanScenario::Getter&) { return std::vector<double>{NAN, NAN}; };
  };
  can_scenarios().push_back(s);
}

}  // namespace

void register_wing() {
  add("wing-u20");
  add("wing-u15-lco");
}

}  // namespace sim::can
