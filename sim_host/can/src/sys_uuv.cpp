// CAN scenario uuv-track: the UUV's in-process loop (sim_host/scenarios/uuv/track.cpp) over
// two processes, at the UUV's loop rate (400 Hz, hal::kUuvPeriodUs). Plant side: navigation
// solution in 6 frames, thrust + torques back; node
// side: fw::app::UuvNode unchanged on CanNavSensor / CanThrusters. The controller parameters
// come from sim::uuv::controller_params (sim/uuv/track.hpp), as in the in-process runner.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "fw/app/can_bindings.hpp"
#include "hal/uuv_msgs.hpp"
#include "sim/can/runtime.hpp"
#include "sim/can/systems.hpp"
#include "sim/uuv/plant.hpp"
#include "sim/uuv/track.hpp"

namespace sim::can {
namespace {

using uuv::TrackConfig;
constexpr hal::can::Node kNode = hal::can::Node::kUuv;

const std::vector<std::string> kCols = {
    "t", "px", "py", "pz", "pdx", "pdy", "pdz", "q0", "q1", "q2", "q3", "vx", "vy", "vz", "wx", "wy", "wz",
    "u1", "tx", "ty", "tz", "ep_norm", "epx", "epy", "epz", "rx", "ry", "rz", "zx", "zy", "zz", "V", "rho1",
    "rho2", "u1_cmd", "tx_cmd", "ty_cmd", "tz_cmd", "ub1", "ub2", "ub3", "ubd1", "ubd2", "ubd3", "sat_u1",
    "sat_u2", "plant_limited", "safe", "safe_reason"};
const std::vector<std::string> kPlantCols = {"k",  "t",  "px", "py", "pz", "pdx", "pdy", "pdz", "q0", "q1",
                                             "q2", "q3", "vx", "vy", "vz", "wx",  "wy",  "wz",  "u1", "tx",
                                             "ty", "tz", "ep_norm", "epx", "epy", "epz", "plant_limited"};
const std::vector<std::string> kNodeCols = {"k", "rx", "ry", "rz", "zx", "zy", "zz", "V", "rho1", "rho2",
                                            "u1_cmd", "tx_cmd", "ty_cmd", "tz_cmd", "ub1", "ub2", "ub3", "ubd1",
                                            "ubd2", "ubd3", "sat_u1", "sat_u2", "safe", "safe_reason"};

TrackConfig config(const CanArgs& a) {
  TrackConfig c = uuv::scenario_config();  // as register.cpp: the shipped 400 Hz scenario
  c.scalar = a.scalar;
  uuv::apply_options(c, a.extra);
  if (a.duration > 0.0) c.duration_s = a.duration;
  return c;
}


const hal::can::MessageDef& msg(std::uint8_t m) { return *hal::can::find_message(hal::can::make_id(kNode, m)); }

void sensor_frames(const hal::UuvSensorMsg& s, std::uint32_t k, std::vector<hal::can::Frame>& f) {
  const auto c = static_cast<std::uint8_t>(k % 16U);
  f.resize(6);
  const auto& n = s.nav;
  const std::int32_t v[4] = {n.v[0], n.v[1], n.v[2], 0};
  const std::int32_t w[4] = {n.w[0], n.w[1], static_cast<std::int32_t>(s.valid), 0};
  const std::int32_t q0[3] = {n.q[0], n.p[0], 0};
  const std::int32_t q1[3] = {n.q[1], n.p[1], 0};
  const std::int32_t q2[3] = {n.q[2], n.p[2], 0};
  const std::int32_t q3[3] = {n.q[3], n.w[2], 0};
  encode_sensor(msg(1), v, c, f[0]);
  encode_sensor(msg(2), w, c, f[1]);
  encode_sensor(msg(3), q0, c, f[2]);
  encode_sensor(msg(4), q1, c, f[3]);
  encode_sensor(msg(5), q2, c, f[4]);
  encode_sensor(msg(6), q3, c, f[5]);
}

int plant_main(const CanArgs& a) {
  const TrackConfig c = config(a);
  const double dt = 1.0 / c.rate_hz;
  PlantSide side(a, kNode, dt, {hal::can::kMsgCommand0, hal::can::kMsgCommand0 + 1});
  if (!side.start(c.duration_s)) return 1;
  uuv::PlantState x0;
  x0.q = fw::Quat<double>::from(c.q0[0], c.q0[1], c.q0[2], c.q0[3]);
  x0.p = fw::Vec3<double>(c.p0[0], c.p0[1], c.p0[2]);
  uuv::Plant plant(c.plant, x0);
  const fw::uuv::SoftStartSine<double> traj;
  Csv pc;
  pc.open(a.out + "/plant.csv", kPlantCols);
  const long n = std::lround(c.duration_s * c.rate_hz);
  std::vector<hal::can::Frame> frames;
  hal::UuvActuatorMsg applied;
  long k = 0;
  bool finite = true;
  for (; k < n; ++k) {
    if (side.interrupted()) break;  // finish() records the periods run
    const auto kk = static_cast<std::uint32_t>(k);
    const double t = static_cast<double>(k) * dt;
    sensor_frames(plant.sense(), kk, frames);
    hal::can::Decoded cmd[2];
    bool got[2];
    const bool all = side.exchange(kk, frames, cmd, got);
    if (got[0]) {
      applied.cmd.thrust_dN = cmd[0].raw[0];
      applied.cmd.torque_cNm[0] = cmd[0].raw[1];
    }
    if (got[1]) {
      applied.cmd.torque_cNm[1] = cmd[1].raw[0];
      applied.cmd.torque_cNm[2] = cmd[1].raw[1];
    }
    if (!side.hold_ok(all)) applied = hal::UuvActuatorMsg{};
    plant.actuate(applied);
    const uuv::PlantState& x = plant.state();
    const fw::uuv::Reference<double> ref = traj.at(t);
    const fw::Mat3<double> rt = fw::rotation_transpose(x.q);
    const fw::Vec3<double> ep = rt * (x.p - ref.pd);
    const double epn = ep.norm();
    const bool limited = plant.limited_u1() || plant.limited_u2();
    pc.row({static_cast<double>(k), t, x.p(0), x.p(1), x.p(2), ref.pd(0), ref.pd(1), ref.pd(2), x.q.w, x.q.v(0), x.q.v(1),
            x.q.v(2), x.v(0), x.v(1), x.v(2), x.w(0), x.w(1), x.w(2), plant.u1(), plant.u2()(0), plant.u2()(1),
            plant.u2()(2), epn, ep(0), ep(1), ep(2), limited ? 1.0 : 0.0});
    plant.advance(dt);
    if (!x.pack().allFinite()) {
      finite = false;
      ++k;
      break;
    }
  }
  KvFile kv;
  kv.ok = finite;
  kv.headline = std::string("plant state finite in every period: ") + (finite ? "yes" : "no");
  kv.values["sim_time_s"] = static_cast<double>(k) * dt;
  side.finish(static_cast<std::uint32_t>(k), kv);
  return side.exit_code();
}

template <typename S>
int node_impl(const CanArgs& a) {
  using Node = fw::app::UuvNode<S>;
  const TrackConfig c = config(a);
  const double dt = 1.0 / c.rate_hz;
  NodeSide side(a, kNode, dt);
  if (!side.start()) return 1;
  fw::app::UuvCanDevices dev(side.bus());
  Node node(dev.nav, dev.thrusters, uuv::controller_params<S>(c), S(dt), fw::uuv::SoftStartSine<S>{}, dt);
  fw::app::LoopConfig lc;
  lc.period_ns = static_cast<std::uint32_t>(std::lround(dt * 1e9));
  lc.step_budget_ns = lc.period_ns / 2U;
  fw::app::ControlLoop<Node> loop(node, side.clock(), lc, &side.bus());
  Csv nc;
  nc.open(a.out + "/node.csv", kNodeCols);
  std::uint32_t k = 0;
  while (side.next(k)) {
    const fw::app::LoopReport rep = side.period(loop, k);
    const auto& o = node.last_output();
    auto d = [](const auto& x) { return static_cast<double>(x); };
    nc.row({d(k), d(o.r(0)), d(o.r(1)), d(o.r(2)), d(o.z(0)), d(o.z(1)), d(o.z(2)), d(o.V), d(o.rho1), d(o.rho2),
            d(o.u1_raw), d(o.u2_raw(0)), d(o.u2_raw(1)), d(o.u2_raw(2)), d(o.ubar1(0)), d(o.ubar1(1)), d(o.ubar1(2)),
            d(o.ubar1_dot(0)), d(o.ubar1_dot(1)), d(o.ubar1_dot(2)), o.sat_u1 ? 1.0 : 0.0, o.sat_u2 ? 1.0 : 0.0,
            rep.safe ? 1.0 : 0.0, d(static_cast<int>(rep.reason))});
  }
  side.finish(loop);
  return side.exit_code();
}

}  // namespace

void register_uuv() {
  CanScenario s;
  s.name = "uuv-track";
  s.system = "uuv";
  s.trace_columns = kCols;
  s.plant = plant_main;
  s.node = [](const CanArgs& a) {
    if (a.scalar == "float") return node_impl<float>(a);
    if (a.scalar == "fixed") return node_impl<fw::UuvFixed>(a);
    return node_impl<double>(a);
  };
  can_scenarios().push_back(s);
}

}  // namespace sim::can
