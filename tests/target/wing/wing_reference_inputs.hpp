// Deterministic input sequence shared by the host reference generator
// (tests/unit/wing/target_reference_test.cpp) and the QEMU step test (wing_target_test.cpp):
// a decaying 9 rad/s pitch oscillation and a 5 rad/s flap motion, U = 20 m/s, control on.
#pragma once

#include "fw/control/wing/flutter_controller.hpp"

namespace wing_ref {

constexpr int kSteps = 2000;       ///< 2 s at 1 kHz
constexpr int kEvery = 100;        ///< one reference value every 100 steps
constexpr int kNumRef = kSteps / kEvery;

inline fw::wing::FlutterParams params() {
  fw::wing::FlutterParams p;
  p.ab.U = 20.0;
  p.ab.dt = 1e-3;
  p.act.p1 = 140.0;
  p.act.p2 = 10000.0;
  return p;
}

template <typename S>
typename fw::wing::FlutterController<S>::Input input_at(int k) {
  typename fw::wing::FlutterController<S>::Input in;
  const double t = static_cast<double>(k) * 1e-3;
  in.y = S(0.1 * fw::exp(-0.5 * t) * fw::cos(9.0 * t));
  in.beta = S(0.02 * fw::sin(5.0 * t));
  in.beta_dot = S(0.1 * fw::cos(5.0 * t));
  in.control_on = true;
  return in;
}

}  // namespace wing_ref
