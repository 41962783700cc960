// Messages of the UUV node for one control period (docs/architecture.md, "Scenario
// structure"): what the plant's navigation system publishes and what the node commands,
// as plain integers in the units of hal/units.hpp. The CAN protocol (hal/can) maps exactly
// these to frames, so --bus inproc and --bus vcan carry the same numbers.
//
// Loop rate: 400 Hz (kUuvPeriodUs). At 1 kHz the navigation solution alone does not fit 50 %
// of a 1 Mbit/s classical CAN bus (docs/can.md "Bus load"); the controller tracks as well at
// 400 Hz with its z-loop robust gain capped for that rate (docs/uuv.md "Loop rate").
//
// Raw payload per period (docs/uuv.md has the value ranges a packed frame layout needs):
//   UuvSensorMsg:   13 x int32 (p 3, v 3, w 3, q 4) + 1 byte validity = 53 bytes
//   UuvActuatorMsg:  4 x int32 (thrust, 3 torques)                    = 16 bytes
#pragma once

#include <cstdint>

#include "hal/devices.hpp"

namespace hal {

/// The UUV node's loop period (CAN cycle time of every UUV message, scenario rate).
inline constexpr std::uint32_t kUuvPeriodUs = 2500;

/// Measurement range of the navigation solution, raw |value| <= max (the CAN fields of
/// hal/can/protocol.hpp, one spare bit each): |p| < 83.9 m, |v| < 2.62 m/s, |w| < 83.9 rad/s.
/// The navigation sensor model clears a quantity's validity bit outside it, so in-process
/// and CAN runs see the same "invalid" (the codec would refuse the value as out of range).
inline constexpr std::int32_t kUuvNavPositionMaxRaw = (1 << 23) - 1;
inline constexpr std::int32_t kUuvNavVelocityMaxRaw = (1 << 18) - 1;
inline constexpr std::int32_t kUuvNavRateMaxRaw = (1 << 23) - 1;

/// Validity bits of the navigation solution (one bit per measured quantity).
enum UuvNavValid : std::uint8_t {
  kUuvNavPosition = 1U << 0,
  kUuvNavVelocity = 1U << 1,
  kUuvNavRate = 1U << 2,
  kUuvNavAttitude = 1U << 3,
  kUuvNavAll = 0x0F,
};

struct UuvSensorMsg {
  NavState nav{};               ///< p 10 um, v 1e-5 m/s, w 1e-5 rad/s, q Q1.30
  std::uint8_t valid = 0;       ///< UuvNavValid bits; the node needs all four
};

struct UuvActuatorMsg {
  ThrustCommand cmd{};          ///< thrust 0.1 N, torques 10 mN m
};

}  // namespace hal
