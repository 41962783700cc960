// CAN scenarios robot-vfc / robot-nf: the robot's in-process scenario loop
// (sim_host/scenarios/robot/scenario.cpp) split over two processes. The plant side writes the
// plant-state columns of its trace, the node side (fw::app::RobotNode, unchanged, on CAN
// devices) the node columns; V (needs both: true state and estimates) is derived at the merge
// with the same formulas (2.21)/(2.36). The headline comes from the in-process run of the same
// scenario once the traces are proven identical (sim_host/can/src/hil_bridge.cpp).
#include <cmath>
#include <cstdio>
#include <limits>

#include "fw/app/loop.hpp"
#include "fw/app/can_bindings.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/control/robot/navigation_function.hpp"
#include "fw/control/robot/velocity_field.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "hal/can/devices.hpp"
#include "sim/can/runtime.hpp"
#include "sim/can/systems.hpp"
#include "sim/robot/plant.hpp"
#include "sim/robot/scenario.hpp"

namespace sim::can {
namespace {

using robot::ScenarioConfig;
using D2 = fw::Vec2<double>;
using Th = fw::robot::Theta<double>;
constexpr hal::can::Node kNode = hal::can::Node::kRobot;

const std::vector<std::string> kCols = {"t", "q1", "q2", "qd1", "qd2", "tau1", "tau2", "x1", "x2", "qm1", "qm2",
                                        "qdhat1", "qdhat2", "eta1", "eta2", "eta_true1", "eta_true2", "th1", "th2",
                                        "th3", "th4", "th5", "V", "phi", "contour_err", "clearance", "tau_cmd1",
                                        "tau_cmd2", "limited", "safe", "status"};
const std::vector<std::string> kPlantCols = {"k", "t", "q1", "q2", "qd1", "qd2", "tau1", "tau2", "x1", "x2",
                                             "eta_true1", "eta_true2", "phi", "contour_err", "clearance"};
const std::vector<std::string> kNodeCols = {"k", "qm1", "qm2", "qdhat1", "qdhat2", "eta1", "eta2", "th1", "th2", "th3",
                                            "th4", "th5", "tau_cmd1", "tau_cmd2", "limited", "safe", "status",
                                            "safe_reason"};

ScenarioConfig config(const std::string& name, const CanArgs& a) {
  ScenarioConfig c = name == "robot-nf" ? robot::nf_config() : robot::vfc_config();
  if (a.duration > 0.0) c.duration_s = a.duration;
  if (c.metrics_window_s > c.duration_s) c.metrics_window_s = c.duration_s;
  c.node.mode = c.mode;
  c.node.dt_s = c.dt_s;
  return c;
}

/// Plant-side pieces of the trace row (the same expressions as the in-process runner).
struct PlantTerms {
  D2 eta_true;
  double phi = 0.0;
  bool ok = true;
};
PlantTerms plant_terms(const ScenarioConfig& c, const D2& q, const D2& qd) {
  PlantTerms r;
  if (c.mode == fw::app::RobotMode::kVelocityField) {
    fw::robot::JointField<double> jf;
    if (fw::robot::contour_field_joint(c.node.vfc.geometry, c.node.vfc.field, q, c.node.vfc.min_abs_det, jf) !=
        fw::robot::Status::kOk) {
      r.eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
      r.ok = false;
    } else {
      r.eta_true = qd - jf.v;
    }
  } else {
    using Nf = fw::robot::AdaptiveNavigation<double>;
    Nf::Terms t;
    if (Nf::terms(c.node.nf, q, qd, t) != fw::robot::Status::kOk) {
      r.eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
      r.ok = false;
    } else {
      r.eta_true = t.eta;
    }
    r.phi = t.phi;
  }
  return r;
}

/// V (2.21) / (2.36) from the merged row: true state (plant) and estimates (node).
double lyapunov(const ScenarioConfig& c, const Th& theta, const std::function<double(const std::string&)>& g) {
  const D2 q(g("q1"), g("q2")), qd(g("qd1"), g("qd2"));
  Th th;
  for (int i = 0; i < 5; ++i) th(i) = g("th" + std::to_string(i + 1));
  if (c.mode == fw::app::RobotMode::kVelocityField) {
    const auto& p = c.node.vfc;
    fw::robot::JointField<double> jf;
    if (fw::robot::contour_field_joint(p.geometry, p.field, q, p.min_abs_det, jf) != fw::robot::Status::kOk)
      return std::numeric_limits<double>::quiet_NaN();
    const D2 eta = qd - jf.v;
    double v = 0.5 * eta.dot(fw::robot::mass_matrix(theta, q) * eta);
    for (int i = 0; i < 5; ++i) v += 0.5 * fw::square(theta(i) - th(i)) / p.gamma[i];
    return v;
  }
  using Nf = fw::robot::AdaptiveNavigation<double>;
  const auto& p = c.node.nf;
  Nf::Terms t;
  if (Nf::terms(p, q, qd, t) != fw::robot::Status::kOk) return std::numeric_limits<double>::quiet_NaN();
  const fw::Mat2<double> mx = t.jinv.transpose() * fw::robot::mass_matrix(theta, q) * t.jinv;
  double inner = 0.5 * t.eta.dot(mx * t.eta);
  for (int i = 0; i < 5; ++i) inner += 0.5 * fw::square(theta(i) - th(i)) / p.gamma[i];
  return t.phi + p.lyap_gamma * inner;
}

Th true_theta(const ScenarioConfig& c) {
  robot::Plant plant(c.plant);
  const auto a = plant.theta();
  Th th;
  for (int i = 0; i < 5; ++i) th(i) = a[static_cast<std::size_t>(i)];
  return th;
}

int plant_main(const std::string& name, const CanArgs& a) {
  const ScenarioConfig c = config(name, a);
  PlantSide side(a, kNode, c.dt_s, {hal::can::kMsgCommand0});
  if (!side.start(c.duration_s)) return 1;
  const hal::can::MessageDef* enc = hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0));
  robot::Plant plant(c.plant);
  plant.reset(c.q0);
  const auto& fp = c.node.vfc.field;
  const auto& world = c.node.nf.world;
  Csv pc;
  pc.open(a.out + "/plant.csv", kPlantCols);
  const long steps = std::lround(c.duration_s / c.dt_s);
  std::vector<hal::can::Frame> frames(1);
  hal::RobotActuatorMsg applied;
  long finite_rows = 0;
  for (long k = 0; k <= steps; ++k) {
    if (side.interrupted()) break;  // finish() records the periods run
    const auto kk = static_cast<std::uint32_t>(k);
    const double t = static_cast<double>(k) * c.dt_s;
    const hal::RobotSensorMsg m = plant.sense();
    const std::int32_t raw[5] = {m.encoder_counts[0], m.encoder_counts[1], static_cast<std::int32_t>(m.encoder_status[0]),
                                 static_cast<std::int32_t>(m.encoder_status[1]), 0};
    encode_sensor(*enc, raw, static_cast<std::uint8_t>(kk % 16U), frames[0]);
    hal::can::Decoded cmd[1];
    bool got[1];
    const bool all = side.exchange(kk, frames, cmd, got);
    if (got[0]) {
      applied.torque_mNm[0] = cmd[0].raw[0];
      applied.torque_mNm[1] = cmd[0].raw[1];
    }
    if (!side.hold_ok(all)) applied = hal::RobotActuatorMsg{};
    plant.actuate(applied);
    const D2 q(plant.q()[0], plant.q()[1]), qd(plant.qd()[0], plant.qd()[1]);
    const auto xa = plant.x();
    const D2 x(xa[0], xa[1]);
    const PlantTerms pt = plant_terms(c, q, qd);
    const double cerr = std::hypot(x(0) - fp.xc1, x(1) - fp.xc2) - fp.r0;
    fw::robot::NavValue<double> nv;
    (void)fw::robot::navigation_function(world, x, nv);
    const bool vfc = c.mode == fw::app::RobotMode::kVelocityField;
    pc.row({static_cast<double>(k), t, q(0), q(1), qd(0), qd(1), plant.tau()[0], plant.tau()[1], x(0), x(1),
            pt.eta_true(0), pt.eta_true(1), vfc ? 0.0 : pt.phi, cerr, nv.clearance});
    if (std::isfinite(q(0)) && std::isfinite(q(1))) ++finite_rows;
    if (k < steps) plant.advance(c.dt_s);
  }
  KvFile kv;
  kv.ok = finite_rows == steps + 1;
  kv.headline = "plant state finite in every period: " + std::string(kv.ok ? "yes" : "no");
  kv.values["sim_time_s"] = static_cast<double>(steps + 1) * c.dt_s;
  side.finish(static_cast<std::uint32_t>(steps + 1), kv);
  return side.exit_code();
}

template <typename S>
int node_impl(const std::string& name, const CanArgs& a) {
  using Node = fw::app::RobotNode<S>;
  const ScenarioConfig c = config(name, a);
  NodeSide side(a, kNode);
  if (!side.start()) return 1;
  fw::app::RobotCanDevices dev(side.bus());
  Node node(dev.enc1, dev.enc2, dev.dac1, dev.dac2, robot::cast_config<S>(c.node));
  fw::app::LoopConfig lc;
  lc.period_ns = static_cast<std::uint32_t>(c.dt_s * 1e9 + 0.5);
  fw::app::ControlLoop<Node> loop(node, side.clock(), lc, &side.bus());
  Csv nc;
  nc.open(a.out + "/node.csv", kNodeCols);
  std::uint32_t k = 0;
  while (side.next(k)) {
    const fw::app::LoopReport rep = side.period(loop, k);
    const auto& in = node.internals();
    nc.row({static_cast<double>(k), static_cast<double>(in.q(0)), static_cast<double>(in.q(1)),
            static_cast<double>(in.qd(0)), static_cast<double>(in.qd(1)), static_cast<double>(in.eta(0)),
            static_cast<double>(in.eta(1)), static_cast<double>(in.theta_hat(0)), static_cast<double>(in.theta_hat(1)),
            static_cast<double>(in.theta_hat(2)), static_cast<double>(in.theta_hat(3)),
            static_cast<double>(in.theta_hat(4)), static_cast<double>(in.tau_cmd(0)), static_cast<double>(in.tau_cmd(1)),
            in.limited ? 1.0 : 0.0, rep.safe ? 1.0 : 0.0, static_cast<double>(static_cast<int>(in.status)),
            static_cast<double>(rep.reason)});
  }
  side.finish(loop);
  return side.exit_code();
}

void add(const std::string& name) {
  CanScenario s;
  s.name = name;
  s.system = "robot";
  s.trace_columns = kCols;
  s.plant = [name](const CanArgs& a) { return plant_main(name, a); };
  s.node = [name](const CanArgs& a) {
    if (a.scalar == "float") return node_impl<float>(name, a);
    if (a.scalar == "fixed") return node_impl<fw::RobotFixed>(name, a);
    return node_impl<double>(name, a);
  };
  s.derived = {"V"};
  s.make_deriver = [name](const CanArgs& a) -> CanScenario::Deriver {
    const ScenarioConfig c = config(name, a);
    const Th theta = true_theta(c);
    return [c, theta](const CanScenario::Getter& g) { return std::vector<double>{lyapunov(c, theta, g)}; };
  };
  can_scenarios().push_back(s);
}

}  // namespace

void register_robot() {
  add("robot-vfc");
  add("robot-nf");
}

}  // namespace sim::can
