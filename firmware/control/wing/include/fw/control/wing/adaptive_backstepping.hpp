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

#include <cstddef>
#include <cstdint>

#include "fw/control/wing/k_filters.hpp"
#include "fw/control/wing/output_feedback_model.hpp"
#include "fw/control/wing/scaled_gain.hpp"
#include "fw/core/core_instances.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/saturation.hpp"
#include "fw/core/step_status.hpp"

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

/// Update law of the estimates.
///  - kThesisGradient: (3.30), (3.41) in the normalised parameters, thb' = gamma w e.
///  - kNormalisedGradient: thb' = gamma w e / (1 + nu w.w), separately for theta0 (w = w1b,
///    e = e1, sign(b2) as in 3.30) and theta1 (w = w2b, e = e2). Not in the thesis: the
///    normalised gradient of Ioannou & Sun (Robust Adaptive Control, sec. 4.3 and 8.5) bounds
///    the adaptation rate by gamma |e| / (2 sqrt(nu)) however large the regressor grows, so
///    gamma can be large enough to move the estimates O(1) within the open-loop divergence
///    time without the per-step increment blowing up when |w| is large.
enum class UpdateLaw : std::uint8_t { kThesisGradient = 0, kNormalisedGradient = 1 };

inline const char* to_string(UpdateLaw l) {
  return l == UpdateLaw::kNormalisedGradient ? "normalised_gradient" : "thesis_gradient";
}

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
  /// Control period [s]: the filters are discretised for it, the update laws integrate over
  /// it. Not > 0 or not finite: nothing is discretised and step() refuses (kBadPeriod).
  double dt = 1e-3;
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
  UpdateLaw law = UpdateLaw::kThesisGradient;  ///< thesis (3.30), (3.41) unless stated
  double nu = 1.0;  ///< kNormalisedGradient: normalisation weight of w.w
  /// Known-sign bound (not in the thesis; < 0: off, the symmetric box |thb_i| <= theta_bar_max
  /// above). >= 0: the estimates are projected onto the box
  /// sign(nominal_i) thb_i in [theta_bar_min, theta_bar_max] (each parameter known to within
  /// the factors theta_bar_min..theta_bar_max of its design value, sign known -- the
  /// projection operator of Krstic, Kanellakopoulos & Kokotovic 1995, sec. 4.4, on a box).
  /// An initial estimate outside the box (e.g. the thesis's 0) is projected onto it at reset.
  double theta_bar_min = -1.0;
};

/// Ground truth for the Lyapunov function (simulation only).
struct LyapunovTruth {
  Vec<double, kNumTheta0> theta0;
  Vec<double, kNumTheta1> theta1;
  Vec4<double> x_tilde;
};

/// The controller, in the SCALED formulation (docs/fixed/wing.md) -- the implementation for
/// every scalar. It computes exactly the quantities of the derivation above (proved equal in
/// double to ReferenceBackstepping, adaptive_backstepping_reference.hpp, by
/// tests/unit/wing/scaled_equivalence_test.cpp) but never forms a raw theta, a raw y^k or an
/// unscaled filter state:
///   filters:   Fs(r, col) = c_col F(r, col) / p^r  (ScaledKFilterBank), r1(col) = p Fs(1, col)
///              = c_col F(1, col), with c = [1, sigma1_1..16, |b2|, |b3|, |b4|];
///   sigma0_i = c_col(i) / |b2| (i >= 1), sigma0_0 = 1/|b2| = nb, so
///   w1b = sigma0 .* w1 = nb [cd1 e1 + r1(0), r1(1..16) (+ sigma1_1 y), r1(18), r1(19)],
///   a2d = -w1b . thb0,  da2d/dy = -nb (cd1 thb0_0 + sigma1_1 thb0_1),
///   a2d'_m = (da2d/dy) r1(0) - nb sum_i thb0_i d1(col(i)) - w1b . thb0',
///            d1(col) = c_col F'(1, col) (row1_rate),
///   w2b = sigma1 .* w2 = -(da2d/dy) [r1(1..16) (+ sigma1_1 y), r1(17), r1(18), r1(19)]
///         + |b2| e1 e_17,
///   u = -c22 e2 - d22 (da2d/dy)^2 e2 + nb p^2 (6 Fs(0, 17) - Fs(2, 17)) + a2d'_m - w2b . thb1,
///   e2 = nb r1(17) - a2d,  thb0' = sign(b2) gamma1 e1 w1b,  thb1' = gamma2 e2 w2b.
/// The normalised estimates are stored times kThetaScale = 2^12 (exact in float/double): the
/// per-step increment gamma dt w e (~1e-6) then has ~12 more bits in fixed point; the
/// trapezoid rule works on half-step increments kThetaScale thb' dt/2 (O(1e-3 .. 100)).
template <typename S>
class AdaptiveBackstepping {
 public:
  using Filters = ScaledKFilterBank<S>;
  using Bank = typename Filters::Bank;
  using V19 = Vec<S, kNumTheta0>;
  using Params = BacksteppingParams;
  static constexpr double kThetaScale = 4096.0;  ///< stored thb = kThetaScale * theta_bar

  /// Trivially copyable (plain arrays): scaled filters, scaled normalised estimates and the
  /// previous derivatives of the trapezoid rule (same scale).
  struct State {
    typename Filters::State filt{};
    S thb0[kNumTheta0] = {};       ///< kThetaScale * normalised theta0hat
    S thb1[kNumTheta1] = {};       ///< kThetaScale * normalised theta1hat
    S thb0_dot[kNumTheta0] = {};   ///< previous half-step increment kThetaScale thb0' dt/2 (trapezoid)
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
    StepStatus status = StepStatus::kBadInput;  ///< kOk: the outputs are valid and the state advanced
  };

  using Truth = LyapunovTruth;

  AdaptiveBackstepping() { configure(Params{}); }
  explicit AdaptiveBackstepping(const Params& p) { configure(p); }

  void configure(const Params& p);

  /// Params::dt is > 0 and finite (in double and in S): the controller can step.
  bool period_ok() const { return period_ok_; }

  /// Filters to zero; estimates to initial_fraction x nominal (normalised: +-fraction).
  void reset();

  /// Restart the filters only (after a sensor outage); estimates are kept.
  void reset_filters();

  /// After a safe period (WingNode::on_recover): the filters restart, the trapezoid rule
  /// restarts with an Euler step (its previous derivative is from before the gap), and
  /// estimates that are not finite (a state set from outside; step() never commits one)
  /// restart from their initial values, so the controller can always resume.
  void recover();

  /// One control period of Params::dt: filters to y_k, control law (3.39), update laws
  /// (3.30), (3.41). Refused: kBadPeriod (Params::dt not > 0 or not finite), kBadInput (a
  /// non-finite y or u_beta), kNonFinite. Commits the new state only if it and the output are
  /// finite: a refused step (status != kOk) leaves the state as it was, so the next period
  /// continues from the last good one.
  /// The state is double-buffered: the step reads the current buffer, writes every field of
  /// the other one (what it does not change, it copies) and commits by switching buffers, so
  /// nothing is copied for the rollback and the state before the step stays available to
  /// undo_step().
  Output step(const Input& in);

  /// Undo the last accepted step: the state returns to the one before it (still held in the
  /// other buffer). FlutterController does this when its actuator extension fails after the
  /// backstepping's step was accepted. Only right after an accepted step (no reset, recover
  /// or set_state in between); returns false and changes nothing otherwise.
  bool undo_step();

  // --- monitoring (double, not in the step) ---------------------------------------------------
  /// Normalised estimates theta_bar (unscaled).
  Vec<double, kNumTheta0> theta_bar0() const;
  Vec<double, kNumTheta1> theta_bar1() const;

  /// V2 of (3.42) for given truth, evaluated (in double) at the current state.
  double lyapunov_v2(const Truth& t, double e1, double e2) const;

  /// Raw parameter estimates.
  Vec<double, kNumTheta0> theta0_hat() const;
  Vec<double, kNumTheta1> theta1_hat() const;
  /// The K-filter bank in the physical coordinates of (3.13)-(3.16) (column-major 4x20).
  Mat<double, 4, kNumFilters> filter_bank() const;
  /// State estimate (3.17) with the current estimates (theta1hat carries theta and beta).
  Vec4<double> x_hat_estimated() const;

  /// P of P A0 + A0^T P = -I (Kronecker form, 16x16 solve in double, init time only).
  static Mat4<double> lyapunov_p(const Mat4<double>& A0);

  const Params& params() const { return p_; }
  const OutputFeedbackModel& model() const { return model_; }
  const Filters& filters() const { return filters_; }
  const State& state() const { return s_[cur_]; }
  void set_state(const State& s) {
    cur() = s;
    undo_ok_ = false;
  }
  const Mat4<double>& P() const { return P_; }
  S cd1() const { return cd1_; }
  const Vec<double, kNumTheta0>& sigma0() const { return sigma0_d_; }
  const Vec<double, kNumTheta1>& sigma1() const { return sigma1_d_; }

 private:
  /// Trapezoid rule on sampled derivatives (the thesis listings' rule), in half-step
  /// increments inc = x' dt/2: x += inc + inc_prev; Euler (x += 2 inc) on the first step.
  /// The result is projected onto the box [lo_i, hi_i] (stored scale).
  /// x0, prev0: before the step; x1, prev1: after it (the other state buffer).
  /// Always inlined: left to GCC's growth limits, the flash image's translation unit (larger
  /// than the replay's) called it out of line, 120 more M4F instructions a step than the replay
  /// measures for the same code.
  __attribute__((always_inline)) static void integrate(const S* x0, const S* prev0, S* x1, S* prev1, const V19& inc, bool primed, const S* lo,
                        const S* hi) {
    for (int i = 0; i < kNumTheta0; ++i) {
      const S d = primed ? S(inc(i) + prev0[i]) : S(inc(i) + inc(i));
      const S x = S(x0[i] + d);
      // inside the box (every period but a projection's): two compares; outside it, and for
      // a NaN (both compares false), fw::saturate projects it
      x1[i] = (x >= lo[i] && x <= hi[i]) ? x : saturate(x, lo[i], hi[i]);
      prev1[i] = inc(i);
    }
  }

  template <std::size_t N>
  static void copy(const S (&from)[N], S (&to)[N]) {
    for (std::size_t i = 0; i < N; ++i) to[i] = from[i];
  }

  /// fw::all_finite of an array, in storage order with four independent accumulators (the
  /// same x * 0 test; a NaN or infinity anywhere makes the sum NaN).
  template <std::size_t N>
  static bool finite_all(const S (&x)[N]) {
    if constexpr (std::is_floating_point_v<S>) {
      S acc[4] = {S(0), S(0), S(0), S(0)};
      std::size_t i = 0;
      for (; i + 4 <= N; i += 4) {
        for (std::size_t k = 0; k < 4; ++k) acc[k] += x[i + k] * S(0);
      }
      for (; i < N; ++i) acc[0] += x[i] * S(0);
      return fw::isfinite(S(S(acc[0] + acc[1]) + S(acc[2] + acc[3])));
    } else {
      return all_finite(Eigen::Map<const Vec<S, static_cast<int>(N)>>(x));
    }
  }

  State& cur() { return s_[cur_]; }

  /// 1 / (1 + nu w.w) of the normalised gradient law.
  S normaliser(const V19& w) const { return S(1) / (S(1) + nu_ * w.squaredNorm()); }

  /// Projection box of one normalised estimate (stored scale): symmetric +-theta_bar_max, or
  /// with theta_bar_min >= 0 the known-sign interval sign(nominal) [theta_bar_min, theta_bar_max].
  static void set_box(S& lo, S& hi, double nominal, const Params& p) {
    if (p.theta_bar_min < 0.0) {
      lo = S(-p.theta_bar_max * kThetaScale);
      hi = S(p.theta_bar_max * kThetaScale);
    } else if (nominal < 0.0) {
      lo = S(-p.theta_bar_max * kThetaScale);
      hi = S(-p.theta_bar_min * kThetaScale);
    } else {
      lo = S(p.theta_bar_min * kThetaScale);
      hi = S(p.theta_bar_max * kThetaScale);
    }
  }

  Params p_{};
  OutputFeedbackModel model_{};
  Filters filters_{};
  State s_[2]{};          ///< double buffer: s_[cur_] is the state, the other the step's target
  unsigned cur_ = 0;
  bool undo_ok_ = false;  ///< the other buffer holds the state before the last accepted step
  Vec<double, kNumTheta0> sigma0_d_;
  Vec<double, kNumTheta1> sigma1_d_;
  S nb_ = S(0), nb_p2_ = S(0), sig11_ = S(0), b2abs_ = S(0), p_s_ = S(0);
  S sign_b2_ = S(1), cd1_ = S(0), c22_ = S(0), d22_ = S(0), k2_over_p2_ = S(0);
  S inv_scale_ = S(1), bound_ = S(0), adapt_e2_ = S(0), yd_ = S(0);
  bool gate_e2_ = true;  ///< Params::adapt_e2_max > 0
  bool period_ok_ = false;  ///< Params::dt > 0 and finite (configure())
  S lo0_[kNumTheta0] = {}, hi0_[kNumTheta0] = {}, lo1_[kNumTheta1] = {}, hi1_[kNumTheta1] = {};
  bool normalised_ = false;
  S nu_ = S(1);
  ScaledGain<S> g1u_{}, g1h_{}, g2h_{};
  Mat4<double> P_;
};

// AdaptiveBackstepping members, inline on the target and compiled once per scalar on the host
// (fw/core/core_instances.hpp).
template <typename S>
FW_CORE_INLINE void AdaptiveBackstepping<S>::configure(const Params& p) {
  p_ = p;
  period_ok_ = p.dt > 0.0 && fw::isfinite(p.dt) && S(p.dt) > S(0);
  model_ = derive_output_feedback(p.wing, p.U);
  typename Filters::Design fd;
  fd.k = kfilter_gain_for_pole(p.filter_pole);
  fd.dt = p.dt;
  const Vec<double, kNumTheta0> t0 = model_.theta0();
  const Vec<double, kNumTheta1> t1 = model_.theta1();
  for (int i = 0; i < kNumTheta0; ++i) {
    sigma0_d_(i) = t0(i) < 0.0 ? -t0(i) : t0(i);
    sigma1_d_(i) = t1(i) < 0.0 ? -t1(i) : t1(i);
    if (sigma0_d_(i) < 1e-12) sigma0_d_(i) = 1.0;
    if (sigma1_d_(i) < 1e-12) sigma1_d_(i) = 1.0;
  }
  for (int i = 0; i < kNumTheta0; ++i) {
    set_box(lo0_[i], hi0_[i], t0(i), p);
    set_box(lo1_[i], hi1_[i], t1(i), p);
  }
  P_ = lyapunov_p(kfilter_a0(fd.k));
  if (!period_ok_) {  // nothing to discretise for: step() refuses every period
    reset();
    return;
  }
  double c[kNumFilters];
  c[0] = 1.0;
  for (int i = 0; i < kNumTheta1; ++i) c[1 + i] = sigma1_d_(i);
  filters_.configure(fd, c, p.U);
  const double pp = filters_.pole_scale();
  const double b2abs = sigma1_d_(kNumTheta);
  const double nb = 1.0 / b2abs;
  nb_ = S(nb);
  nb_p2_ = S(nb * pp * pp);
  sig11_ = S(sigma1_d_(0));
  b2abs_ = S(b2abs);
  p_s_ = S(pp);
  sign_b2_ = model_.beta2() < 0.0 ? S(-1) : S(1);
  cd1_ = S(p.c11 + p.d11);
  c22_ = S(p.c22);
  d22_ = S(p.d22);
  k2_over_p2_ = S(fd.k(1) / (pp * pp));
  const double g1s = model_.beta2() < 0.0 ? -p.gamma1 : p.gamma1;
  g1u_ = ScaledGain<S>::make(g1s);
  g1h_ = ScaledGain<S>::make(g1s * kThetaScale * 0.5 * p.dt);
  g2h_ = ScaledGain<S>::make(p.gamma2 * kThetaScale * 0.5 * p.dt);
  inv_scale_ = S(1.0 / kThetaScale);
  bound_ = S(p.theta_bar_max * kThetaScale);
  normalised_ = p.law == UpdateLaw::kNormalisedGradient;
  nu_ = S(p.nu);
  yd_ = S(p.yd);
  gate_e2_ = p.adapt_e2_max > 0.0;
  adapt_e2_ = S(p.adapt_e2_max);
  reset();
}

template <typename S>
FW_CORE_INLINE void AdaptiveBackstepping<S>::reset() {
  State& s = cur();
  s = State{};
  const Vec<double, kNumTheta0> t0 = model_.theta0();
  const Vec<double, kNumTheta1> t1 = model_.theta1();
  for (int i = 0; i < kNumTheta0; ++i) {
    s.thb0[i] = S(kThetaScale * (p_.initial_fraction * t0(i) / sigma0_d_(i)));
    s.thb1[i] = S(kThetaScale * (p_.initial_fraction * t1(i) / sigma1_d_(i)));
    if (p_.theta_bar_min >= 0.0) {  // known-sign box: the initial estimate is projected onto it
      s.thb0[i] = saturate(s.thb0[i], lo0_[i], hi0_[i]);
      s.thb1[i] = saturate(s.thb1[i], lo1_[i], hi1_[i]);
    }
  }
  undo_ok_ = false;
}

template <typename S>
FW_CORE_INLINE void AdaptiveBackstepping<S>::reset_filters() {
  cur().filt = typename Filters::State{};
  undo_ok_ = false;
}

template <typename S>
FW_CORE_INLINE void AdaptiveBackstepping<S>::recover() {
  reset_filters();
  State& s = cur();
  s.adapt_primed = false;
  if (!(all_finite(vmap(s.thb0)) && all_finite(vmap(s.thb1)) && all_finite(vmap(s.thb0_dot)) &&
        all_finite(vmap(s.thb1_dot)))) {
    reset();
  }
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::step(const Input& in) -> Output {
  Output o;
  if (!period_ok_) {
    o.status = StepStatus::kBadPeriod;
    return o;
  }
  if (!fw::isfinite(in.y) || !fw::isfinite(in.u_beta)) return o;  // kBadInput
  const State& a = s_[cur_];
  State& n = s_[cur_ ^ 1U];
  const S yd = yd_;
  filters_.step(a.filt, n.filt, in.y, in.u_beta);
  const Eigen::Map<const Bank> F(n.filt.F);
  const V19 th0 = vmap(a.thb0) * inv_scale_;  // normalised estimates, O(1)
  const V19 th1 = vmap(a.thb1) * inv_scale_;
  // r1(col) = p Fs(1, col) = c_col F(1, col)
  Vec<S, kNumFilters> r1;
  for (int col = 0; col < kNumFilters; ++col) r1(col) = filters_.r1(F, col);
  const S e1 = in.y - yd;
  const S sy = sig11_ * in.y;  // sigma1_1 W_1(y)_1: the only regressor with a first-row entry
  // w1b / nb
  V19 w1s;
  w1s(0) = cd1_ * e1 + r1(0);
  for (int j = 0; j < kNumTheta; ++j) w1s(1 + j) = r1(Filters::kXi + j);
  w1s(1) += sy;
  w1s(kNumTheta + 1) = r1(Filters::kV2 + 1);
  w1s(kNumTheta + 2) = r1(Filters::kV2 + 2);
  const V19 w1b = w1s * nb_;
  const S a2d = -w1b.dot(th0);
  const S gy = -nb_ * (cd1_ * th0(0) + sig11_ * th0(1));
  const S v22 = nb_ * r1(Filters::kV2);
  const S e2 = v22 - a2d;

  const bool adapt = in.adapt && (!gate_e2_ || fw::abs(e2) < adapt_e2_);
  // update law (3.30), normalised: thb0' = sign(b2) gamma1 e1 w1b. Stored as the trapezoid
  // half-step increment kThetaScale thb0' dt/2 (the scaled derivative itself reaches ~1e5)
  V19 we1;
  for (int i = 0; i < kNumTheta0; ++i) we1(i) = w1b(i) * e1;
  if (normalised_) we1 *= normaliser(w1b);

  // measurable part of a2d' (3.35)
  const Vec<S, kNumFilters> d1 = filters_.row1_rate(F, in.y, in.u_beta);
  S sum = th0(0) * d1(Filters::kXi0);
  for (int j = 0; j < kNumTheta; ++j) sum += th0(1 + j) * d1(Filters::kXi + j);
  sum += th0(kNumTheta + 1) * d1(Filters::kV2 + 1) + th0(kNumTheta + 2) * d1(Filters::kV2 + 2);
  S a2d_dot_m = gy * r1(0) - nb_ * sum;
  if (adapt) {
    // (da2d/dtheta0hat) . theta0hat' = -w1b . thb0' = -w1b . (sign(b2) gamma1 e1 w1b)
    V19 thb0_dot;
    for (int i = 0; i < kNumTheta0; ++i) thb0_dot(i) = g1u_.apply(we1(i));
    a2d_dot_m -= w1b.dot(thb0_dot);
  }

  // regressor (3.38), times sigma1
  V19 w2b;
  for (int j = 0; j < kNumTheta; ++j) w2b(j) = -gy * r1(Filters::kXi + j);
  w2b(0) += -gy * sy;
  w2b(kNumTheta) = -gy * r1(Filters::kV2) + b2abs_ * e1;
  w2b(kNumTheta + 1) = -gy * r1(Filters::kV2 + 1);
  w2b(kNumTheta + 2) = -gy * r1(Filters::kV2 + 2);

  // control (3.39): -v_23 + k2 v_21 = nb p^2 (k2/p^2 Fs(0,17) - Fs(2,17))
  const S u = -c22_ * e2 - d22_ * gy * gy * e2 +
              nb_p2_ * (k2_over_p2_ * filters_.value(F, 0, Filters::kV2) - filters_.value(F, 2, Filters::kV2)) + a2d_dot_m - w2b.dot(th1);

  // update law (3.41), normalised: thb1' = gamma2 e2 w2b (as half-step increments)
  if (adapt) {
    V19 inc0, inc1;
    for (int i = 0; i < kNumTheta0; ++i) {
      inc0(i) = g1h_.apply(we1(i));
      inc1(i) = g2h_.apply(S(w2b(i) * e2));
    }
    if (normalised_) inc1 *= normaliser(w2b);
    integrate(a.thb0, a.thb0_dot, n.thb0, n.thb0_dot, inc0, a.adapt_primed, lo0_, hi0_);
    integrate(a.thb1, a.thb1_dot, n.thb1, n.thb1_dot, inc1, a.adapt_primed, lo1_, hi1_);
    n.adapt_primed = true;
  } else {
    copy(a.thb0, n.thb0);  // the estimates and the trapezoid's previous increments hold
    copy(a.thb1, n.thb1);
    copy(a.thb0_dot, n.thb0_dot);
    copy(a.thb1_dot, n.thb1_dot);
    n.adapt_primed = false;  // a later switch-on starts with an Euler step
  }

  o.u_beta = u;
  o.e1 = e1;
  o.e2 = e2;
  o.a2d = a2d;
  o.da2d_dy = gy;
  o.a2d_dot_m = a2d_dot_m;
  const bool finite = fw::isfinite(u) && finite_all(n.thb0) && finite_all(n.thb1) && finite_all(n.thb0_dot) &&
                      finite_all(n.thb1_dot) && finite_all(n.filt.F);
  if (!finite) {  // commit nothing of a refused step: the current buffer is untouched
    o = Output{};
    o.status = StepStatus::kNonFinite;
    return o;
  }
  cur_ ^= 1U;  // commit
  undo_ok_ = true;
  o.status = StepStatus::kOk;
  return o;
}

template <typename S>
FW_CORE_INLINE bool AdaptiveBackstepping<S>::undo_step() {
  if (!undo_ok_) return false;
  cur_ ^= 1U;
  undo_ok_ = false;
  return true;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::theta_bar0() const -> Vec<double, kNumTheta0> {
  return vmap(state().thb0).template cast<double>() / kThetaScale;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::theta_bar1() const -> Vec<double, kNumTheta1> {
  return vmap(state().thb1).template cast<double>() / kThetaScale;
}

template <typename S>
FW_CORE_INLINE double AdaptiveBackstepping<S>::lyapunov_v2(const Truth& t, double e1, double e2) const {
  const Vec<double, kNumTheta0> th0 = theta0_hat();
  const Vec<double, kNumTheta1> th1 = theta1_hat();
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

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::theta0_hat() const -> Vec<double, kNumTheta0> {
  return theta_bar0().cwiseProduct(sigma0_d_);
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::theta1_hat() const -> Vec<double, kNumTheta1> {
  return theta_bar1().cwiseProduct(sigma1_d_);
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::filter_bank() const -> Mat<double, 4, kNumFilters> {
  return filters_.physical(Filters::bank(state().filt));
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::x_hat_estimated() const -> Vec4<double> {
  const Mat<double, 4, kNumFilters> F = filter_bank();
  const Vec<double, kNumTheta1> th1 = theta1_hat();
  Vec4<double> x = F.col(0);
  for (int i = 0; i < kNumTheta1; ++i) x += th1(i) * F.col(1 + i);
  return x;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveBackstepping<S>::lyapunov_p(const Mat4<double>& A0) -> Mat4<double> {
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

FW_CORE_EXTERN_INSTANCES(AdaptiveBackstepping, WingFixed);

}  // namespace fw::wing
