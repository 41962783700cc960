// A small closed loop that fits in a target test: the controller (scalar S) on an embedded
// double-precision model of the arm (the firmware model (2.45)-(2.47) at the simulator's
// true parameters, RK4 with 10 substeps per 1 ms period, zero-order-hold torque, controller
// fed the exact state). Run on the host by robot_target_reference_test (which produced
// robot_reference.hpp) and under QEMU by robot_target_test, which compares the two.
#pragma once

#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/control/robot/two_link_model.hpp"
#include "fw/core/eigen.hpp"

namespace robot_target {

struct Result {
  double q[2];
  double qd[2];
  double tau[2];
  double theta[5];
  int failures;  ///< controller steps with a non-kOk status
};

/// The simulator's true θ (sim::robot::PlantParams defaults, docs/robot.md).
inline fw::robot::Theta<double> theta_true() {
  fw::robot::Theta<double> t;
  t << 1.851374, 0.46872, 0.2516, 6.8, 3.8;
  return t;
}

template <class Ctrl, typename S>
Result run(const double q0[2], int steps) {
  using D2 = fw::Vec2<double>;
  const fw::robot::Theta<double> th = theta_true();
  const double dt = 1e-3;
  typename Ctrl::Params p;
  p.dt = S(dt);
  Ctrl c(p);
  D2 q(q0[0], q0[1]);
  D2 qd = D2::Zero();
  Result r{};
  const int sub = 10;
  const double h = dt / sub;
  for (int k = 0; k < steps; ++k) {
    typename Ctrl::Input in;
    in.q = q.cast<S>();
    in.qd = qd.cast<S>();
    const typename Ctrl::Output o = c.step(in);
    if (o.status != fw::robot::Status::kOk) ++r.failures;
    const D2 tau = o.tau.template cast<double>();
    r.tau[0] = tau(0);
    r.tau[1] = tau(1);
    for (int s = 0; s < sub; ++s) {
      D2 a1, a2, a3, a4;
      fw::robot::forward_dynamics(th, q, qd, tau, a1);
      const D2 v1 = qd + a1 * (h / 2);
      fw::robot::forward_dynamics(th, D2(q + qd * (h / 2)), v1, tau, a2);
      const D2 v2 = qd + a2 * (h / 2);
      fw::robot::forward_dynamics(th, D2(q + v1 * (h / 2)), v2, tau, a3);
      const D2 v3 = qd + a3 * h;
      fw::robot::forward_dynamics(th, D2(q + v2 * h), v3, tau, a4);
      q += (qd + v1 * 2.0 + v2 * 2.0 + v3) * (h / 6);
      qd += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6);
    }
  }
  r.q[0] = q(0);
  r.q[1] = q(1);
  r.qd[0] = qd(0);
  r.qd[1] = qd(1);
  const fw::robot::Theta<S> est = c.theta_hat();
  for (int i = 0; i < 5; ++i) r.theta[i] = static_cast<double>(est(i));
  return r;
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kSteps = 200;  ///< 0.2 s at 1 kHz
inline const double* vfc_q0() {
  static const double q[2] = {0.0 * kDeg, 60.0 * kDeg};  // (2.53)
  return q;
}
inline const double* nf_q0() {
  static const double q[2] = {58.84 * kDeg, -140.72 * kDeg};  // (2.56)
  return q;
}

inline Result vfc_float() { return run<fw::robot::AdaptiveVelocityField<float>, float>(vfc_q0(), kSteps); }
inline Result vfc_double() { return run<fw::robot::AdaptiveVelocityField<double>, double>(vfc_q0(), kSteps); }
inline Result nf_float() { return run<fw::robot::AdaptiveNavigation<float>, float>(nf_q0(), kSteps); }
inline Result nf_double() { return run<fw::robot::AdaptiveNavigation<double>, double>(nf_q0(), kSteps); }

}  // namespace robot_target
