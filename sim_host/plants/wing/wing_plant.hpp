// Wing-section plant (double): the nonlinear 2-DOF plunge/pitch model (3.1)-(3.2) with the
// quintic pitch stiffness (3.50), the 2nd-order flap servo (3.44) with travel and rate limits,
// RK4 substeps, and the sensor models (pitch: 16-bit absolute encoder; flap: the servo's
// 16-bit position encoder and a 1e-3 rad/s rate output). No reference to the controller: the
// dynamics are written here directly from (3.1)-(3.2) (fw::wing::WingParams only carries the
// thesis numbers).
#pragma once

#include <array>

#include "fw/control/wing/output_feedback_model.hpp"
#include "hal/wing_msgs.hpp"

namespace sim::wing {

struct PlantConfig {
  fw::wing::WingParams wing{};
  double U = 20.0;                 ///< freestream [m/s]
  bool servo = true;               ///< false: beta = command (no servo dynamics, travel still clamped)
  /// true (with servo = false): the thesis's ideal flap of (3.39), beta = command with no
  /// travel and no rate limit (the run's flap angle is bounded only by the command word).
  bool unlimited = false;
  double servo_wn = 100.0;         ///< servo natural frequency [rad/s] (p2 = wn^2)
  double servo_zeta = 0.7;         ///< servo damping (p1 = 2 zeta wn)
  double travel = 0.26;            ///< flap travel +- [rad] (15 deg)
  double rate_limit = 10.0;        ///< flap rate limit +- [rad/s]
  int pitch_encoder_bits = 16;     ///< absolute encoder counts per rev = 2^bits
  int flap_encoder_bits = 16;
  double flap_rate_lsb = 1e-3;     ///< servo rate output resolution [rad/s]
  int substeps = 10;               ///< RK4 substeps per control period
  double h0 = 0.0, alpha0 = 0.1, hd0 = 0.0, alphad0 = 0.0;  ///< initial state (3.51)
  double p1() const { return 2.0 * servo_zeta * servo_wn; }
  double p2() const { return servo_wn * servo_wn; }
};

class WingPlant {
 public:
  /// z = [h, alpha, hdot, alphadot, beta, betadot]
  using Z = std::array<double, 6>;

  explicit WingPlant(const PlantConfig& c);

  hal::WingSensorMsg sense() const;
  void actuate(const hal::WingActuatorMsg& m);
  void advance(double dt);

  const Z& z() const { return z_; }
  double t() const { return t_; }
  double command() const { return u_; }  ///< applied (post-limit) flap command [rad]
  const PlantConfig& config() const { return c_; }
  void set_state(const Z& z) { z_ = z; }

  /// Physical right-hand side (3.1)-(3.2) + servo (3.44) for flap command u (public for tests).
  Z rhs(const Z& z, double u) const;
  double pitch_lsb() const;
  double flap_lsb() const;

 private:
  void limit(Z& z) const;
  double ideal_flap(double u) const;  ///< servo = false: the flap angle for command u
  PlantConfig c_;
  Z z_{};
  double u_ = 0.0;
  double t_ = 0.0;
};

}  // namespace sim::wing
