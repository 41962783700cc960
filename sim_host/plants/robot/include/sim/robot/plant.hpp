// The 2-link WAM plant (thesis (2.45)-(2.47), WAM joints 1 and 4, others locked), double
// precision, RK4 with substeps, zero-order-hold torque. Written from the link masses and
// lengths (Lagrange), independently of the firmware's regressor model, so a closed-loop run
// also checks the controller's model:
//   M = [a1 + 2 a2 c2, a3 + a2 c2; a3 + a2 c2, a3],  h = a2 s2
//   c(q, q̇) = [-h (2 q̇1 q̇2 + q̇2²), h q̇1²],   q̈ = M⁻¹ (τ − c − Fd q̇)
//   a1 = I1 + m1 lc1² + Jr1 + I2 + m2 (l1² + lc2²) + Jr2,  a2 = m2 l1 lc2,  a3 = I2 + m2 lc2² + Jr2
// (a1, a2, a3) are the thesis's true (p1, p2, p3). A point payload mp at the tip (distance l2
// from joint 2) adds mp (l1² + l2²), mp l1 l2, mp l2² to them. Sensors: absolute joint encoders,
// 4096 counts/rev, rounded to the nearest count. Actuators: motor torque saturation.
#pragma once

#include <array>

#include "hal/robot_msgs.hpp"

namespace sim::robot {

struct PlantParams {
  // Link 1: WAM upper arm (links 2, 3 locked) rotating about joint 1.
  double m1 = 5.0;     ///< kg
  double lc1 = 0.20;   ///< m, joint 1 axis to link-1 centre of mass
  double I1 = 0.10;    ///< kg m², about the link-1 centre of mass
  double Jr1 = 0.21;   ///< kg m², joint-1 motor rotor reflected through the cable drive
  // Link 2: forearm (link 4) with the locked wrist (links 5-7).
  double m2 = 3.5;
  double lc2 = 0.24;
  double I2 = 0.02;
  double Jr2 = 0.03;
  double l1 = 0.558;   ///< (2.51)
  double l2 = 0.291;
  double fd1 = 6.8;    ///< viscous friction N m s/rad (thesis)
  double fd2 = 3.8;
  double tau_max1 = 40.0;  ///< motor torque limits N m (project choice)
  double tau_max2 = 20.0;
  int substeps = 10;       ///< RK4 substeps per control period
  double payload_kg = 0.0;  ///< point mass at the tool point (end of link 2), unknown to the controller

  double p1() const {
    return I1 + m1 * lc1 * lc1 + Jr1 + I2 + m2 * (l1 * l1 + lc2 * lc2) + Jr2 + payload_kg * (l1 * l1 + l2 * l2);
  }
  double p2() const { return m2 * l1 * lc2 + payload_kg * l1 * l2; }
  double p3() const { return I2 + m2 * lc2 * lc2 + Jr2 + payload_kg * l2 * l2; }
};

class Plant {
 public:
  explicit Plant(const PlantParams& p = PlantParams{}) : p_(p) {}

  void reset(const std::array<double, 2>& q0, const std::array<double, 2>& qd0 = {0.0, 0.0}) {
    q_ = q0;
    qd_ = qd0;
    tau_ = {0.0, 0.0};
  }

  /// Sensor message for the current instant (encoder counts, rounded).
  hal::RobotSensorMsg sense() const;
  /// Apply the node's command (mN·m), clamped to the motor limits; held for the period.
  void actuate(const hal::RobotActuatorMsg& cmd);
  /// Integrate dt with p_.substeps RK4 steps.
  void advance(double dt);

  const std::array<double, 2>& q() const { return q_; }
  const std::array<double, 2>& qd() const { return qd_; }
  const std::array<double, 2>& tau() const { return tau_; }  ///< applied (post-limit) torque
  std::array<double, 2> x() const;                            ///< end effector
  const PlantParams& params() const { return p_; }
  std::array<double, 5> theta() const { return {p_.p1(), p_.p2(), p_.p3(), p_.fd1, p_.fd2}; }
  /// q̈ at (q, q̇, τ).
  std::array<double, 2> accel(const std::array<double, 2>& q, const std::array<double, 2>& qd,
                              const std::array<double, 2>& tau) const;

 private:
  PlantParams p_;
  std::array<double, 2> q_{0.0, 0.0};
  std::array<double, 2> qd_{0.0, 0.0};
  std::array<double, 2> tau_{0.0, 0.0};
};

}  // namespace sim::robot
