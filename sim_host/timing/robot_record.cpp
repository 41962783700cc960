// Recordings of robot-vfc / robot-nf: the scenario's plant (sim::robot::Plant, the scenario's
// config and initial state) in closed loop with the replay rig (fw::app::RobotNode<double>
// behind the CAN codec), sensor frames encoded as the CAN plant node encodes them
// (sim::robot::Definition::Plant::sensor: raw = {Enc1, Enc2, Status1, Status2}).
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include "../../tests/target/common/replay/robot_rig.hpp"
#include "record_registry.hpp"
#include "sim/robot/plant.hpp"
#include "sim/robot/scenario.hpp"

namespace sim::timing {

namespace {
template <class RigT>
Recording record_robot(const robot::ScenarioConfig& c, std::size_t steps) {
  robot::Plant plant(c.plant);
  plant.reset(c.q0);
  return record_closed_loop<RigT>(
      c.name, steps, typename RigT::Config{},
      [&](std::size_t k, std::int32_t* w) {
        const hal::RobotSensorMsg m = plant.sense();
        const std::int32_t raw[5] = {m.encoder_counts[0], m.encoder_counts[1],
                                     static_cast<std::int32_t>(m.encoder_status[0]),
                                     static_cast<std::int32_t>(m.encoder_status[1]), 0};
        encode_or_throw(hal::can::Node::kRobot, 0, raw, static_cast<std::uint32_t>(k), w);
      },
      [&](std::size_t, const std::int32_t* u) {
        hal::RobotActuatorMsg a;
        a.torque_mNm[0] = u[0];
        a.torque_mNm[1] = u[1];
        plant.actuate(a);
        plant.advance(c.dt_s);
      });
}
}  // namespace

Recording record_robot_vfc(std::size_t steps) { return record_robot<replay::RobotVfcRig>(robot::vfc_config(), steps); }
Recording record_robot_nf(std::size_t steps) { return record_robot<replay::RobotNfRig>(robot::nf_config(), steps); }
HostReplay replay_robot_vfc(const Recording& r) { return host_replay<replay::RobotVfcRig>(r, {}); }
HostReplay replay_robot_nf(const Recording& r) { return host_replay<replay::RobotNfRig>(r, {}); }

}  // namespace sim::timing
