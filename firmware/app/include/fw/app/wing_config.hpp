// Node configuration of the wing (fw::app::WingNode): loop rate, controller parameters and the
// switch-on of the scenarios wing-u20 and wing-u15-lco. One definition: the flash images
// (firmware/images/wing_node.cpp) build their node from it, and the simulator's scenarios
// (sim_host/scenarios/wing make_config, hence the in-process, CAN and PIL runs) take it from
// here.
//
// The gains, update-law options and plausibility ranges are the FlutterParams defaults
// (docs/wing.md "Chosen values"). What depends on the scenario is the freestream U (the
// design model of the backstepping, the actuator extension's U^4 term) and the switch-on.
// What depends on the plant (the servo the actuator extension (3.48) assumes known, the flap
// travel, the wing's design model) is written here as the constants the images use, and
// tests/unit/wing/wing_config_test.cpp checks they equal what the simulator's plant has.
#pragma once

#include <cstdint>

#include "fw/control/wing/flutter_controller.hpp"
#include "hal/wing_msgs.hpp"

namespace fw::app::wing_config {

/// Loop period: 1 kHz (hal::kWingPeriodUs, the cycle of the WING_* frames).
inline constexpr std::uint32_t kPeriodUs = hal::kWingPeriodUs;
inline constexpr double kDt = static_cast<double>(kPeriodUs) * 1e-6;  ///< [s] (the filters are discretised for it)

/// The flap servo the actuator extension (3.48) is designed for: wn = 100 rad/s, zeta = 0.7
/// (the plant's servo, sim::wing::PlantConfig servo_wn / servo_zeta).
inline constexpr double kServoP1 = 140.0;    ///< 2 zeta wn [1/s]
inline constexpr double kServoP2 = 10000.0;  ///< wn^2 [1/s^2]
/// Flap command limit [rad]: the servo's travel, +-15 deg (PlantConfig travel).
inline constexpr double kTravel = 0.26;

/// A scenario the wing node serves: the freestream it is designed for and when it closes the
/// loop (before that the node runs open loop: the K-filters run, the flap command is 0).
struct Scenario {
  const char* name;
  double U;               ///< freestream [m/s]
  double control_on_s;    ///< switch-on time [s]
};
/// Above the flutter speed: the loop is closed from the first period (thesis fig. 3.2).
inline constexpr Scenario kU20{"wing-u20", 20.0, 0.0};
/// Below it in a limit cycle: open loop for 15 s, then the controller suppresses the LCO
/// (thesis figs. 3.3-3.4).
inline constexpr Scenario kU15Lco{"wing-u15-lco", 15.0, 15.0};

/// The scenario of this name, or nullptr.
inline const Scenario* find_scenario(const char* name) {
  const Scenario* all[2] = {&kU20, &kU15Lco};
  for (const Scenario* s : all) {
    const char* a = s->name;
    const char* b = name;
    while (*a != '\0' && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == *b) return s;
  }
  return nullptr;
}

/// First period k with the loop closed: k dt >= control_on_s, with the simulator's 1e-9 s
/// tolerance so that k = 15000 switches on at 15 s despite the rounding of k * 1e-3.
inline std::uint32_t control_on_period(const Scenario& s) {
  const double on = s.control_on_s - 1e-9;
  if (!(on > 0.0)) return 0U;
  auto k = static_cast<std::uint32_t>(on / kDt);  // within one period of the answer
  while (k > 0U && static_cast<double>(k - 1U) * kDt >= on) --k;
  while (static_cast<double>(k) * kDt < on) ++k;
  return k;
}

/// The controller parameters of scenario s: FlutterParams defaults, the design model at the
/// scenario's U (the thesis wing, WingParams defaults: the plant's, no model mismatch), the
/// servo and travel above, the 1 kHz discretisation.
inline fw::wing::FlutterParams flutter_params(const Scenario& s) {
  fw::wing::FlutterParams p;
  p.ab.U = s.U;
  p.ab.dt = kDt;
  p.ab.wing = fw::wing::WingParams{};
  p.act.p1 = kServoP1;
  p.act.p2 = kServoP2;
  p.travel = kTravel;
  return p;
}

}  // namespace fw::app::wing_config
