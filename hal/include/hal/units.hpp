// Integer units of every signal crossing the HAL and the CAN bus. One definition for the
// firmware, the plant simulator and the DBC file (hal/can/*.dbc must agree; a test checks).
#pragma once

#include <cstdint>

namespace hal::units {

// Robot arm
constexpr std::int32_t kEncoderCountsPerRev = 4096;   ///< thesis Remark 3
constexpr double kTorquePerLsb = 1e-3;                ///< N·m per LSB (mN·m)
// Wing section
constexpr double kPitchPerLsb = 1e-6;                 ///< rad per LSB (µrad)
constexpr double kFlapAnglePerLsb = 1e-6;             ///< rad per LSB (µrad)
constexpr double kFlapRatePerLsb = 1e-5;              ///< rad/s per LSB (10 µrad/s)
// Underwater vehicle
constexpr double kPositionPerLsb = 1e-5;              ///< m per LSB (10 µm)
constexpr double kVelocityPerLsb = 1e-5;              ///< m/s per LSB
constexpr double kAngularRatePerLsb = 1e-5;           ///< rad/s per LSB
constexpr double kQuatPerLsb = 1.0 / 1073741824.0;    ///< 2^-30 (Q1.30)
constexpr double kThrustPerLsb = 0.1;                 ///< N per LSB (0.1 N)
constexpr double kBodyTorquePerLsb = 1e-2;            ///< N·m per LSB (10 mN·m)

}  // namespace hal::units
