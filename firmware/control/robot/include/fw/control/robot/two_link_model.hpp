// Planar 2-link arm model of the thesis's WAM experiment (joints 1 and 4, others locked),
// thesis (2.45)-(2.48), (2.51)-(2.52):
//
//   M(q) q̈ + Vm(q, q̇) q̇ + Fd q̇ = τ
//   M11 = p1 + 2 p2 c2,  M12 = M21 = p3 + p2 c2,  M22 = p3                     (2.46)
//   Vm11 = -p2 s2 q̇2,    Vm12 = -p2 s2 (q̇1 + q̇2),  Vm21 = p2 s2 q̇1,  Vm22 = 0   (2.47)
//   Fd = diag(fd1, fd2)
//   x = [l1 c1 + l2 c12, l1 s1 + l2 s12]                                       (2.51)
//   J = ∂x/∂q                                                                  (2.52)
//
// The parameter vector is the 5-entry, friction-augmented θ = [p1 p2 p3 fd1 fd2] that the
// thesis's vfc.cpp listing adapts. The signs of (2.47) were lost in the text; they are
// chosen so that Ṁ - 2Vm is skew-symmetric (Property 2, (2.3)), which a unit test proves.
//
// `regressor(q, q̇, a, b, c)` is the one linear parameterisation every controller here uses:
//   Y(q, q̇; a, b, c) θ = M(q) a + Vm(q, q̇) b + Fd c.
// VFC (2.8):  Y1 = Y(q, q̇; ∂ϑ/∂q q̇, ϑ, q̇);   NF (2.28): Y2 = Y(q, q̇; H q̇, ∇φ, -q̇)
// (task-space variant: see adaptive_navigation.hpp).
//
// Every function of q needs only sin/cos of q1, q2 and q1 + q2. `ArmTrig<S>` holds the six
// values, computed once per step by `arm_trig(q)` and passed to the kinematics, the model
// terms and the regressor (on the FPU-less Cortex-M3 a fixed-point sin/cos costs
// ~90 instructions, and the VFC/NF steps used to evaluate 18 of them). Each q overload is the
// ArmTrig overload applied to arm_trig(q): the same expressions on the same sin/cos values,
// so both give bit-identical results (tests/unit/robot/model_test.cpp proves it in double).
#pragma once

#include "fw/control/robot/robot_math.hpp"
#include "fw/core/eigen.hpp"

namespace fw::robot {

template <typename S>
using Theta = Vec<S, 5>;  ///< [p1 p2 p3 fd1 fd2]
template <typename S>
using Regressor = Mat<S, 2, 5>;

/// Link lengths of the experiment (2.51): l1 = 0.558 m, l2 = 0.291 m.
template <typename S>
struct ArmGeometry {
  S l1 = S(0.558);
  S l2 = S(0.291);
};

/// sin/cos of q1, q2 and q12 = q1 + q2 (q12's from q1's and q2's in fixed point:
/// math::sin_cos_sum).
template <typename S>
struct ArmTrig {
  S s1, c1, s2, c2, s12, c12;
};

template <typename S>
ArmTrig<S> arm_trig(const Vec2<S>& q) {
  ArmTrig<S> t;
  math::sin_cos(q(0), t.s1, t.c1);
  math::sin_cos(q(1), t.s2, t.c2);
  math::sin_cos_sum(q(0), q(1), t.s1, t.c1, t.s2, t.c2, t.s12, t.c12);
  return t;
}

template <typename S>
Mat2<S> mass_matrix(const Theta<S>& th, const ArmTrig<S>& t) {
  const S c2 = t.c2;
  Mat2<S> m;
  m(0, 0) = th(0) + S(2) * th(1) * c2;
  m(0, 1) = th(2) + th(1) * c2;
  m(1, 0) = m(0, 1);
  m(1, 1) = th(2);
  return m;
}
template <typename S>
Mat2<S> mass_matrix(const Theta<S>& th, const Vec2<S>& q) {
  return mass_matrix(th, arm_trig(q));
}

/// Time derivative of M along (q, q̇).
template <typename S>
Mat2<S> mass_matrix_dot(const Theta<S>& th, const ArmTrig<S>& t, const Vec2<S>& qd) {
  const S s2qd = t.s2 * qd(1);
  Mat2<S> m;
  m(0, 0) = -S(2) * th(1) * s2qd;
  m(0, 1) = -th(1) * s2qd;
  m(1, 0) = m(0, 1);
  m(1, 1) = S(0);
  return m;
}
template <typename S>
Mat2<S> mass_matrix_dot(const Theta<S>& th, const Vec2<S>& q, const Vec2<S>& qd) {
  return mass_matrix_dot(th, arm_trig(q), qd);
}

template <typename S>
Mat2<S> coriolis(const Theta<S>& th, const ArmTrig<S>& t, const Vec2<S>& qd) {
  const S ps = th(1) * t.s2;
  Mat2<S> v;
  v(0, 0) = -ps * qd(1);
  v(0, 1) = -ps * (qd(0) + qd(1));
  v(1, 0) = ps * qd(0);
  v(1, 1) = S(0);
  return v;
}
template <typename S>
Mat2<S> coriolis(const Theta<S>& th, const Vec2<S>& q, const Vec2<S>& qd) {
  return coriolis(th, arm_trig(q), qd);
}

template <typename S>
Mat2<S> friction(const Theta<S>& th) {
  Mat2<S> f = Mat2<S>::Zero();
  f(0, 0) = th(3);
  f(1, 1) = th(4);
  return f;
}

/// Y(q, q̇; a, b, c) with Y θ = M(q) a + Vm(q, q̇) b + Fd c.
template <typename S>
Regressor<S> regressor(const ArmTrig<S>& t, const Vec2<S>& qd, const Vec2<S>& a, const Vec2<S>& b,
                       const Vec2<S>& c) {
  const S c2 = t.c2;
  const S s2 = t.s2;
  Regressor<S> y = Regressor<S>::Zero();
  // M a
  y(0, 0) = a(0);
  y(0, 1) = S(2) * c2 * a(0) + c2 * a(1);
  y(0, 2) = a(1);
  y(1, 1) = c2 * a(0);
  y(1, 2) = a(0) + a(1);
  // Vm b (only p2 appears)
  y(0, 1) += -s2 * qd(1) * b(0) - s2 * (qd(0) + qd(1)) * b(1);
  y(1, 1) += s2 * qd(0) * b(0);
  // Fd c
  y(0, 3) = c(0);
  y(1, 4) = c(1);
  return y;
}
template <typename S>
Regressor<S> regressor(const Vec2<S>& q, const Vec2<S>& qd, const Vec2<S>& a, const Vec2<S>& b,
                       const Vec2<S>& c) {
  return regressor(arm_trig(q), qd, a, b, c);
}

/// Forward dynamics q̈ = M⁻¹ (τ - Vm q̇ - Fd q̇). Returns false if M is singular.
template <typename S>
bool forward_dynamics(const Theta<S>& th, const Vec2<S>& q, const Vec2<S>& qd, const Vec2<S>& tau,
                      Vec2<S>& qdd) {
  Mat2<S> minv;
  const ArmTrig<S> t = arm_trig(q);
  if (!inverse2(mass_matrix(th, t), minv, S(0))) return false;
  qdd = minv * (tau - coriolis(th, t, qd) * qd - friction(th) * qd);
  return true;
}

template <typename S>
Vec2<S> forward_kinematics(const ArmGeometry<S>& g, const ArmTrig<S>& t) {
  Vec2<S> x;
  x(0) = g.l1 * t.c1 + g.l2 * t.c12;
  x(1) = g.l1 * t.s1 + g.l2 * t.s12;
  return x;
}
template <typename S>
Vec2<S> forward_kinematics(const ArmGeometry<S>& g, const Vec2<S>& q) {
  return forward_kinematics(g, arm_trig(q));
}

template <typename S>
Mat2<S> jacobian(const ArmGeometry<S>& g, const ArmTrig<S>& t) {
  Mat2<S> j;
  j(0, 0) = -g.l1 * t.s1 - g.l2 * t.s12;
  j(0, 1) = -g.l2 * t.s12;
  j(1, 0) = g.l1 * t.c1 + g.l2 * t.c12;
  j(1, 1) = g.l2 * t.c12;
  return j;
}
template <typename S>
Mat2<S> jacobian(const ArmGeometry<S>& g, const Vec2<S>& q) {
  return jacobian(g, arm_trig(q));
}

/// det J = l1 l2 sin q2 (zero when the arm is stretched or folded).
template <typename S>
S jacobian_det(const ArmGeometry<S>& g, const Vec2<S>& q) {
  return g.l1 * g.l2 * fw::sin(q(1));
}

/// ∂J/∂q_k (k = 0, 1). Since J_ij = ∂x_i/∂q_j, (∂J/∂q_k)_ij = ∂²x_i/∂q_j∂q_k.
template <typename S>
Mat2<S> jacobian_partial(const ArmGeometry<S>& g, const ArmTrig<S>& t, int k) {
  Mat2<S> d;
  if (k == 0) {
    d(0, 0) = -g.l1 * t.c1 - g.l2 * t.c12;
    d(0, 1) = -g.l2 * t.c12;
    d(1, 0) = -g.l1 * t.s1 - g.l2 * t.s12;
    d(1, 1) = -g.l2 * t.s12;
  } else {
    d(0, 0) = -g.l2 * t.c12;
    d(0, 1) = -g.l2 * t.c12;
    d(1, 0) = -g.l2 * t.s12;
    d(1, 1) = -g.l2 * t.s12;
  }
  return d;
}
template <typename S>
Mat2<S> jacobian_partial(const ArmGeometry<S>& g, const Vec2<S>& q, int k) {
  return jacobian_partial(g, arm_trig(q), k);
}

/// J̇ = Σ_k ∂J/∂q_k q̇_k.
template <typename S>
Mat2<S> jacobian_dot(const ArmGeometry<S>& g, const ArmTrig<S>& t, const Vec2<S>& qd) {
  return jacobian_partial(g, t, 0) * qd(0) + jacobian_partial(g, t, 1) * qd(1);
}
template <typename S>
Mat2<S> jacobian_dot(const ArmGeometry<S>& g, const Vec2<S>& q, const Vec2<S>& qd) {
  return jacobian_dot(g, arm_trig(q), qd);
}

/// [∂J/∂q_1 v, ∂J/∂q_2 v]: the derivative of J(q) v with respect to q at fixed v.
template <typename S>
Mat2<S> jacobian_times_vector_partial(const ArmGeometry<S>& g, const ArmTrig<S>& t, const Vec2<S>& v) {
  Mat2<S> d;
  d.col(0) = jacobian_partial(g, t, 0) * v;
  d.col(1) = jacobian_partial(g, t, 1) * v;
  return d;
}
template <typename S>
Mat2<S> jacobian_times_vector_partial(const ArmGeometry<S>& g, const Vec2<S>& q, const Vec2<S>& v) {
  return jacobian_times_vector_partial(g, arm_trig(q), v);
}

}  // namespace fw::robot
