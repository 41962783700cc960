// REFERENCE formulation of the adaptive output-feedback backstepping (thesis (3.19)-(3.43)):
// the original implementation of adaptive_backstepping.hpp before the scaled reformulation
// (docs/fixed/wing.md), kept verbatim (class renamed ReferenceBackstepping) so that a host test
// (tests/unit/wing/scaled_equivalence_test.cpp) proves the scaled implementation equal to it in
// double. Raw filter states (KFilterBank), raw theta = thb .* sigma and raw regressors: fine in
// float/double, ill-conditioned in fixed point. Not used by the firmware.
#pragma once

#include <cstdint>

#include "fw/control/wing/adaptive_backstepping.hpp"
#include "fw/control/wing/k_filters.hpp"
#include "fw/control/wing/output_feedback_model.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/saturation.hpp"

namespace fw::wing {

template <typename S>
class ReferenceBackstepping {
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

  ReferenceBackstepping() { configure(Params{}); }
  explicit ReferenceBackstepping(const Params& p) { configure(p); }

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
    dt_ = S(p.dt);
    period_ok_ = p.dt > 0.0 && fw::isfinite(p.dt) && dt_ > S(0);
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

  /// One control period of Params::dt: filters to y_k, control law (3.39), update laws
  /// (3.30), (3.41). Not ok: Params::dt not > 0 or not finite, or a non-finite input.
  Output step(const Input& in) {
    Output o;
    if (!period_ok_ || !fw::isfinite(in.y) || !fw::isfinite(in.u_beta)) return o;
    const S dt = dt_;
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
  S sign_b2_ = S(1), cd1_ = S(0), k2_ = S(0), dt_ = S(0);
  bool period_ok_ = false;  ///< Params::dt > 0 and finite (configure())
  Mat4<double> P_;
};

}  // namespace fw::wing
