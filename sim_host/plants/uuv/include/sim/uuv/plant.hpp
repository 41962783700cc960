// The underactuated UUV plant, double precision (thesis (4.1)-(4.5), (4.43)-(4.46)):
//   q_dot from (4.1) (fw::quat_rate), p_dot = R(q) v                         (4.4)
//   M v_dot = -S(w) M v + h(v) + B1 u1                                      (4.5)
//   J w_dot = -S(v) M v - S(w) J w + g(w) + u2
//   h(v) = -[(h1 + h2|v1|) v1, (h3 + h4|v2|) v2, (h5 + h6|v3|) v3]'          (4.44)
//   g(w) = -[(g1 + g2|w1|) w1, (g3 + g4|w2|) w2, (g5 + g6|w3|) w3]'          (4.45)
// integrated with RK4 substeps and the quaternion renormalised after every substep.
//
// Actuators: thrust and torques arrive as integers (0.1 N, 10 mN m), are decoded and
// clamped to the physical limits (|u1| <= u1_max, |u2_i| <= u2_max_i); the plant reports
// whether it limited them. Sensors: the navigation solution (p, v, w, q) of the true state,
// optionally with white Gaussian noise, quantised to the HAL LSB (10 um, 1e-5 m/s,
// 1e-5 rad/s, 2^-30).
#pragma once

#include <cstdint>
#include <random>

#include "fw/core/eigen.hpp"
#include "fw/core/quaternion.hpp"
#include "hal/uuv_msgs.hpp"

namespace sim::uuv {

using Vec3d = fw::Vec3<double>;
using Vec13d = fw::Vec<double, 13>;

struct PlantParams {
  double m[3] = {215.0, 265.0, 265.0};                       ///< kg (4.46)
  double j[3] = {40.0, 80.0, 80.0};                          ///< kg m^2
  double h[6] = {70.0, 100.0, 100.0, 200.0, 200.0, 50.0};    ///< (4.46)
  double g[6] = {30.0, 50.0, 50.0, 100.0, 50.0, 100.0};      ///< (4.46)
  double u1_max = 2000.0;                                    ///< thrust limit, N
  double u2_max[3] = {2.0e5, 2.0e5, 2.0e5};                  ///< torque limits, N m (docs/uuv.md)
  int substeps = 4;                                          ///< RK4 substeps per period
  // Navigation noise (1 sigma, white, per period); 0 = quantisation only.
  double sigma_p = 0.0;   ///< m
  double sigma_v = 0.0;   ///< m/s
  double sigma_w = 0.0;   ///< rad/s
  double sigma_q = 0.0;   ///< per quaternion component (renormalised)
  std::uint32_t seed = 1;
  // Navigation bias (constant): added to p (m, inertial), v (m/s, body), w (rad/s, body);
  // bias_att is a small rotation (rad, body axes) applied to the reported attitude.
  double bias_p[3] = {0.0, 0.0, 0.0};
  double bias_v[3] = {0.0, 0.0, 0.0};
  double bias_w[3] = {0.0, 0.0, 0.0};
  double bias_att[3] = {0.0, 0.0, 0.0};
  /// Position fixes (acoustic positioning), Hz; 0 = the position is measured every period.
  /// Between fixes the reported position is dead-reckoned from the reported attitude and
  /// velocity, p_nav += R(q_nav) v_nav dt; at a fix it is reset to p + bias_p + noise(sigma_fix).
  double fix_rate_hz = 0.0;
  double sigma_fix = 0.0;  ///< m, per axis, at each fix
};

/// The thesis plant (4.46) with the actuator authority of a real vehicle of its size
/// (fw/control/uuv/practical.hpp): |u1| <= 300 N, |u2_i| <= 100 N m.
PlantParams vehicle_params();

struct PlantState {
  Vec3d p = Vec3d::Zero();
  Vec3d v = Vec3d::Zero();
  Vec3d w = Vec3d::Zero();
  fw::Quat<double> q;

  Vec13d pack() const;
  static PlantState unpack(const Vec13d& x);
};

class Plant {
 public:
  Plant(const PlantParams& p, const PlantState& x0);

  hal::UuvSensorMsg sense();
  void actuate(const hal::UuvActuatorMsg& msg);
  /// Apply physical inputs directly (tests); still clamped to the limits.
  void actuate_physical(double u1, const Vec3d& u2);
  void advance(double dt);

  const PlantState& state() const { return x_; }
  void set_state(const PlantState& x) { x_ = x; }
  const PlantParams& params() const { return p_; }
  double u1() const { return u1_; }
  const Vec3d& u2() const { return u2_; }
  bool limited_u1() const { return lim_u1_; }
  bool limited_u2() const { return lim_u2_; }

  /// Right-hand side of (4.1)-(4.5) for inputs u1, u2.
  static Vec13d deriv(const PlantParams& p, const Vec13d& x, double u1, const Vec3d& u2);
  static Vec3d h_of(const PlantParams& p, const Vec3d& v);
  static Vec3d g_of(const PlantParams& p, const Vec3d& w);
  /// One RK4 step of length dt (negative allowed: tests integrate backwards).
  static PlantState integrate(const PlantParams& p, const PlantState& x, double u1, const Vec3d& u2, double dt,
                              int substeps);

 private:
  PlantParams p_;
  PlantState x_;
  double u1_ = 0.0;
  Vec3d u2_ = Vec3d::Zero();
  bool lim_u1_ = false;
  bool lim_u2_ = false;
  long period_ = 0;        ///< periods advanced (sense() at period k is at t = k dt)
  double dt_ = 0.0;        ///< last period
  bool have_nav_p_ = false;
  long last_fix_ = -1;
  Vec3d nav_p_ = Vec3d::Zero();  ///< dead-reckoned position (fix_rate_hz > 0)
  std::mt19937 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

/// Quantise to an integer LSB with rounding, clamped to the int32 range.
std::int32_t to_lsb(double x, double per_lsb);

}  // namespace sim::uuv
