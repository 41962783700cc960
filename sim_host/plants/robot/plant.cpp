#include "sim/robot/plant.hpp"

#include <algorithm>
#include <cmath>

#include "hal/units.hpp"

namespace sim::robot {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
using A2 = std::array<double, 2>;
}  // namespace

hal::RobotSensorMsg Plant::sense() const {
  hal::RobotSensorMsg m;
  const double per_count = kTwoPi / static_cast<double>(hal::units::kEncoderCountsPerRev);
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    m.encoder_counts[i] = static_cast<std::int32_t>(std::llround(q_[k] / per_count));
    m.encoder_status[i] = hal::Status::kOk;
  }
  return m;
}

void Plant::actuate(const hal::RobotActuatorMsg& cmd) {
  const double lim[2] = {p_.tau_max1, p_.tau_max2};
  for (int i = 0; i < 2; ++i) {
    const double t = static_cast<double>(cmd.torque_mNm[i]) * hal::units::kTorquePerLsb;
    tau_[static_cast<std::size_t>(i)] = std::clamp(t, -lim[i], lim[i]);
  }
}

std::array<double, 2> Plant::accel(const A2& q, const A2& qd, const A2& tau) const {
  const double a1 = p_.p1(), a2 = p_.p2(), a3 = p_.p3();
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double m11 = a1 + 2.0 * a2 * c2, m12 = a3 + a2 * c2, m22 = a3;
  const double h = a2 * s2;
  const double r1 = tau[0] + h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) - p_.fd1 * qd[0];
  const double r2 = tau[1] - h * qd[0] * qd[0] - p_.fd2 * qd[1];
  const double det = m11 * m22 - m12 * m12;
  return {(m22 * r1 - m12 * r2) / det, (-m12 * r1 + m11 * r2) / det};
}

void Plant::advance(double dt) {
  const int n = std::max(1, p_.substeps);
  const double h = dt / n;
  for (int s = 0; s < n; ++s) {
    // State y = (q, q̇); RK4 with τ held.
    const A2 q0 = q_, v0 = qd_;
    const A2 k1a = accel(q0, v0, tau_);
    const A2 q1{q0[0] + 0.5 * h * v0[0], q0[1] + 0.5 * h * v0[1]};
    const A2 v1{v0[0] + 0.5 * h * k1a[0], v0[1] + 0.5 * h * k1a[1]};
    const A2 k2a = accel(q1, v1, tau_);
    const A2 q2{q0[0] + 0.5 * h * v1[0], q0[1] + 0.5 * h * v1[1]};
    const A2 v2{v0[0] + 0.5 * h * k2a[0], v0[1] + 0.5 * h * k2a[1]};
    const A2 k3a = accel(q2, v2, tau_);
    const A2 q3{q0[0] + h * v2[0], q0[1] + h * v2[1]};
    const A2 v3{v0[0] + h * k3a[0], v0[1] + h * k3a[1]};
    const A2 k4a = accel(q3, v3, tau_);
    for (std::size_t i = 0; i < 2; ++i) {
      q_[i] = q0[i] + h / 6.0 * (v0[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
      qd_[i] = v0[i] + h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
    }
  }
}

std::array<double, 2> Plant::x() const {
  return {p_.l1 * std::cos(q_[0]) + p_.l2 * std::cos(q_[0] + q_[1]),
          p_.l1 * std::sin(q_[0]) + p_.l2 * std::sin(q_[0] + q_[1])};
}

}  // namespace sim::robot
