// Messages of the robot arm node (docs/architecture.md "Scenario structure"): what the plant
// publishes for period k and what the node commands. Plain integer structs in the units of
// hal/units.hpp; the CAN protocol (hal/can) maps exactly these to frames, so in-process and
// CAN runs carry the same numbers.
#pragma once

#include <cstdint>

#include "hal/status.hpp"

namespace hal {

/// The robot node's loop period: 1 kHz, the thesis's sampling rate on the WAM (CAN cycle time
/// of the ROBOT_SYNC, ROBOT_ENC and ROBOT_TORQUE frames).
inline constexpr std::uint32_t kRobotPeriodUs = 1000;

struct RobotSensorMsg {
  std::int32_t encoder_counts[2] = {0, 0};  ///< joints 1, 2 (WAM joints 1, 4); kEncoderCountsPerRev per rev, 0 = q 0
  Status encoder_status[2] = {Status::kNoData, Status::kNoData};
};

struct RobotActuatorMsg {
  std::int32_t torque_mNm[2] = {0, 0};  ///< motor torque commands, mN·m
};

}  // namespace hal
