// Second-order low-pass filter H(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2), discretised by the
// bilinear transform with pre-warping at wn (so the corner frequency is exact), realised in
// transposed direct form II. zeta = 1/sqrt(2) is the Butterworth filter; the thesis's WAM
// listings use the same structure with zeta = 0.9 for the velocity estimate.
//
// BackwardDifferenceFilter: v_k = LPF((x_k - x_{k-1}) / dt), the filtered backward
// difference the thesis uses to estimate joint velocity from encoder positions.
#pragma once

#include <cmath>

#include "fw/core/scalar.hpp"

namespace fw {

template <typename S>
class SecondOrderLowPass {
 public:
  struct Coeffs {
    S b0, b1, b2, a1, a2;
  };

  /// Design coefficients (init time, computed in double and cast once).
  static Coeffs design(double wn_rad_s, double zeta, double dt_s) {
    const double c = wn_rad_s / std::tan(wn_rad_s * dt_s * 0.5);  // pre-warped 2/dt
    const double w2 = wn_rad_s * wn_rad_s;
    const double a0 = c * c + 2.0 * zeta * wn_rad_s * c + w2;
    Coeffs k{};
    k.b0 = S(w2 / a0);
    k.b1 = S(2.0 * w2 / a0);
    k.b2 = S(w2 / a0);
    k.a1 = S((2.0 * w2 - 2.0 * c * c) / a0);
    k.a2 = S((c * c - 2.0 * zeta * wn_rad_s * c + w2) / a0);
    return k;
  }

  SecondOrderLowPass() = default;
  SecondOrderLowPass(double wn_rad_s, double zeta, double dt_s) : k_(design(wn_rad_s, zeta, dt_s)) {}

  void configure(double wn_rad_s, double zeta, double dt_s) { k_ = design(wn_rad_s, zeta, dt_s); }

  /// Start in steady state at output y0 (for input y0: unity DC gain).
  void reset(S y0 = S(0)) {
    // Steady state of TDF-II for constant input u = y0: s2 = (b2 - a2) y0, s1 = (b1 - a1) y0 + s2.
    s2_ = (k_.b2 - k_.a2) * y0;
    s1_ = (k_.b1 - k_.a1) * y0 + s2_;
  }

  S step(S u) {
    const S y = k_.b0 * u + s1_;
    s1_ = k_.b1 * u - k_.a1 * y + s2_;
    s2_ = k_.b2 * u - k_.a2 * y;
    return y;
  }

  const Coeffs& coeffs() const { return k_; }

 private:
  Coeffs k_{S(1), S(0), S(0), S(0), S(0)};
  S s1_ = S(0);
  S s2_ = S(0);
};

template <typename S>
class BackwardDifferenceFilter {
 public:
  BackwardDifferenceFilter() = default;
  BackwardDifferenceFilter(double wn_rad_s, double zeta, double dt_s)
      : lpf_(wn_rad_s, zeta, dt_s), inv_dt_(S(1.0 / dt_s)) {}

  void configure(double wn_rad_s, double zeta, double dt_s) {
    lpf_.configure(wn_rad_s, zeta, dt_s);
    inv_dt_ = S(1.0 / dt_s);
  }
  /// Start at rest at position x0.
  void reset(S x0) {
    prev_ = x0;
    lpf_.reset(S(0));
  }
  /// New position sample -> filtered velocity estimate.
  S step(S x) {
    const S raw = (x - prev_) * inv_dt_;
    prev_ = x;
    return lpf_.step(raw);
  }

 private:
  SecondOrderLowPass<S> lpf_;
  S inv_dt_ = S(1000);
  S prev_ = S(0);
};

}  // namespace fw
