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

// ---- Practical configuration of the same law (sampled at 400 Hz), docs/uuv.md
// "Practical configuration". mu / delta1 = 5 1/s sets the rate command during the flips at a
// velocity reversal (|w| ~ (mu / delta1) |v_lateral|, |v| <= 0.17 m/s: <= 0.7 rad/s, inside
// what 100 N m holds); the ball is then |(M - I) R' pd' + delta| / mu ~ 0.29 m.
inline constexpr double kKr = 1.0;        ///< 1/s
inline constexpr double kKz = 100.0;      ///< N m s (kz / J = 1.25 ... 2.5 1/s)
inline constexpr double kMu = 400.0;      ///< kg/s (mu / m = 1.5 ... 1.9 1/s)
inline constexpr double kDelta1 = 80.0;   ///< kg m/s
inline constexpr double kEps = 0.001;     ///< smooth norms (4.22)
inline constexpr double kEps1 = 40.0;     ///< robust term (4.21): residue in V_dot
inline constexpr double kEps2 = 40.0;     ///< robust term (4.30)
/// Caps of the robust gains. g1: the sampled-loop bound (kr + g1) dt <= 0.75, inactive
/// (rho1^2 / eps1 <= 11 1/s along the run), so (4.21) acts as the thesis wrote it. g2: in
/// double inactive as well (rho2^2 / eps2 stays far below it: the run is the same with
/// 7900 = the bound (kz + g2) dt / J_min <= 0.5), and in fixed point (max g2 3.1 N m s
/// along uuv-practical; with 7900 the fixed run is unsaturated too, docs/uuv.md).
inline constexpr double kG1Max = 299.0;   ///< 1/s
inline constexpr double kG2Max = 1000.0;  ///< N m s
inline constexpr double kTauV = 0.3;      ///< s, low-pass on the measured v
inline constexpr double kTauW = 0.02;     ///< s, low-pass on the measured w
inline constexpr double kTauP = 2.0;      ///< s, complementary position filter (continuous p)
inline constexpr double kTauPFix = 20.0;  ///< s, the same with acoustic fixes at 2 Hz

// ---- What the configuration guarantees on the thesis trajectory (gated by the scenarios
// and tests/closed_loop/uuv): steady |ep| ball (the bias 0.29 m + the robust residue
// sqrt(eps1 / kr) / mu = 16 mm + navigation bias) and the body-rate bound.
inline constexpr double kBallM = 0.35;           ///< m
inline constexpr double kRateBoundRadps = 0.8;   ///< rad/s

}  // namespace fw::uuv::practical
