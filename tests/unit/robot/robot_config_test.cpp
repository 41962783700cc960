// The robot node's configuration is the firmware's (fw/app/robot_config.hpp) and the simulator
// takes it: every robot scenario runs the firmware's period, velocity filter and torque limits,
// the plant's motor limits are the firmware's, and the scenario names and controllers are the
// ones the flash images serve. The CAN protocol's cycle times (hence the DBC generated from it)
// are each node configuration's period, for all three systems.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "fw/app/robot_config.hpp"
#include "fw/app/uuv_config.hpp"
#include "fw/app/wing_config.hpp"
#include "hal/can/protocol.hpp"
#include "sim/robot/definition.hpp"
#include "sim/robot/scenario.hpp"

namespace rc = fw::app::robot_config;

TEST(RobotConfig, EveryScenarioRunsTheFirmwareConfiguration) {
  const sim::robot::ScenarioConfig all[] = {sim::robot::vfc_config(), sim::robot::nf_config(),
                                            sim::robot::vfc_adapt_config(), sim::robot::nf_adapt_config()};
  for (const sim::robot::ScenarioConfig& c : all) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.dt_s, rc::kDt);
    EXPECT_EQ(c.node.dt_s, rc::kDt);
    EXPECT_EQ(std::lround(c.dt_s * 1e6), static_cast<long>(rc::kPeriodUs));
    EXPECT_EQ(sim::robot::Definition::loop_config(c).period_ns, rc::kPeriodUs * 1000U);
    EXPECT_EQ(c.node.velocity_wn_rad_s, rc::kVelocityWnRadS);
    EXPECT_EQ(c.node.velocity_zeta, rc::kVelocityZeta);
    EXPECT_EQ(c.node.tau_max[0], rc::kTauMaxNm[0]);
    EXPECT_EQ(c.node.tau_max[1], rc::kTauMaxNm[1]);
    EXPECT_EQ(c.node.mode, c.mode);
  }
}

TEST(RobotConfig, ScenarioNamesAndControllersAreTheImages) {
  const sim::robot::ScenarioConfig v = sim::robot::vfc_config();
  const sim::robot::ScenarioConfig n = sim::robot::nf_config();
  EXPECT_STREQ(v.name.c_str(), rc::kVfc.name);
  EXPECT_EQ(v.mode, rc::kVfc.mode);
  EXPECT_STREQ(n.name.c_str(), rc::kNf.name);
  EXPECT_EQ(n.mode, rc::kNf.mode);
  EXPECT_EQ(sim::robot::vfc_adapt_config().mode, rc::kVfc.mode);
  EXPECT_EQ(sim::robot::nf_adapt_config().mode, rc::kNf.mode);
}

// The firmware limits are the motors' (the node never commands what the plant would clip).
TEST(RobotConfig, TorqueLimitsAreThePlantMotors) {
  const sim::robot::ScenarioConfig c = sim::robot::vfc_config();
  EXPECT_EQ(rc::kTauMaxNm[0], c.plant.tau_max1);
  EXPECT_EQ(rc::kTauMaxNm[1], c.plant.tau_max2);
  // ...and the ROBOT_TORQUE signals carry them.
  const hal::can::MessageDef* mp = hal::can::find_message(hal::can::make_id(hal::can::Node::kRobot, hal::can::kMsgCommand0));
  ASSERT_NE(mp, nullptr);
  const hal::can::MessageDef& m = *mp;
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(static_cast<double>(m.signals[i].max_raw) * m.signals[i].scale, rc::kTauMaxNm[i]) << m.signals[i].name;
  }
}

// Every periodic message of a node (SYNC, sensors, commands; STATUS and TIMING have their own
// 10 ms / 100 ms) cycles at that node's configured period.
TEST(NodeConfigs, ProtocolCyclesAreTheConfiguredPeriods) {
  struct Sys {
    hal::can::Node node;
    std::uint32_t period_us;
  };
  const Sys systems[] = {{hal::can::Node::kRobot, rc::kPeriodUs},
                         {hal::can::Node::kWing, fw::app::wing_config::kPeriodUs},
                         {hal::can::Node::kUuv, fw::app::uuv_config::kPeriodUs}};
  for (const Sys& s : systems) {
    int periodic = 0;
    for (const hal::can::MessageDef& m : hal::can::kMessages) {
      if (hal::can::node_of(m.id) != static_cast<std::uint8_t>(s.node)) continue;
      if (hal::can::msg_of(m.id) >= hal::can::kMsgStatus) continue;
      EXPECT_EQ(m.cycle_us, s.period_us) << m.name;
      ++periodic;
    }
    EXPECT_GE(periodic, 3) << "node " << static_cast<int>(s.node);
  }
}
