// Messages of the wing system (docs/architecture.md, "Scenario structure"): everything the
// plant publishes for period k and everything the node commands, as plain integer structs in
// the units of hal/units.hpp. The CAN protocol (hal/can) maps exactly these to frames.
#pragma once

#include <cstdint>

namespace hal {

/// The wing node's loop period: 1 kHz (CAN cycle time of the WING_SYNC, WING_PITCH, WING_FLAP
/// and WING_FLAP_CMD frames; the K-filters are discretised for it).
inline constexpr std::uint32_t kWingPeriodUs = 1000;

struct WingSensorMsg {
  std::int32_t pitch_urad = 0;           ///< pitch alpha, µrad (sensor resolution modelled in the plant)
  std::int32_t flap_angle_urad = 0;      ///< measured flap angle beta, µrad
  std::int32_t flap_rate_10urad_s = 0;   ///< measured flap rate, 10 µrad/s
  std::uint8_t pitch_valid = 0;          ///< 1 = fresh and valid this period
  std::uint8_t flap_valid = 0;           ///< 1 = fresh and valid this period
};

struct WingActuatorMsg {
  std::int32_t flap_cmd_urad = 0;        ///< flap servo position command, µrad
};

}  // namespace hal
