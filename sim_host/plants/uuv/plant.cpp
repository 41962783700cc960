#include "sim/uuv/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fw/core/integrators.hpp"
#include "fw/control/uuv/practical.hpp"
#include "hal/units.hpp"

namespace sim::uuv {

Vec13d PlantState::pack() const {
  Vec13d x;
  x << p, v, w, q.w, q.v;
  return x;
}

PlantState PlantState::unpack(const Vec13d& x) {
  PlantState s;
  s.p = x.segment<3>(0);
  s.v = x.segment<3>(3);
  s.w = x.segment<3>(6);
  s.q.w = x(9);
  s.q.v = x.segment<3>(10);
  return s;
}

std::int32_t to_lsb(double x, double per_lsb) {
  const double n = std::nearbyint(x / per_lsb);
  const double lo = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  const double hi = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  if (!(n > lo)) return std::numeric_limits<std::int32_t>::min();
  if (!(n < hi)) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(n);
}

PlantParams vehicle_params() {
  PlantParams p;
  p.u1_max = fw::uuv::practical::kThrustMaxN;
  for (double& u : p.u2_max) u = fw::uuv::practical::kTorqueMaxNm;
  return p;
}

Plant::Plant(const PlantParams& p, const PlantState& x0) : p_(p), x_(x0), rng_(p.seed) { x_.q.normalize(); }

Vec3d Plant::h_of(const PlantParams& p, const Vec3d& v) {
  Vec3d h;
  for (int i = 0; i < 3; ++i) h(i) = -(p.h[2 * i] + p.h[2 * i + 1] * std::fabs(v(i))) * v(i);
  return h;
}

Vec3d Plant::g_of(const PlantParams& p, const Vec3d& w) {
  Vec3d g;
  for (int i = 0; i < 3; ++i) g(i) = -(p.g[2 * i] + p.g[2 * i + 1] * std::fabs(w(i))) * w(i);
  return g;
}

Vec13d Plant::deriv(const PlantParams& p, const Vec13d& x, double u1, const Vec3d& u2) {
  const PlantState s = PlantState::unpack(x);
  Vec3d mv, jw;
  for (int i = 0; i < 3; ++i) {
    mv(i) = p.m[i] * s.v(i);
    jw(i) = p.j[i] * s.w(i);
  }
  const Vec3d h = h_of(p, s.v);
  const Vec3d g = g_of(p, s.w);
  Vec3d fv = -(fw::skew(s.w) * mv) + h;
  fv(0) += u1;
  const Vec3d fw_ = -(fw::skew(s.v) * mv) - fw::skew(s.w) * jw + g + u2;
  const fw::Quat<double> qd = fw::quat_rate(s.q, s.w);
  Vec13d d;
  d.segment<3>(0) = fw::rotation(s.q) * s.v;
  for (int i = 0; i < 3; ++i) {
    d(3 + i) = fv(i) / p.m[i];
    d(6 + i) = fw_(i) / p.j[i];
  }
  d(9) = qd.w;
  d.segment<3>(10) = qd.v;
  return d;
}

PlantState Plant::integrate(const PlantParams& p, const PlantState& x0, double u1, const Vec3d& u2, double dt,
                            int substeps) {
  const int n = std::max(1, substeps);
  const double h = dt / n;
  Vec13d x = x0.pack();
  auto f = [&](double, const Vec13d& y) -> Vec13d { return deriv(p, y, u1, u2); };
  for (int k = 0; k < n; ++k) {
    x = fw::rk4_step(f, x, 0.0, h);
    const double qn = std::sqrt(x.segment<4>(9).squaredNorm());
    x.segment<4>(9) /= qn;  // renormalise: |q| = 1 is an invariant of (4.1)
  }
  return PlantState::unpack(x);
}

void Plant::actuate_physical(double u1, const Vec3d& u2) {
  const double a = std::clamp(std::isfinite(u1) ? u1 : 0.0, -p_.u1_max, p_.u1_max);
  lim_u1_ = a != u1;
  u1_ = a;
  lim_u2_ = false;
  for (int i = 0; i < 3; ++i) {
    const double t = std::clamp(std::isfinite(u2(i)) ? u2(i) : 0.0, -p_.u2_max[i], p_.u2_max[i]);
    if (t != u2(i)) lim_u2_ = true;
    u2_(i) = t;
  }
}

void Plant::actuate(const hal::UuvActuatorMsg& msg) {
  Vec3d u2;
  for (int i = 0; i < 3; ++i) u2(i) = msg.cmd.torque_cNm[i] * hal::units::kBodyTorquePerLsb;
  actuate_physical(msg.cmd.thrust_dN * hal::units::kThrustPerLsb, u2);
}

void Plant::advance(double dt) {
  x_ = integrate(p_, x_, u1_, u2_, dt, p_.substeps);
  dt_ = dt;
  ++period_;
}

hal::UuvSensorMsg Plant::sense() {
  hal::UuvSensorMsg m;
  auto noise = [&](double sigma) { return sigma > 0.0 ? sigma * n01_(rng_) : 0.0; };
  Vec3d pn, vn;
  for (int i = 0; i < 3; ++i) {
    pn(i) = x_.p(i) + noise(p_.sigma_p) + p_.bias_p[i];
    vn(i) = x_.v(i) + noise(p_.sigma_v) + p_.bias_v[i];
    m.nav.v[i] = to_lsb(vn(i), hal::units::kVelocityPerLsb);
    m.nav.w[i] = to_lsb(x_.w(i) + noise(p_.sigma_w) + p_.bias_w[i], hal::units::kAngularRatePerLsb);
  }
  fw::Quat<double> q = x_.q;
  if (p_.sigma_q > 0.0) {
    q.w += noise(p_.sigma_q);
    for (int i = 0; i < 3; ++i) q.v(i) += noise(p_.sigma_q);
    q.normalize();
  }
  if (p_.bias_att[0] != 0.0 || p_.bias_att[1] != 0.0 || p_.bias_att[2] != 0.0) {
    const Vec3d b(p_.bias_att[0], p_.bias_att[1], p_.bias_att[2]);
    const double a = b.norm();
    const double dw = std::cos(0.5 * a);
    const Vec3d dv = (std::sin(0.5 * a) / a) * b;
    // q (x) dq: the error rotation in body axes.
    fw::Quat<double> qe;
    qe.w = q.w * dw - q.v.dot(dv);
    qe.v = q.w * dv + dw * q.v + fw::skew(q.v) * dv;
    q = qe;
    q.normalize();
  }
  if (p_.fix_rate_hz > 0.0) {
    // Acoustic fix when a new fix period starts, dead reckoning in between.
    const double t = static_cast<double>(period_) * dt_;
    const long fix_k = std::lround(std::floor(t * p_.fix_rate_hz + 1e-9));
    if (!have_nav_p_ || fix_k != last_fix_) {
      for (int i = 0; i < 3; ++i) nav_p_(i) = x_.p(i) + p_.bias_p[i] + noise(p_.sigma_fix);
      have_nav_p_ = true;
      last_fix_ = fix_k;
    } else {
      nav_p_ += fw::rotation(q) * vn * dt_;
    }
    pn = nav_p_;
  }
  for (int i = 0; i < 3; ++i) m.nav.p[i] = to_lsb(pn(i), hal::units::kPositionPerLsb);
  m.nav.q[0] = to_lsb(q.w, hal::units::kQuatPerLsb);
  for (int i = 0; i < 3; ++i) m.nav.q[1 + i] = to_lsb(q.v(i), hal::units::kQuatPerLsb);
  // Measurement range (hal/uuv_msgs.hpp, = the CAN fields): outside it the quantity is
  // reported invalid (value 0), as the CAN node would see it (q: |q_i| <= 1, Q1.30).
  auto in_range = [](std::int32_t* raw, std::int32_t max_raw) {
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = ok && raw[i] >= -max_raw && raw[i] <= max_raw;
    if (!ok) raw[0] = raw[1] = raw[2] = 0;
    return ok;
  };
  unsigned valid = 0U;
  bool q_ok = true;
  for (const std::int32_t qi : m.nav.q) q_ok = q_ok && qi >= -(1 << 30) && qi <= (1 << 30);
  if (q_ok) valid |= hal::kUuvNavAttitude;
  if (in_range(m.nav.p, hal::kUuvNavPositionMaxRaw)) valid |= hal::kUuvNavPosition;
  if (in_range(m.nav.v, hal::kUuvNavVelocityMaxRaw)) valid |= hal::kUuvNavVelocity;
  if (in_range(m.nav.w, hal::kUuvNavRateMaxRaw)) valid |= hal::kUuvNavRate;
  m.valid = static_cast<std::uint8_t>(valid);
  return m;
}

}  // namespace sim::uuv
