// Adaptive output-feedback backstepping for the wing section, thesis (3.19)-(3.43), using
// only y = alpha (and the applied flap angle, which drives the v filters through
// u_beta = U^2 beta). Derivation, checked line by line against the thesis (signs the PDF
// extraction lost are restored by the derivation; docs/wing.md):
//   e1 = y - yd                                                          (3.10)
//   e1' = xi0_2 + sum theta_j (Xi_j2 + W_j1) + sum beta_i v_i2 + xt_2    (3.20)
//   e2 = v_22 - a2d                                                      (3.21)
//   theta0 = [1/b2, theta_j/b2, b3/b2, b4/b2]                            (3.23)
//   w1 = [(c11 + d11) e1 + xi0_2, Xi_j2 + W_j1 (j = 1..16), v_32, v_42]  (3.24)
//   a2d = -w1^T theta0hat                                                (3.26)
//   theta0hat' = sign(b2) Gamma1 w1 e1                                   (3.30)
//   e2' = -k2 v_21 + v_23 + u_beta - a2d'                                (3.32)
//   a2d' = a2d'_m + (da2d/dy)(sum theta_j (Xi_j2 + W_j1) + sum beta_i v_i2) + (da2d/dy) xt_2
//   a2d'_m = (da2d/dy) xi0_2 + (da2d/dxi0_2) xi0_2' + sum_j (da2d/dXi_j2) Xi_j2'
//            + sum_{i=3,4} (da2d/dv_i2) v_i2' + (da2d/dtheta0hat)^T theta0hat'      (3.35), App. B
//   theta1 = [theta_1..theta_16, b2, b3, b4]                             (3.37)
//   w2 = [-(da2d/dy)(Xi_j2 + W_j1) (j = 1..16), -(da2d/dy) v_22 + e1,
//         -(da2d/dy) v_32, -(da2d/dy) v_42]                              (3.38)
//   u_beta = -c22 e2 - d22 (da2d/dy)^2 e2 - v_23 + k2 v_21 + a2d'_m - w2^T theta1hat  (3.39)
//   theta1hat' = Gamma2 w2 e2                                            (3.41)
//   V2 = e1^2/2 + |b2|/2 th0~' G1^-1 th0~ + e2^2/2 + th1~' G2^-1 th1~ / 2
//        + (1/d11 + 1/d22) xt' P xt,   P A0 + A0' P = -I                 (3.42)
// a2d is bilinear in w1 and theta0hat, so its partial derivatives are exact and structural:
//   da2d/dy = -(c11 + d11) th0_0 - th0_1   (only W_1 = y e1 has a first row)
//   da2d/dxi0_2 = -th0_0, da2d/dXi_j2 = -th0_j, da2d/dv_32 = -th0_17, da2d/dv_42 = -th0_18,
//   da2d/dtheta0hat = -w1.
//
// Normalisation (spec practical notes: the true parameters span ~8 decades): the estimates
// are kept as normalised parameters thb = theta / sigma with sigma_i = |nominal theta_i| of
// the design model, so thb = +-1 at the nominal. The update laws act on thb with scalar gains
// gamma1, gamma2; in the raw parameters this is Gamma1 = gamma1 diag(sigma0^2), Gamma2 =
// gamma2 diag(sigma1^2) -- a per-parameter scaling of Gamma. The regressors are formed raw
// and multiplied by sigma (w1b = sigma0 .* w1), so every product is O(1).
// The update laws are integrated with the trapezoid rule on sampled derivatives (the rule of
// the thesis's QMotor listings).
#pragma once

#include <cstdint>

#include "fw/control/wing/k_filters.hpp"
#include "fw/control/wing/output_feedback_model.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/saturation.hpp"

namespace fw::wing {

/// Arguments of a2d (3.33): everything it depends on.
template <typename S>
struct Alpha2dArgs {
  S y = S(0);
  S xi0_2 = S(0);
  Vec<S, kNumTheta> Xi_2 = Vec<S, kNumTheta>::Zero();
  S v3_2 = S(0);
  S v4_2 = S(0);
  Vec<S, kNumTheta0> th0 = Vec<S, kNumTheta0>::Zero();  ///< raw theta0hat
};

/// Partial derivatives of a2d with respect to each argument (same layout as Alpha2dArgs).
template <typename S>
struct Alpha2dGrad {
  S y = S(0);
  S xi0_2 = S(0);
  Vec<S, kNumTheta> Xi_2 = Vec<S, kNumTheta>::Zero();
  S v3_2 = S(0);
  S v4_2 = S(0);
  Vec<S, kNumTheta0> th0 = Vec<S, kNumTheta0>::Zero();
};

/// Gains and design model. Thesis gives none of the gains; the values are this project's
/// (docs/wing.md, "Chosen values"): A0 poles -8, c11 = c22 = 5, d11 = d22 = 0.1.
struct BacksteppingParams {
  WingParams wing{};       ///< design model (for sign(b2), the normalisation and V2)
  double U = 20.0;         ///< freestream [m/s]
  double filter_pole = -8.0;
  double c11 = 5.0, d11 = 0.1, c22 = 5.0, d22 = 0.1;
  double gamma1 = 0.003;   ///< normalised adaptation gain of theta0hat (3.30)
  double gamma2 = 0.003;   ///< normalised adaptation gain of theta1hat (3.41)
  double yd = 0.0;         ///< pitch set point [rad] (regulation: constant)
  double dt = 1e-3;        ///< control period the filters are discretised for [s]
  double initial_fraction = 0.5;  ///< theta_hat(0) = fraction * nominal (0 = thesis 3.51)
  /// Projection bound on each normalised estimate |theta_bar_i| (= this many times the nominal
  /// magnitude). Not in the thesis: a standard robustness addition against drift while the
  /// flap saturates (docs/wing.md); inactive in the nominal runs unless reported.
  double theta_bar_max = 4.0;
  /// Update laws only while |e2| < adapt_e2_max (<= 0: always). Not in the thesis: right
  /// after a switch-on into a large LCO, e2 is O(10-100) and the flap is saturated, so the
  /// designed u_beta is not applied and one update step moves the estimates far (anti-windup;
  /// docs/wing.md).
  double adapt_e2_max = 1.0;
};

/// Ground truth for the Lyapunov function (simulation only).
struct LyapunovTruth {
  Vec<double, kNumTheta0> theta0;
  Vec<double, kNumTheta1> theta1;
  Vec4<double> x_tilde;
};

template <typename S>
class AdaptiveBackstepping {
 public:
  using Filters = KFilterBank<S>;
  using Bank = typename Filters::Bank;
  using V19 = Vec<S, kNumTheta0>;

  using Params = BacksteppingParams;

  /// Trivially copyable (plain arrays): filters, normalised estimates and the previous
  /// derivatives of the trapezoid rule.
  struct State {
    typename Filters::State filt{};
    S thb0[kNumTheta0] = {};       ///< normalised theta0hat
    S thb1[kNumTheta1] = {};       ///< normalised theta1hat
    S thb0_dot[kNumTheta0] = {};   ///< previous derivative (trapezoid)
    S thb1_dot[kNumTheta1] = {};
    bool adapt_primed = false;     ///< false: the next update is Euler (no previous derivative)
  };
  static Eigen::Map<V19> vmap(S* p) { return Eigen::Map<V19>(p); }
  static Eigen::Map<const V19> vmap(const S* p) { return Eigen::Map<const V19>(p); }

  struct Input {
    S y = S(0);          ///< measured pitch [rad]
    S u_beta = S(0);     ///< applied auxiliary input U^2 beta_measured
    bool adapt = true;   ///< update laws on (3.30), (3.41)
  };

  struct Output {
    S u_beta = S(0);     ///< designed u_beta (3.39)
    S e1 = S(0), e2 = S(0), a2d = S(0), da2d_dy = S(0), a2d_dot_m = S(0);
    bool ok = false;
  };

  using Truth = LyapunovTruth;

  AdaptiveBackstepping() { configure(Params{}); }
  explicit AdaptiveBackstepping(const Params& p) { configure(p); }

  void configure(const Params& p) {
    p_ = p;
    model_ = derive_output_feedback(p.wing, p.U);
    typename Filters::Design fd;
    fd.k = kfilter_gain_for_pole(p.filter_pole);
    fd.dt = p.dt;
    filters_.configure(fd);
    const Vec<double, kNumTheta0> t0 = model_.theta0();
    const Vec<double, kNumTheta1> t1 = model_.theta1();
    for (int i = 0; i < kNumTheta0; ++i) {
      sigma0_d_(i) = t0(i) < 0.0 ? -t0(i) : t0(i);
      sigma1_d_(i) = t1(i) < 0.0 ? -t1(i) : t1(i);
      if (sigma0_d_(i) < 1e-12) sigma0_d_(i) = 1.0;
      if (sigma1_d_(i) < 1e-12) sigma1_d_(i) = 1.0;
    }
    sigma0_ = sigma0_d_.template cast<S>();
    sigma1_ = sigma1_d_.template cast<S>();
    sign_b2_ = model_.beta2() < 0.0 ? S(-1) : S(1);
    cd1_ = S(p.c11 + p.d11);
    k2_ = S(fd.k(1));
    P_ = lyapunov_p(kfilter_a0(fd.k));
    reset();
  }

  /// Filters to zero; estimates to initial_fraction x nominal (normalised: +-fraction).
  void reset() {
    s_ = State{};
    V19 b0, b1;
    const Vec<double, kNumTheta0> t0 = model_.theta0();
    const Vec<double, kNumTheta1> t1 = model_.theta1();
    for (int i = 0; i < kNumTheta0; ++i) {
      b0(i) = S(p_.initial_fraction * t0(i) / sigma0_d_(i));
      b1(i) = S(p_.initial_fraction * t1(i) / sigma1_d_(i));
    }
    vmap(s_.thb0) = b0;
    vmap(s_.thb1) = b1;
  }

  /// Restart the filters only (after a sensor outage); estimates are kept.
  void reset_filters() { s_.filt = typename Filters::State{}; }

  // --- a2d and its structural partial derivatives (3.24), (3.26), (3.33) ---------------------
  static V19 omega1(const Alpha2dArgs<S>& a, S cd1, S yd) {
    V19 w;
    w(0) = cd1 * (a.y - yd) + a.xi0_2;
    for (int j = 0; j < kNumTheta; ++j) w(1 + j) = a.Xi_2(j);
    w(1) += a.y;  // W_1(y) = y e1: the only column with a first-row entry
    w(kNumTheta + 1) = a.v3_2;
    w(kNumTheta + 2) = a.v4_2;
    return w;
  }
  static S alpha2d(const Alpha2dArgs<S>& a, S cd1, S yd) { return -omega1(a, cd1, yd).dot(a.th0); }
  static Alpha2dGrad<S> alpha2d_grad(const Alpha2dArgs<S>& a, S cd1, S yd) {
    Alpha2dGrad<S> g;
    g.y = -cd1 * a.th0(0) - a.th0(1);
    g.xi0_2 = -a.th0(0);
    for (int j = 0; j < kNumTheta; ++j) g.Xi_2(j) = -a.th0(1 + j);
    g.v3_2 = -a.th0(kNumTheta + 1);
    g.v4_2 = -a.th0(kNumTheta + 2);
    g.th0 = -omega1(a, cd1, yd);
    return g;
  }

  Alpha2dArgs<S> alpha2d_args(const Bank& F, S y) const {
    Alpha2dArgs<S> a;
    a.y = y;
    a.xi0_2 = F(1, Filters::kXi0);
    for (int j = 0; j < kNumTheta; ++j) a.Xi_2(j) = F(1, Filters::kXi + j);
    a.v3_2 = F(1, Filters::kV2 + 1);
    a.v4_2 = F(1, Filters::kV2 + 2);
    a.th0 = vmap(s_.thb0).cwiseProduct(sigma0_);
    return a;
  }

  /// One control period: filters to y_k, control law (3.39), update laws (3.30), (3.41).
  Output step(const Input& in, S dt) {
    Output o;
    if (!fw::isfinite(in.y) || !fw::isfinite(in.u_beta) || !(dt > S(0))) return o;
    const S yd = S(p_.yd);
    filters_.step(s_.filt, in.y, in.u_beta);
    const Bank F = Filters::bank(s_.filt);
    const Alpha2dArgs<S> a = alpha2d_args(F, in.y);
    const V19 w1 = omega1(a, cd1_, yd);
    const Alpha2dGrad<S> g = alpha2d_grad(a, cd1_, yd);
    const S e1 = in.y - yd;
    const S a2d = -w1.dot(a.th0);
    const S v22 = F(1, Filters::kV2);
    const S e2 = v22 - a2d;

    const bool adapt = in.adapt && (!(p_.adapt_e2_max > 0.0) || fw::abs(e2) < S(p_.adapt_e2_max));
    // update law (3.30), normalised: thb0' = sign(b2) gamma1 (sigma0 .* w1) e1
    const V19 thb0_dot = adapt ? V19(w1.cwiseProduct(sigma0_) * (sign_b2_ * S(p_.gamma1) * e1)) : V19(V19::Zero());
    const V19 th0_dot = thb0_dot.cwiseProduct(sigma0_);

    // measurable part of a2d' (3.35): filter derivatives from (3.13)-(3.16)
    const Bank Fd = filters_.derivative(F, in.y, in.u_beta);
    S a2d_dot_m = g.y * a.xi0_2 + g.xi0_2 * Fd(1, Filters::kXi0);
    for (int j = 0; j < kNumTheta; ++j) a2d_dot_m += g.Xi_2(j) * Fd(1, Filters::kXi + j);
    a2d_dot_m += g.v3_2 * Fd(1, Filters::kV2 + 1) + g.v4_2 * Fd(1, Filters::kV2 + 2);
    a2d_dot_m += g.th0.dot(th0_dot);

    // regressor (3.38)
    V19 w2;
    for (int j = 0; j < kNumTheta; ++j) w2(j) = -g.y * a.Xi_2(j);
    w2(0) += -g.y * in.y;
    w2(kNumTheta) = -g.y * v22 + e1;
    w2(kNumTheta + 1) = -g.y * a.v3_2;
    w2(kNumTheta + 2) = -g.y * a.v4_2;
    const V19 th1 = vmap(s_.thb1).cwiseProduct(sigma1_);

    // control (3.39)
    const S u = -S(p_.c22) * e2 - S(p_.d22) * g.y * g.y * e2 - F(2, Filters::kV2) + k2_ * F(0, Filters::kV2) +
                a2d_dot_m - w2.dot(th1);

    // update law (3.41), normalised
    const V19 thb1_dot = adapt ? V19(w2.cwiseProduct(sigma1_) * (S(p_.gamma2) * e2)) : V19(V19::Zero());
    if (adapt) {
      integrate(s_.thb0, s_.thb0_dot, thb0_dot, dt, s_.adapt_primed, S(p_.theta_bar_max));
      integrate(s_.thb1, s_.thb1_dot, thb1_dot, dt, s_.adapt_primed, S(p_.theta_bar_max));
      s_.adapt_primed = true;
    } else {
      s_.adapt_primed = false;  // a later switch-on starts with an Euler step
    }

    o.u_beta = u;
    o.e1 = e1;
    o.e2 = e2;
    o.a2d = a2d;
    o.da2d_dy = g.y;
    o.a2d_dot_m = a2d_dot_m;
    o.ok = fw::isfinite(u) && all_finite(vmap(s_.thb0)) && all_finite(vmap(s_.thb1)) && all_finite(Filters::bank(s_.filt));
    return o;
  }

  // --- monitoring ---------------------------------------------------------------------------
  /// V2 of (3.42) for given truth, evaluated (in double) at the current state.
  double lyapunov_v2(const Truth& t, double e1, double e2) const {
    const Vec<double, kNumTheta0> th0 = vmap(s_.thb0).template cast<double>().cwiseProduct(sigma0_d_);
    const Vec<double, kNumTheta1> th1 = vmap(s_.thb1).template cast<double>().cwiseProduct(sigma1_d_);
    double v = 0.5 * e1 * e1 + 0.5 * e2 * e2;
    const double b2abs = model_.beta2() < 0.0 ? -model_.beta2() : model_.beta2();
    for (int i = 0; i < kNumTheta0; ++i) {
      const double d0 = t.theta0(i) - th0(i);
      v += 0.5 * b2abs * d0 * d0 / (p_.gamma1 * sigma0_d_(i) * sigma0_d_(i));
      const double d1 = t.theta1(i) - th1(i);
      v += 0.5 * d1 * d1 / (p_.gamma2 * sigma1_d_(i) * sigma1_d_(i));
    }
    v += (1.0 / p_.d11 + 1.0 / p_.d22) * t.x_tilde.dot(P_ * t.x_tilde);
    return v;
  }

  /// Raw parameter estimates.
  Vec<double, kNumTheta0> theta0_hat() const { return vmap(s_.thb0).template cast<double>().cwiseProduct(sigma0_d_); }
  Vec<double, kNumTheta1> theta1_hat() const { return vmap(s_.thb1).template cast<double>().cwiseProduct(sigma1_d_); }
  /// State estimate (3.17) with the current estimates (theta1hat carries theta and beta).
  Vec4<S> x_hat_estimated() const {
    const V19 th1 = vmap(s_.thb1).cwiseProduct(sigma1_);
    Vec4<S> B;
    B << S(0), th1(kNumTheta), th1(kNumTheta + 1), th1(kNumTheta + 2);
    return Filters::estimate(Filters::bank(s_.filt), Vec<S, kNumTheta>(th1.template head<kNumTheta>()), B);
  }

  /// P of P A0 + A0^T P = -I (Kronecker form, 16x16 solve in double, init time only).
  static Mat4<double> lyapunov_p(const Mat4<double>& A0) {
    Mat<double, 16, 16> K = Mat<double, 16, 16>::Zero();
    // vec(P A0 + A0^T P) = (A0^T kron I + I kron A0^T) vec(P), column-major vec
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int l = 0; l < 4; ++l) {
          // (P A0)(i,j) = sum_l P(i,l) A0(l,j);  (A0^T P)(i,j) = sum_l A0(l,i) P(l,j)
          K(i + 4 * j, i + 4 * l) += A0(l, j);
          K(i + 4 * j, l + 4 * j) += A0(l, i);
        }
    Vec<double, 16> rhs;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) rhs(i + 4 * j) = i == j ? -1.0 : 0.0;
    const Vec<double, 16> vp = K.partialPivLu().solve(rhs);
    Mat4<double> P;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) P(i, j) = vp(i + 4 * j);
    return P;
  }

  const Params& params() const { return p_; }
  const OutputFeedbackModel& model() const { return model_; }
  const Filters& filters() const { return filters_; }
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }
  const Mat4<double>& P() const { return P_; }
  S cd1() const { return cd1_; }
  const Vec<double, kNumTheta0>& sigma0() const { return sigma0_d_; }
  const Vec<double, kNumTheta1>& sigma1() const { return sigma1_d_; }

 private:
  /// Trapezoid rule on sampled derivatives (the thesis listings' rule); Euler on the first step.
  static void integrate(S* x, S* prev, const V19& xdot, S dt, bool primed, S bound) {
    Eigen::Map<V19> X(x);
    Eigen::Map<V19> Pv(prev);
    if (primed) {
      X += (xdot + Pv) * (dt * S(0.5));
    } else {
      X += xdot * dt;
    }
    Pv = xdot;
    for (int i = 0; i < kNumTheta0; ++i) X(i) = saturate(X(i), bound);
  }

  Params p_{};
  OutputFeedbackModel model_{};
  Filters filters_{};
  State s_{};
  Vec<double, kNumTheta0> sigma0_d_;
  Vec<double, kNumTheta1> sigma1_d_;
  V19 sigma0_, sigma1_;
  S sign_b2_ = S(1), cd1_ = S(0), k2_ = S(0);
  Mat4<double> P_;
};

}  // namespace fw::wing
