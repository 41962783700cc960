// Flap actuator dynamics in the controller, thesis (3.44)-(3.48).
// Servo model (3.44): beta'' + p1 beta' + p2 beta = p2 u (p1, p2: the servo the plant has;
// the thesis assumes them known).
// The designed flap angle beta_d = u_beta / U^2 of (3.39) goes through a critically damped
// second-order command filter (wf, zeta_f) that supplies beta_c, beta_c', beta_c'' exactly
// (the thesis needs beta_d' and beta_d'' but never says how to get them; differentiating
// (3.39) twice would need unmeasured states -- command filtering is the standard remedy and a
// choice of this project). Then, with beta~ = beta_c - beta (measured flap angle and rate):
//  - kCascade (3.45): u = (beta_c'' + p1 beta_c' + p2 beta_c) / p2, the servo inverted along
//    the command; valid when the servo is fast.
//  - kInterconnected (3.47)-(3.48): r = beta~' + lambda beta~ (the thesis has lambda = 1),
//    u = (beta_c'' + p1 beta' + p2 beta + lambda beta~' + ku r - mu U^2 e2) / p2, which gives
//    r' = -ku r + mu U^2 e2 (thesis: mu = 1). In the thesis the cancellation is exact: its
//    beta_d (3.47) ends in a U^2 term whose symbol the text lost -- by the sentence after it
//    (a "U^2 r mismatched term" is left) it is -beta~', so that the flap error leaves
//    -U^2 (beta~' + beta~) = -U^2 r in e2' and V3 = V2 + r^2/2 cancels it against the
//    +U^2 e2 r of r'. (With beta~ = beta_d - beta that makes (3.47) the implicit equation
//    beta_d' + beta_d = beta_d(3.39) + beta': a 1-s lag on the designed flap angle.) Here
//    beta_d is (3.39) without that term, so the residual in e2' is
//    -U^2 beta~ (plus the command filter lag), not -U^2 r: the mu U^2 e2 term does NOT cancel
//    it, it is a damping term. Its low-frequency effect: r -> mu U^2 e2 / ku,
//    beta~ -> r / lambda, so e2' gains -mu U^4 / (ku lambda) e2. mu = 1 with the thesis's
//    lambda = 1 would be U^4/ku = 20^4/100 = 1600 1/s at U = 20 (beyond a 1 kHz loop); with
//    lambda = ku = 100 it is 16 1/s. mu is therefore a gain here, mu = lambda_e2 ku / U^4,
//    giving the low-frequency e2 damping lambda_e2 / lambda (0.02 1/s with the defaults:
//    the term is nearly inactive; measured effect of mu = 1 in docs/wing.md).
//  - kNone: u = beta_d (no actuator model, the thesis's first design).
#pragma once

#include <cstdint>

#include "fw/control/wing/k_filters.hpp"
#include "fw/control/wing/scaled_gain.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/saturation.hpp"

namespace fw::wing {

enum class ActuatorMode : std::uint8_t { kNone = 0, kCascade = 1, kInterconnected = 2 };

inline const char* to_string(ActuatorMode m) {
  switch (m) {
    case ActuatorMode::kNone: return "none";
    case ActuatorMode::kCascade: return "cascade";
    case ActuatorMode::kInterconnected: return "interconnected";
  }
  return "?";
}

struct FlapActuatorParams {
  ActuatorMode mode = ActuatorMode::kInterconnected;
  double p1 = 140.0;       ///< servo 2 zeta wn (wn = 100 rad/s, zeta = 0.7)
  double p2 = 10000.0;     ///< servo wn^2
  double wf = 300.0;       ///< command filter natural frequency [rad/s]
  double zeta_f = 1.0;     ///< command filter damping (critically damped: no overshoot)
  double lambda = 100.0;   ///< r = beta~' + lambda beta~ [1/s]
  double ku = 100.0;       ///< r' = -ku r + ... [1/s]
  double lambda_e2 = 2.0;  ///< mu = lambda_e2 ku / U^4: low-frequency e2 damping lambda_e2 / lambda [1/s]
  double U = 20.0;         ///< freestream [m/s] (for mu)
  double travel = 0.26;    ///< |beta_d| limit before the command filter [rad]
  double dt = 1e-3;
};

template <typename S>
class FlapActuatorControl {
 public:
  using Params = FlapActuatorParams;

  /// Trivially copyable.
  struct State {
    S bc = S(0);   ///< beta_c
    S bcd = S(0);  ///< beta_c'
  };

  struct Output {
    S u = S(0);       ///< servo command [rad]
    S beta_c = S(0), beta_c_dot = S(0), r = S(0);
    S beta_c_ddot_p2 = S(0);  ///< beta_c'' / p2 (beta_c'' itself reaches ~5e4 rad/s^2: beyond Q15.16)
  };

  FlapActuatorControl() { configure(Params{}); }
  explicit FlapActuatorControl(const Params& p) { configure(p); }

  void configure(const Params& p) {
    p_ = p;
    // exact ZOH discretisation of x = [bc, bcd]: x' = [[0, 1], [-wf^2, -2 z wf]] x + [0; wf^2] bd
    Mat<double, 3, 3> M = Mat<double, 3, 3>::Zero();
    M(0, 1) = 1.0;
    M(1, 0) = -p.wf * p.wf;
    M(1, 1) = -2.0 * p.zeta_f * p.wf;
    M(1, 2) = p.wf * p.wf;
    const Mat<double, 3, 3> E = expm<3>(Mat<double, 3, 3>(M * p.dt));
    phi_ = E.template block<2, 2>(0, 0).template cast<S>();
    gam_ = E.template block<2, 1>(0, 2).template cast<S>();
    phi01_ = ScaledGain<S>::make(E(0, 1));
    gam0_ = ScaledGain<S>::make(E(0, 2));
    const double mu = p.lambda_e2 * p.ku / (p.U * p.U * p.U * p.U);
    // the servo command divided through by p2 (docs/fixed/wing.md): every coefficient O(1) or
    // a ScaledGain, no wf^2 = 9e4 and no 1/p2 = 1e-4 in the step
    wf2_p2_ = S(p.wf * p.wf / p.p2);
    wzf_p2_ = ScaledGain<S>::make(2.0 * p.zeta_f * p.wf / p.p2);
    p1_p2_ = ScaledGain<S>::make(p.p1 / p.p2);
    lam_p2_ = ScaledGain<S>::make(p.lambda / p.p2);
    ku_p2_ = ScaledGain<S>::make(p.ku / p.p2);
    mu_p2_ = ScaledGain<S>::make(mu * p.U * p.U / p.p2);
    lam_ = S(p.lambda);
    travel_ = S(p.travel);
  }

  void reset(S beta) {
    s_.bc = beta;
    s_.bcd = S(0);
  }

  /// One period: beta_d designed, measured flap angle/rate, e2 of (3.21).
  Output step(S beta_d, S beta, S beta_dot, S e2) {
    Output o;
    const S bd = saturate(beta_d, travel_);
    if (p_.mode == ActuatorMode::kNone) {
      o.u = bd;
      o.beta_c = bd;
      s_.bc = bd;
      s_.bcd = S(0);
      return o;
    }
    const S dbc = bd - s_.bc;
    o.beta_c = s_.bc;
    o.beta_c_dot = s_.bcd;
    // bcdd / p2 = (wf^2/p2) (bd - bc) - (2 zeta wf / p2) bc'
    const S bcdd_p2 = wf2_p2_ * dbc - wzf_p2_.apply(s_.bcd);
    o.beta_c_ddot_p2 = bcdd_p2;
    if (p_.mode == ActuatorMode::kCascade) {
      // (bcdd + p1 bc' + p2 bc) / p2
      o.u = bcdd_p2 + p1_p2_.apply(s_.bcd) + s_.bc;
    } else {
      const S bt = s_.bc - beta;
      const S btd = s_.bcd - beta_dot;
      o.r = btd + lam_ * bt;
      // (bcdd + p1 beta' + p2 beta + lambda bt' + ku r - mu U^2 e2) / p2
      o.u = bcdd_p2 + p1_p2_.apply(beta_dot) + beta + lam_p2_.apply(btd) + ku_p2_.apply(o.r) - mu_p2_.apply(e2);
    }
    // advance the command filter to the next period (beta_d held)
    const S b0 = s_.bc, b1 = s_.bcd;
    s_.bc = phi_(0, 0) * b0 + phi01_.apply(b1) + gam0_.apply(bd);
    s_.bcd = phi_(1, 0) * b0 + phi_(1, 1) * b1 + gam_(1) * bd;
    return o;
  }

  const Params& params() const { return p_; }
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }
  double mu() const { return p_.lambda_e2 * p_.ku / (p_.U * p_.U * p_.U * p_.U); }

 private:
  Params p_{};
  State s_{};
  Mat2<S> phi_;
  Vec2<S> gam_;
  S wf2_p2_ = S(0), lam_ = S(0), travel_ = S(0);
  ScaledGain<S> phi01_{}, gam0_{}, wzf_p2_{}, p1_p2_{}, lam_p2_{}, ku_p2_{}, mu_p2_{};
};

}  // namespace fw::wing
