// Circular-contour velocity field of the VFC experiment, thesis (2.49)-(2.50), (A.2)-(A.3):
//
//   e = x - xc,  f(x) = ‖e‖² - r0²,  g(x) = ‖∂f/∂x‖ = 2‖e‖
//   K(x) = k0 / (|f| g + ε),   c(x) = c0 exp(-μ |f|) / g
//   ϑx(x) = -2 K f e + 2 c R e,   R = [0 -1; 1 0]  (R e = [-(x2 - xc2), x1 - xc1])
//   ϑ(q) = J⁻¹(q) ϑx(x(q))
//
// The first term pulls the end effector onto the circle ‖e‖ = r0, the second drives it
// counter-clockwise along it at speed ≈ c0 (2 c ‖e‖ = c0 on the contour). The thesis writes
// |f| as sqrt(f²) (listing: A = sqrt(fz*fz)).
//
// Derivatives, structurally (DESIGN.md: never transcribed from the listing):
//   ∇|f| = sgn(f) 2e,  ∇g = 2e/‖e‖,  ∇K = -(K²/k0)(g ∇|f| + |f| ∇g),  ∇c = c (-μ ∇|f| - ∇g/g)
//   ∂ϑx/∂x = -2 e (f ∇K + K ∇f)ᵀ - 2 K f I + 2 (R e) ∇cᵀ + 2 c R
//   J ϑ = ϑx  ⇒  ∂ϑ/∂q = J⁻¹ (∂ϑx/∂x J - [∂J/∂q1 ϑ, ∂J/∂q2 ϑ])
// K f is C¹ across f = 0 (f ∇|f| → 0), but c(x) has a kink there (e^{-μ|f|}), so ∂ϑ/∂q jumps
// by a bounded amount when the end effector crosses the contour; sgn(0) = 0 is used. The field
// is undefined at e = 0 (contour centre): status kFieldSingular.
#pragma once

#include "fw/control/robot/robot_math.hpp"
#include "fw/control/robot/status.hpp"
#include "fw/control/robot/two_link_model.hpp"
#include "fw/core/eigen.hpp"

namespace fw::robot {

template <typename S>
struct ContourFieldParams {
  S xc1 = S(0.54155);   ///< circle centre [m] (2.49); the sign of xc2 is as printed (+)
  S xc2 = S(0.044075);
  S r0 = S(0.2);        ///< contour radius [m] (the text calls r0 the "diameter", but f = ‖e‖² − r0² makes it the radius)
  S eps = S(0.005);     ///< ε [m³]
  S mu = S(20.0);       ///< μ [1/m]
  S k0 = S(0.25);       ///< normal convergence speed [m/s]
  S c0 = S(0.25);       ///< tangential speed [m/s]
  S min_radius = S(1e-4);  ///< ‖e‖ below this: field undefined
};

template <typename S>
struct TaskField {
  Vec2<S> v;      ///< ϑx
  Mat2<S> dv_dx;  ///< ∂ϑx/∂x
  S f = S(0);     ///< contour function f(x)
};

template <typename S>
Status contour_field_task(const ContourFieldParams<S>& p, const Vec2<S>& x, TaskField<S>& out) {
  Vec2<S> e;
  e(0) = x(0) - p.xc1;
  e(1) = x(1) - p.xc2;
  const S n2 = fw::squared_norm(e);
  const S n = fw::sqrt(n2);
  if (!(n > p.min_radius)) return Status::kFieldSingular;
  const S f = n2 - p.r0 * p.r0;
  const S af = fw::abs(f);
  const S sf = fw::sign(f);
  const S g = S(2) * n;
  const S den = af * g + p.eps;
  const S kx = p.k0 / den;
  const S cx = p.c0 * math::exp(-p.mu * af) / g;

  Vec2<S> re;
  re(0) = -e(1);
  re(1) = e(0);

  const Vec2<S> grad_f = e * S(2);
  const Vec2<S> grad_af = grad_f * sf;
  const Vec2<S> grad_g = e * (S(2) / n);
  const Vec2<S> grad_k = (grad_af * g + grad_g * af) * (-kx * kx / p.k0);
  const Vec2<S> grad_c = (grad_af * (-p.mu) - grad_g / g) * cx;

  out.f = f;
  out.v = e * (S(-2) * kx * f) + re * (S(2) * cx);
  // ∂ϑx/∂x = −2 e (f∇K + K∇f)ᵀ − 2Kf I + 2 (Re) ∇cᵀ + 2c R, R = [0 −1; 1 0], summed in this
  // order with I and R entered by their entries: the same values as the matrix expression
  // (1·s = s, 0·s = 0, adding 0 is exact) without 8 products and 4 additions by the zeros
  // and ones (~10 instructions per fixed-point product). field_test proves equality.
  const S two_kf = S(2) * kx * f;
  const S two_c = S(2) * cx;
  out.dv_dx = e * (grad_k * f + grad_f * kx).transpose() * S(-2);
  out.dv_dx(0, 0) -= two_kf;
  out.dv_dx(1, 1) -= two_kf;
  out.dv_dx += re * grad_c.transpose() * S(2);
  out.dv_dx(0, 1) -= two_c;
  out.dv_dx(1, 0) += two_c;
  return Status::kOk;
}

template <typename S>
struct JointField {
  ArmTrig<S> trig;   ///< sin/cos of q1, q2, q1 + q2 (reused by the controller's regressor)
  Vec2<S> x;         ///< end effector position
  Mat2<S> j;         ///< J(q)
  Vec2<S> vx;        ///< ϑx(x)
  Vec2<S> v;         ///< ϑ(q) = J⁻¹ ϑx
  Mat2<S> dv_dq;     ///< ∂ϑ/∂q
  S f = S(0);        ///< contour function f(x(q))
};

/// Joint-space field ϑ(q) and ∂ϑ/∂q; non-kOk status leaves `out` partly filled (trig, x, j).
template <typename S>
Status contour_field_joint(const ArmGeometry<S>& geo, const ContourFieldParams<S>& p, const Vec2<S>& q,
                           S min_abs_det, JointField<S>& out) {
  out.trig = arm_trig(q);
  out.x = forward_kinematics(geo, out.trig);
  out.j = jacobian(geo, out.trig);
  Mat2<S> jinv;
  if (!inverse2(out.j, jinv, min_abs_det)) return Status::kSingularJacobian;
  TaskField<S> tf;
  const Status st = contour_field_task(p, out.x, tf);
  if (st != Status::kOk) return st;
  out.vx = tf.v;
  out.f = tf.f;
  out.v = fw::mul(jinv, tf.v);
  out.dv_dq = fw::mul(jinv, Mat2<S>(fw::mul(tf.dv_dx, out.j) - jacobian_times_vector_partial(geo, out.trig, out.v)));
  return Status::kOk;
}

}  // namespace fw::robot
