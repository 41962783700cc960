// Adaptive navigation-function controller, thesis (2.24)-(2.44), experiment (2.54)-(2.56).
//
// Form: TASK SPACE, as in the WAM experiment (NavAdaptive.cpp: η_s, τ_s, τ = Jᵀ τ_s). The
// thesis's analysis (2.25)-(2.44) is written for a joint-space φ(q); it carries over verbatim
// to the task-space dynamics
//   Mx ẍ + Cx ẋ + Fx ẋ = τs,   Mx = J⁻ᵀ M J⁻¹,  Cx = J⁻ᵀ (Vm − M J⁻¹ J̇) J⁻¹,  Fx = J⁻ᵀ Fd J⁻¹
// (Ṁx − 2Cx is skew-symmetric, a test proves it). Why task space: the gains k = 45,
// Γ2 = diag(0.02, 0.01, 0.01) were tuned for it (a joint-space k = 45 would be ~10x stiffer
// at joint 2), and the path follows the task-space gradient of φ, i.e. the obstacle map.
// Cost: J⁻¹ is needed; a singular Jacobian is reported as a status (zero torque).
//
//   ηs = ẋ + ∇φ(x)                                                  (2.25)
//   Mx η̇s = −Cx ηs + Ys θ + τs,   Ys θ = Mx H ẋ + Cx ∇φ − Fx ẋ       (2.27)-(2.29)
//          = J⁻ᵀ [M a + Vm b + Fd c],  a = J⁻¹ (H ẋ − J̇ J⁻¹ ∇φ),  b = J⁻¹ ∇φ,  c = −q̇
//   τs = −k ηs − Ys θ̂2,   τ = Jᵀ τs = −k Jᵀ ηs − Y(q, q̇; a, b, c) θ̂2   (2.31)
//   θ̂̇2 = Γ2 Ysᵀ ηs   (θ̂̇2 = 0 with Params::adapt = false)             (2.32)
//   V2 = φ + γ (½ ηsᵀ Mx ηs + ½ θ̃2ᵀ Γ2⁻¹ θ̃2)                           (2.36)
//   V̇2 = −‖∇φ‖² + ∇φᵀ ηs − γ k ‖ηs‖² ≤ −½‖∇φ‖² − (γk − ½)‖ηs‖²,  so k > 1/(2γ)   (2.38)-(2.39)
// (the ½ on the θ̃ term is what makes the cross terms cancel; the extracted text lost it).
//
// θ = [p1 p2 p3 fd1 fd2]. NavAdaptive.cpp adapts 7 parameters (adds Coulomb terms sgn(ẋ)); the
// plant here has viscous friction only, so the 5-parameter form of the VFC is used.
// γ is an analysis constant (it is not used by the control law): default 0.0125 = 1.125/(2k).
#pragma once

#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/control/robot/navigation_function.hpp"
#include "fw/control/robot/status.hpp"
#include "fw/control/robot/two_link_model.hpp"
#include "fw/core/core_instances.hpp"
#include "fw/core/eigen.hpp"

namespace fw::robot {

template <typename S>
class AdaptiveNavigation {
 public:
  struct Params {
    ArmGeometry<S> geometry{};
    SphereWorld<S> world{};
    S k = S(45);                                               ///< (thesis)
    S gamma[5] = {S(0.02), S(0.01), S(0.01), S(1.0), S(1.0)};  ///< Γ2 (thesis) + friction entries
    S theta0[5] = {S(1.5), S(0.35), S(0.2), S(5.0), S(3.0)};   ///< initial θ̂ (project choice)
    S lyap_gamma = S(0.0125);                                  ///< γ of (2.36); must exceed 1/(2k)
    bool adapt = true;  ///< false: θ̂2 stays at theta0 (update law (2.32) off)
    S min_abs_det = S(1e-3);
    S dt = S(1e-3);           ///< control period [s] (1 kHz, thesis); the update law integrates over it
  };

  struct State {
    S theta[5];
    S theta_dot_prev[5];
    bool primed;
  };

  struct Input {
    Vec2<S> q = Vec2<S>::Zero();
    Vec2<S> qd = Vec2<S>::Zero();
  };

  struct Output {
    Vec2<S> tau = Vec2<S>::Zero();
    Vec2<S> tau_task = Vec2<S>::Zero();  ///< τs
    Vec2<S> eta = Vec2<S>::Zero();       ///< ηs (with the velocity estimate)
    Vec2<S> x = Vec2<S>::Zero();
    Vec2<S> grad = Vec2<S>::Zero();      ///< ∇φ(x)
    Theta<S> theta_hat = Theta<S>::Zero();
    S phi = S(1);
    S clearance = S(0);
    Status status = Status::kOk;

    Output() = default;
    /// Every member left for the caller to set (step()'s accepted path assigns all of them).
    explicit Output(Uninitialized) : tau(), tau_task(), eta(), x(), grad(), theta_hat() {}
  };

  /// Everything the law needs at (q, q̇): kinematics, φ and its derivatives, the regressor.
  struct Terms {
    ArmTrig<S> trig;  ///< sin/cos of q1, q2, q1 + q2, once per step
    Vec2<S> x, xd, grad, eta;
    Mat2<S> j, jinv, hess;
    Regressor<S> yq;  ///< Y(q, q̇; a, b, c): τ-space regressor, Ys = J⁻ᵀ yq
    S phi = S(1);
    S clearance = S(0);
  };

  explicit AdaptiveNavigation(const Params& p = Params{}) : p_(p), period_ok_(p.dt > S(0) && fw::isfinite(p.dt)) { reset(); }

  void reset();

  static Status terms(const Params& p, const Vec2<S>& q, const Vec2<S>& qd, Terms& t);

  /// One control period of Params::dt. Refused (zero torque, state unchanged): kBadPeriod if
  /// Params::dt is not > 0 or not finite, kBadInput for a non-finite q or q̇, and the field's,
  /// the Jacobian's and the result's reasons below.
  Output step(const Input& in);

  /// V2 (2.36) at the true state for the true parameters (monitoring/tests). Negative if
  /// undefined (outside the free space or singular Jacobian).
  S lyapunov(const Vec2<S>& q, const Vec2<S>& qd, const Theta<S>& theta_true) const;

  Theta<S> theta_hat() const { return detail::to_vec(s_.theta); }
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  State s_{};
  bool period_ok_;  ///< Params::dt > 0 and finite (checked once at construction)
};

// AdaptiveNavigation members, inline on the target and compiled once per scalar on the host
// (fw/core/core_instances.hpp).
template <typename S>
FW_CORE_INLINE void AdaptiveNavigation<S>::reset() {
  for (int i = 0; i < 5; ++i) {
    s_.theta[i] = p_.theta0[i];
    s_.theta_dot_prev[i] = S(0);
  }
  s_.primed = false;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveNavigation<S>::terms(const Params& p, const Vec2<S>& q, const Vec2<S>& qd, Terms& t) -> Status {
  t.trig = arm_trig(q);
  t.x = forward_kinematics(p.geometry, t.trig);
  t.j = jacobian(p.geometry, t.trig);
  if (!inverse2(t.j, t.jinv, p.min_abs_det)) return Status::kSingularJacobian;
  NavValue<S> nv{Uninitialized{}};  // navigation_function assigns every member on every path
  const Status st = navigation_function(p.world, t.x, nv);
  t.phi = nv.phi;
  t.clearance = nv.clearance;
  if (st != Status::kOk) return st;
  t.grad = nv.grad;
  t.hess = nv.hess;
  t.xd = fw::mul(t.j, qd);
  t.eta = t.xd + t.grad;
  const Mat2<S> jdot = jacobian_dot(p.geometry, t.trig, qd);
  const Vec2<S> b = fw::mul(t.jinv, t.grad);
  const Vec2<S> a = fw::mul(t.jinv, Vec2<S>(fw::mul(t.hess, t.xd) - fw::mul(jdot, b)));
  t.yq = regressor<S>(t.trig, qd, a, b, Vec2<S>(-qd));
  return Status::kOk;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveNavigation<S>::step(const Input& in) -> Output {
  // A refusal: zero torques, ηs and ∇φ, the committed θ̂, and x, φ, clearance where computed.
  auto refused = [this](Status why) {
    Output r;
    r.theta_hat = detail::to_vec(s_.theta);
    r.status = why;
    return r;
  };
  if (!period_ok_) return refused(Status::kBadPeriod);
  if (!all_finite(in.q) || !all_finite(in.qd)) return refused(Status::kBadInput);
  Terms t;
  const Status st = terms(p_, in.q, in.qd, t);
  auto refused_at = [&](Status why) {
    Output r = refused(why);
    r.phi = t.phi;
    r.clearance = t.clearance;
    r.x = t.x;
    return r;
  };
  if (st != Status::kOk) return refused_at(st);
  const Regressor<S> ys = fw::mul(t.jinv.transpose(), t.yq);
  Theta<S> thd = fw::mul(ys.transpose(), t.eta);
  for (int i = 0; i < 5; ++i) thd(i) = p_.gamma[i] * thd(i);
  State next = s_;
  if (p_.adapt) detail::trapezoid_update(next.theta, next.theta_dot_prev, next.primed, thd, p_.dt);
  const Theta<S> th = detail::to_vec(next.theta);
  const Vec2<S> tau_s = -t.eta * p_.k - ys * th;
  const Vec2<S> tau = fw::mul(t.j.transpose(), tau_s);
  if (!all_finite(tau) || !all_finite(th)) return refused_at(Status::kNonFinite);
  s_ = next;
  Output out{Uninitialized{}};  // every member assigned below: no zero fill to overwrite
  out.tau = tau;
  out.tau_task = tau_s;
  out.eta = t.eta;
  out.x = t.x;
  out.grad = t.grad;
  out.theta_hat = th;
  out.phi = t.phi;
  out.clearance = t.clearance;
  out.status = Status::kOk;
  return out;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveNavigation<S>::lyapunov(const Vec2<S>& q, const Vec2<S>& qd, const Theta<S>& theta_true) const -> S {
  Terms t;
  if (terms(p_, q, qd, t) != Status::kOk) return S(-1);
  const Mat2<S> mx = t.jinv.transpose() * mass_matrix(theta_true, t.trig) * t.jinv;
  S inner = S(0.5) * t.eta.dot(mx * t.eta);
  for (int i = 0; i < 5; ++i) {
    const S e = theta_true(i) - s_.theta[i];
    inner += S(0.5) * e * e / p_.gamma[i];
  }
  return t.phi + p_.lyap_gamma * inner;
}

FW_CORE_EXTERN_INSTANCES(AdaptiveNavigation, RobotFixed);

}  // namespace fw::robot
