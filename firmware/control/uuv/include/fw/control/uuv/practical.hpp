// The UUV as a real vehicle of the thesis's size, and the configuration of the thesis law
// (RobustTracking, (4.7)-(4.34)) that tracks the thesis trajectory (4.47) within its limits
// at the node's 400 Hz on a real navigation solution. docs/uuv.md "Practical configuration"
// has the reasoning, the error-bound argument and the measurements. The thesis gains (4.49)
// stay the RobustTracking::Params defaults (scenario uuv-track).
#pragma once

namespace fw::uuv::practical {

// ---- Vehicle: thesis mass and inertia (4.46), M = diag(215, 265, 265) kg,
// J = diag(40, 80, 80) kg m^2 (a ~2 m, 215 kg hull: radius of gyration sqrt(80/265) = 0.55 m).
/// Main thruster, N: a ~1 kW electric thruster; holds 1.45 m/s against the surge drag
/// (4.44), (70 + 100 |u|) u = 300 N.
inline constexpr double kThrustMaxN = 300.0;
/// Torque per axis, N m: a pair of 70 N tunnel (or vectored) thrusters at +-0.7 m on the
/// 2 m hull. With the damping (4.45) the steady rate it can hold is < 0.8 rad/s in pitch
/// and yaw, < 1.5 rad/s in roll; angular acceleration <= 2.5 rad/s^2.
inline constexpr double kTorqueMaxNm = 100.0;

// ---- Practical configuration of the same law (sampled at 400 Hz).
inline constexpr double kKr = 2.0;        ///< 1/s
inline constexpr double kKz = 150.0;      ///< N m s (kz / J = 1.9 ... 3.8 1/s)
inline constexpr double kMu = 300.0;      ///< kg/s (mu / m = 1.1 ... 1.4 1/s)
inline constexpr double kDelta1 = 20.0;   ///< kg m/s
inline constexpr double kEps = 0.001;     ///< smooth norms (4.22)
inline constexpr double kEps1 = 40.0;     ///< robust term (4.21)
inline constexpr double kEps2 = 40.0;     ///< robust term (4.30)
inline constexpr double kG1Max = 100.0;   ///< 1/s, sampled bound of the r-loop robust gain
inline constexpr double kG2Max = 100.0;   ///< N m s, sampled bound of the z-loop robust gain
inline constexpr double kTauV = 0.0;      ///< s, low-pass on the measured v
inline constexpr double kTauW = 0.0;      ///< s, low-pass on the measured w

// ---- What the configuration guarantees on the thesis trajectory (gated by the scenario
// and tests/closed_loop/uuv): steady |ep| ball and body-rate bound.
inline constexpr double kBallM = 0.25;           ///< m
inline constexpr double kRateBoundRadps = 1.0;   ///< rad/s

}  // namespace fw::uuv::practical
