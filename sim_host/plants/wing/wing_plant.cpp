#include "wing_plant.hpp"

#include <algorithm>
#include <cmath>

#include "hal/units.hpp"

namespace sim::wing {

WingPlant::WingPlant(const PlantConfig& c) : c_(c) {
  z_ = {c.h0, c.alpha0, c.hd0, c.alphad0, 0.0, 0.0};
}

double WingPlant::pitch_lsb() const { return 2.0 * M_PI / std::ldexp(1.0, c_.pitch_encoder_bits); }
double WingPlant::flap_lsb() const { return 2.0 * M_PI / std::ldexp(1.0, c_.flap_encoder_bits); }

WingPlant::Z WingPlant::rhs(const Z& z, double u) const {
  const auto& p = c_.wing;
  const double U = c_.U;
  const double h = z[0], al = z[1], hd = z[2], ad = z[3];
  const double beta = c_.servo ? z[4] : ideal_flap(u);
  // quasi-steady aerodynamics (3.2)
  const double eff = al + hd / U + (0.5 - p.a) * p.b * ad / U;
  const double L = p.rho * U * U * p.b * p.cla * eff + p.rho * U * U * p.b * p.clb * beta;
  const double Mo = p.rho * U * U * p.b * p.b * p.cma() * eff + p.rho * U * U * p.b * p.b * p.cmb * beta;
  // (3.1): M [hdd; add] = [-L - ch hd - kh h; Mo - ca ad - k_alpha(al) al]
  const double mx = p.m * p.xa() * p.b;
  const double f0 = -L - p.ch * hd - p.kh * h;
  const double f1 = Mo - p.ca * ad - p.spring_moment(al);
  const double det = p.m * p.Ia - mx * mx;
  Z d{};
  d[0] = hd;
  d[1] = ad;
  d[2] = (p.Ia * f0 - mx * f1) / det;
  d[3] = (-mx * f0 + p.m * f1) / det;
  if (c_.servo) {
    d[4] = z[5];
    d[5] = c_.p2() * (u - z[4]) - c_.p1() * z[5];
  }
  return d;
}

double WingPlant::ideal_flap(double u) const { return c_.unlimited ? u : std::clamp(u, -c_.travel, c_.travel); }

void WingPlant::limit(Z& z) const {
  if (!c_.servo) return;
  z[5] = std::clamp(z[5], -c_.rate_limit, c_.rate_limit);
  if (z[4] > c_.travel) {
    z[4] = c_.travel;
    z[5] = std::min(z[5], 0.0);
  } else if (z[4] < -c_.travel) {
    z[4] = -c_.travel;
    z[5] = std::max(z[5], 0.0);
  }
}

void WingPlant::advance(double dt) {
  const int n = std::max(1, c_.substeps);
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    const Z k1 = rhs(z_, u_);
    Z tmp;
    for (std::size_t j = 0; j < 6; ++j) tmp[j] = z_[j] + 0.5 * h * k1[j];
    const Z k2 = rhs(tmp, u_);
    for (std::size_t j = 0; j < 6; ++j) tmp[j] = z_[j] + 0.5 * h * k2[j];
    const Z k3 = rhs(tmp, u_);
    for (std::size_t j = 0; j < 6; ++j) tmp[j] = z_[j] + h * k3[j];
    const Z k4 = rhs(tmp, u_);
    for (std::size_t j = 0; j < 6; ++j) z_[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    limit(z_);
  }
  if (!c_.servo) {
    z_[4] = ideal_flap(u_);
    z_[5] = 0.0;
  }
  t_ += dt;
}

void WingPlant::actuate(const hal::WingActuatorMsg& m) {
  u_ = static_cast<double>(m.flap_cmd_urad) * hal::units::kFlapAnglePerLsb;
  if (!(c_.unlimited && !c_.servo)) u_ = std::clamp(u_, -c_.travel, c_.travel);
  if (!c_.servo) z_[4] = u_;
}

hal::WingSensorMsg WingPlant::sense() const {
  hal::WingSensorMsg m;
  const double pl = pitch_lsb(), fl = flap_lsb();
  const double alpha_q = std::round(z_[1] / pl) * pl;  // encoder counts -> rad
  const double beta_q = std::round(z_[4] / fl) * fl;
  const double rate_q = std::round(z_[5] / c_.flap_rate_lsb) * c_.flap_rate_lsb;
  m.pitch_urad = static_cast<std::int32_t>(std::lround(alpha_q / hal::units::kPitchPerLsb));
  m.flap_angle_urad = static_cast<std::int32_t>(std::lround(beta_q / hal::units::kFlapAnglePerLsb));
  m.flap_rate_10urad_s = static_cast<std::int32_t>(std::lround(rate_q / hal::units::kFlapRatePerLsb));
  m.pitch_valid = 1;
  m.flap_valid = 1;
  return m;
}

}  // namespace sim::wing
