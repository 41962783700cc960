// Node configuration of the robot arm (fw::app::RobotNode): loop rate, velocity estimator,
// torque limits and the controller of the scenarios robot-vfc and robot-nf. One definition:
// fw::app::RobotNodeConfig (fw/app/robot_node.hpp) takes its defaults from here, the flash
// images (firmware/images/robot_node.cpp) build their node from those defaults and a
// Scenario below, and the simulator's scenarios (sim_host/scenarios/robot vfc_config /
// nf_config, hence the in-process, CAN and PIL runs) start from the same.
//
// The controller gains, the velocity field, the navigation function and the initial
// estimates are the Params defaults of fw::robot::AdaptiveVelocityField and AdaptiveNavigation
// (the thesis's values, docs/robot.md). What depends on the arm is written here as the
// constants the images use: tests/unit/robot/robot_config_test.cpp checks they equal what the
// simulator's plant has (the motor limits) and what the CAN protocol says (the period).
#pragma once

#include <cstdint>

#include "hal/robot_msgs.hpp"

namespace fw::app {

/// Which of the two adaptive controllers of thesis ch. 2 the node runs.
enum class RobotMode : std::uint8_t { kVelocityField = 0, kNavigation = 1 };

namespace robot_config {

/// Loop period: 1 kHz (hal::kRobotPeriodUs, the cycle of the ROBOT_* frames).
inline constexpr std::uint32_t kPeriodUs = hal::kRobotPeriodUs;
inline constexpr double kDt = static_cast<double>(kPeriodUs) * 1e-6;  ///< [s]

/// Velocity estimate q̇ ≈ LPF((q_k − q_{k−1}) / dt): 2nd-order low-pass, corner 40 Hz (a
/// project choice: above the arm's closed-loop bandwidth, below the encoder's quantisation
/// noise at 1 kHz), damping 0.9 (vfc.cpp of the thesis).
inline constexpr double kVelocityWnRadS = 2.0 * 3.14159265358979323846 * 40.0;
inline constexpr double kVelocityZeta = 0.9;

/// Firmware torque limits [N·m], joint 1 and joint 2 (WAM joint 4): the motors' limits
/// (sim::robot::PlantParams tau_max1 / tau_max2), so the node never commands what the
/// amplifier would clip.
inline constexpr double kTauMaxNm[2] = {40.0, 20.0};

/// A scenario the robot node serves: its name on the bus and in the trace, and the
/// controller it runs.
struct Scenario {
  const char* name;
  RobotMode mode;
};
/// Adaptive velocity-field control (2.9)-(2.10) on the circular contour (thesis fig. 2.2-2.4).
inline constexpr Scenario kVfc{"robot-vfc", RobotMode::kVelocityField};
/// Adaptive navigation-function control (2.31)-(2.32) among four obstacles (fig. 2.5-2.8).
inline constexpr Scenario kNf{"robot-nf", RobotMode::kNavigation};

}  // namespace robot_config
}  // namespace fw::app
