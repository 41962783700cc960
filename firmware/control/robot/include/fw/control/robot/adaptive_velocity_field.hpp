// Adaptive velocity-field controller, thesis (2.5)-(2.12), Lyapunov function (2.21).
//
//   η1 = q̇ − ϑ(q)                                                  (2.5)
//   Y1 θ = M(q) (∂ϑ/∂q) q̇ + Vm(q, q̇) ϑ(q) + Fd q̇                   (2.8) (+ friction, as run)
//   τ = −(K + ρ ‖∂V/∂q‖²) η1 + Y1 θ̂1                                (2.9)
//   θ̂̇1 = −Γ1 Y1ᵀ η1   (θ̂̇1 = 0 with Params::adapt = false)            (2.10)
//   V1 = ½ η1ᵀ M η1 + ½ θ̃1ᵀ Γ1⁻¹ θ̃1,   θ̃1 = θ − θ̂1                   (2.21), V̇1 = −η1ᵀ(K+ρ‖∂V/∂q‖²)η1
//
// θ = [p1 p2 p3 fd1 fd2] (the 5-parameter form of vfc.cpp). The update law is integrated with
// the trapezoidal rule on sampled derivatives (the rule of fw::Trapezoid, which vfc.cpp runs);
// the estimate is updated first and the torque uses the updated estimate, as in vfc.cpp.
// The state is kept in plain arrays so that State is trivially copyable (Eigen matrices are
// not); a unit test proves the update is bit-identical to fw::Trapezoid.
//
// The function V of the norm-squared gradient term (Params::gradient):
//   kJointQuadratic  V = qᵀq,      ∂V/∂q = 2q,     ‖∂V/∂q‖² = 4‖q‖²    (vfc.cpp, the default)
//   kTaskHalfNorm    V = ½ xᵀx,    ∂V/∂q = xᵀJ(q), ‖∂V/∂q‖² = ‖Jᵀx‖²   (Appendix A, (A.4))
// Appendix A proves (A.1) for V = ½xᵀx; vfc.cpp runs 4‖q‖². Both keep V̇1 ≤ 0 (the term only
// adds damping); docs/robot.md gives the contour error with each.
//
// Project choices (the thesis leaves them open, docs/robot.md): ρ = 0.1 (vfc.cpp scales the
// norm-squared term by an unlisted gain), Γ1 friction entries 5, initial θ̂ from vfc.cpp.
// Params::adapt = false freezes θ̂1 at θ̂1(0) (the non-adaptive comparison of docs/robot.md).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fw/control/robot/status.hpp"
#include "fw/control/robot/two_link_model.hpp"
#include "fw/control/robot/velocity_field.hpp"
#include "fw/core/core_instances.hpp"
#include "fw/core/eigen.hpp"

namespace fw::robot {

namespace detail {
/// x += dt/2 (ẋ + ẋ_prev) (first call: x += dt ẋ), the rule of fw::Trapezoid, on plain arrays.
template <typename S, std::size_t N>
void trapezoid_update(S (&x)[N], S (&prev)[N], bool& primed, const Vec<S, static_cast<int>(N)>& xdot, S dt) {
  for (int i = 0; i < static_cast<int>(N); ++i) {
    if (primed) {
      x[i] += (xdot(i) + prev[i]) * (dt * S(0.5));
    } else {
      x[i] += xdot(i) * dt;
    }
    prev[i] = xdot(i);
  }
  primed = true;
}

template <typename S, std::size_t N>
Vec<S, static_cast<int>(N)> to_vec(const S (&a)[N]) {
  Vec<S, static_cast<int>(N)> v;
  for (int i = 0; i < static_cast<int>(N); ++i) v(i) = a[i];
  return v;
}
}  // namespace detail

/// V(q) of the norm-squared gradient term in (2.9).
enum class GradientTerm : std::uint8_t {
  kJointQuadratic = 0,  ///< V = qᵀq, ‖∂V/∂q‖² = 4‖q‖² (vfc.cpp)
  kTaskHalfNorm = 1,    ///< V = ½ xᵀx, ‖∂V/∂q‖² = ‖J(q)ᵀ x‖² (Appendix A, (A.4))
};

template <typename S>
class AdaptiveVelocityField {
 public:
  struct Params {
    ArmGeometry<S> geometry{};
    ContourFieldParams<S> field{};
    S k1 = S(25);             ///< K = diag(25, 15) (thesis)
    S k2 = S(15);
    S rho = S(0.1);           ///< weight of ‖∂V/∂q‖² in (2.9) (project choice)
    GradientTerm gradient = GradientTerm::kJointQuadratic;  ///< V of the ‖∂V/∂q‖² term
    bool adapt = true;        ///< false: θ̂1 stays at theta0 (update law (2.10) off)
    S gamma[5] = {S(3), S(1), S(5), S(5), S(5)};        ///< Γ1 = diag(3, 1, 5) (thesis) + friction entries
    S theta0[5] = {S(0.5), S(-0.5), S(0.5), S(5.0), S(5.0)};  ///< initial θ̂ (vfc.cpp startControl)
    S min_abs_det = S(1e-3);  ///< |det J| = l1 l2 |sin q2| below this: singular (q2 ≈ 0.35°)
    S dt = S(1e-3);           ///< control period [s] (1 kHz, thesis); the update law integrates over it
  };

  struct State {
    S theta[5];
    S theta_dot_prev[5];
    bool primed;
  };

  struct Input {
    Vec2<S> q = Vec2<S>::Zero();
    Vec2<S> qd = Vec2<S>::Zero();  ///< velocity estimate
  };

  struct Output {
    Vec2<S> tau = Vec2<S>::Zero();
    Vec2<S> eta = Vec2<S>::Zero();       ///< η1 (with the velocity estimate)
    Vec2<S> field = Vec2<S>::Zero();     ///< ϑ(q)
    Vec2<S> x = Vec2<S>::Zero();         ///< end effector
    Theta<S> theta_hat = Theta<S>::Zero();
    S contour = S(0);                    ///< f(x)
    Status status = Status::kOk;

    Output() = default;
    /// Every member left for the caller to set (step()'s accepted path assigns all of them).
    explicit Output(Uninitialized) : tau(), eta(), field(), x(), theta_hat() {}
  };

  explicit AdaptiveVelocityField(const Params& p = Params{}) : p_(p), period_ok_(p.dt > S(0) && fw::isfinite(p.dt)) { reset(); }

  void reset();

  /// One control period of Params::dt. Refused (zero torque, state unchanged): kBadPeriod if
  /// Params::dt is not > 0 or not finite, kBadInput for a non-finite q or q̇, and the field's,
  /// the Jacobian's and the result's reasons below.
  Output step(const Input& in);

  /// V1 (2.21) at the true state (q, q̇) for the true parameters θ (monitoring/tests only).
  /// Returns a negative value if the field is undefined at q.
  S lyapunov(const Vec2<S>& q, const Vec2<S>& qd, const Theta<S>& theta_true) const;

  /// ‖∂V/∂q‖² of (2.9) for the configured V (jf: the field terms at q).
  S gradient_norm_sq(const JointField<S>& jf, const Vec2<S>& q) const;

  Theta<S> theta_hat() const { return detail::to_vec(s_.theta); }
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  State s_{};
  bool period_ok_;  ///< Params::dt > 0 and finite (checked once at construction)
};

// AdaptiveVelocityField members, inline on the target and compiled once per scalar on the host
// (fw/core/core_instances.hpp).
template <typename S>
FW_CORE_INLINE void AdaptiveVelocityField<S>::reset() {
  for (int i = 0; i < 5; ++i) {
    s_.theta[i] = p_.theta0[i];
    s_.theta_dot_prev[i] = S(0);
  }
  s_.primed = false;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveVelocityField<S>::step(const Input& in) -> Output {
  // A refusal: zero torque, η, ϑ and f, the committed θ̂, and x where it was computed.
  auto refused = [this](Status why, const Vec2<S>& x) {
    Output r;
    r.theta_hat = detail::to_vec(s_.theta);
    r.x = x;
    r.status = why;
    return r;
  };
  if (!period_ok_) return refused(Status::kBadPeriod, Vec2<S>::Zero());
  if (!all_finite(in.q) || !all_finite(in.qd)) return refused(Status::kBadInput, Vec2<S>::Zero());
  JointField<S> jf;
  const Status st = contour_field_joint(p_.geometry, p_.field, in.q, p_.min_abs_det, jf);
  if (st != Status::kOk) return refused(st, jf.x);
  const Vec2<S> eta = in.qd - jf.v;
  const Regressor<S> y = regressor<S>(jf.trig, in.qd, fw::mul(jf.dv_dq, in.qd), jf.v, in.qd);
  Theta<S> thd = fw::mul(y.transpose(), eta);
  for (int i = 0; i < 5; ++i) thd(i) = -p_.gamma[i] * thd(i);
  State next = s_;
  if (p_.adapt) detail::trapezoid_update(next.theta, next.theta_dot_prev, next.primed, thd, p_.dt);
  const Theta<S> th = detail::to_vec(next.theta);
  const S extra = p_.rho * gradient_norm_sq(jf, in.q);
  Vec2<S> tau = y * th;
  tau(0) -= (p_.k1 + extra) * eta(0);
  tau(1) -= (p_.k2 + extra) * eta(1);
  if (!all_finite(tau) || !all_finite(th)) return refused(Status::kNonFinite, jf.x);
  s_ = next;
  Output out{Uninitialized{}};  // every member assigned below: no zero fill to overwrite
  out.tau = tau;
  out.eta = eta;
  out.field = jf.v;
  out.x = jf.x;
  out.theta_hat = th;
  out.contour = jf.f;
  out.status = Status::kOk;
  return out;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveVelocityField<S>::lyapunov(const Vec2<S>& q, const Vec2<S>& qd, const Theta<S>& theta_true) const -> S {
  JointField<S> jf;
  if (contour_field_joint(p_.geometry, p_.field, q, p_.min_abs_det, jf) != Status::kOk) return S(-1);
  const Vec2<S> eta = qd - jf.v;
  S v = S(0.5) * eta.dot(mass_matrix(theta_true, jf.trig) * eta);
  for (int i = 0; i < 5; ++i) {
    const S e = theta_true(i) - s_.theta[i];
    v += S(0.5) * e * e / p_.gamma[i];
  }
  return v;
}

template <typename S>
FW_CORE_INLINE auto AdaptiveVelocityField<S>::gradient_norm_sq(const JointField<S>& jf, const Vec2<S>& q) const -> S {
  if (p_.gradient == GradientTerm::kTaskHalfNorm) return fw::squared_norm(fw::mul(jf.j.transpose(), jf.x));
  return S(4) * fw::squared_norm(q);
}

FW_CORE_EXTERN_INSTANCES(AdaptiveVelocityField, RobotFixed);

}  // namespace fw::robot
