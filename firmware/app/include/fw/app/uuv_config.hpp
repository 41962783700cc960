// Node configuration of the UUV (fw::app::UuvNode) in scenario uuv-track: loop rate, step
// budget and controller parameters. The flash images (firmware/images/uuv_node.cpp) build
// their node from it; the simulator's scenario (sim::uuv::scenario_config in
// sim_host/scenarios/uuv/include/sim/uuv/track.hpp) takes its rate and robust-gain cap from
// here, and tests/unit/uuv/uuv_config_test.cpp checks that the parameters the simulator
// derives from its configuration (sim::uuv::controller_params) equal track_params below.
//
// The gains (thesis (4.49)), the model (M, J of (4.46)), the constant 50 % guesses (4.48)
// and the actuator limits are the RobustTracking::Params defaults. The guesses and limits
// depend on the plant: the simulator computes them from its plant (0.5 x h, g, J; u1_max,
// u2_max), and the test above is what ties the two.
#pragma once

#include <cstdint>

#include "fw/control/uuv/robust_tracking.hpp"
#include "hal/uuv_msgs.hpp"

namespace fw::app::uuv_config {

/// Loop period: 400 Hz (hal::kUuvPeriodUs; at 1 kHz the navigation frames do not fit 50 % of
/// a 1 Mbit/s bus, docs/can.md "Bus load").
inline constexpr std::uint32_t kPeriodUs = hal::kUuvPeriodUs;
inline constexpr double kRateHz = 1e6 / static_cast<double>(kPeriodUs);
inline constexpr double kDt = 1.0 / kRateHz;  ///< [s]
/// Read + step budget of the loop: half the period (the write phase and the bus keep the rest).
inline constexpr std::uint32_t kStepBudgetNs = kPeriodUs * 1000U / 2U;

/// Sampled-data caps of the robust gains at 400 Hz (RobustTracking header). g1: the rate rule
/// 0.8 / dt - kr = 320 - 600 < 0, so 0 (kr dt = 1.5 already exceeds the monotone bound).
/// g2: (kz + g2_max) dt / J_min = 0.1; the 1 kHz rule 0.5 J_min / dt - kz would give 7400,
/// which saturates the torque 3.9 s of 120 s at 400 Hz (docs/uuv.md "Loop rate").
inline constexpr double kG1Max = 0.0;     ///< [1/s]
inline constexpr double kG2Max = 1000.0;  ///< [N m s]

/// The controller parameters of uuv-track in scalar S, the control period kDt included
/// (fw::app::UuvNode sets Params::dt from the same kDt, its period_s).
template <typename S>
inline typename fw::uuv::RobustTracking<S>::Params track_params() {
  typename fw::uuv::RobustTracking<S>::Params p;
  p.dt = S(kDt);
  p.g1_max = S(kG1Max);
  p.g2_max = S(kG2Max);
  return p;
}

}  // namespace fw::app::uuv_config
