// Sphere-world navigation function of the NF experiment, thesis (2.54)-(2.55)
// (Rimon-Koditschek):
//
//   φ(x) = γd / (γd^κ + β)^(1/κ),   γd = ‖x - x*‖²,   β = β0 β1 β2 β3 β4
//   β0 = r0² - ‖x - c0‖²  (workspace disc),   βi = ‖x - ci‖² - ri²  (obstacles)
//
// Numerics. With κ = 14, γd^κ spans ~1e-40…1e-7 and β ~1e-14…1e-5 over the free space, so
// the literal formula underflows in float. Everything is evaluated in logarithms instead:
//   ln β = Σ ln βi                      (no product underflow)
//   L = κ ln γd − ln β = ln(γd^κ / β)   (the rescaled ratio)
//   w = γd^κ / (γd^κ + β) = σ(L),  1 − w = σ(−L)   (σ = logistic, evaluated branch-stably)
//   ln T = ln(γd^κ + β) = ln β + softplus(L),  D = T^(−1/κ) = exp(−ln T / κ)
//   φ = γd D
// and the derivatives in terms of these bounded quantities (G = ∇ ln β = Σ ∇βi / βi,
// ω = w / γd = γd^(κ−1)/T):
//   ∇φ = A u,   A = D (1 − w),   u = ∇γd − (γd/κ) G
//   ∇A / A = −(κ+1) ω ∇γd + (w − (1 − w)/κ) G
//   ∂u/∂x = ∇²γd − (1/κ)(G ∇γdᵀ + γd ∇G),   ∇G = Σ (∇²βi/βi − ∇βi ∇βiᵀ / βi²)
//   H = ∇²φ = A (u (∇A/A)ᵀ + ∂u/∂x)
// Derivation: ∇φ = T^(−1/κ)[∇γd − (γd/(κT)) ∇T], ∇T = κ γd^(κ−1) ∇γd + β G, and
// γd^(κ−1)/T · γd = w, β/T = 1 − w. Tests check φ, ∇φ, H against central differences and the
// float evaluation against a double reference of the literal formula over the free space.
//
// Outside the free space (any βi ≤ 0) φ is undefined: status kOutsideFreeSpace, φ = 1,
// gradient and Hessian zero.
#pragma once

#include <cstddef>

#include "fw/control/robot/robot_math.hpp"
#include "fw/control/robot/status.hpp"
#include "fw/core/eigen.hpp"

namespace fw::robot {

template <typename S>
struct SphereWorld {
  static constexpr int kObstacles = 4;
  // Goal x*: not given in the thesis; chosen inside the free space across the obstacle field
  // from x(0) ≈ (0.330, 0.190), see docs/robot.md.
  S goal1 = S(0.68);
  S goal2 = S(0.0);
  // Workspace disc (2.55).
  S c01 = S(0.5064);
  S c02 = S(0.0275);
  S r0 = S(0.28);
  // Obstacles 1..4 (2.55); the minus signs of c1y and c2y are inferred (without them
  // obstacles 1 and 4 overlap).
  S cx[kObstacles] = {S(0.63703), S(0.4011), S(0.3788), S(0.6336)};
  S cy[kObstacles] = {S(-0.11342), S(-0.0735), S(0.1529), S(0.12689)};
  S r[kObstacles] = {S(0.03), S(0.03), S(0.03), S(0.03)};
  S kappa = S(14);  ///< κ, a positive integer (2.54)
};

template <typename S>
struct NavValue {
  S phi = S(1);
  Vec2<S> grad = Vec2<S>::Zero();
  Mat2<S> hess = Mat2<S>::Zero();
  S clearance = S(0);  ///< min distance to an obstacle surface or the workspace boundary [m]

  NavValue() = default;
  /// For navigation_function(), which assigns every member on every path.
  explicit NavValue(Uninitialized) : grad(), hess() {}
};

namespace detail {
/// Logistic σ(L) = 1/(1+e^−L) without overflow for |L| large.
template <typename S>
S logistic(S l) {
  if (l >= S(0)) return S(1) / (S(1) + math::exp(-l));
  const S e = math::exp(l);
  return e / (S(1) + e);
}
/// softplus(L) = ln(1 + e^L) without overflow.
template <typename S>
S softplus(S l) {
  if (l > S(0)) return l + math::log(S(1) + math::exp(-l));
  return math::log(S(1) + math::exp(l));
}
}  // namespace detail

/// The scalars of the stable form as functions of γd and ln β only (φ = γd D). Exposed so a
/// test can take the limit ln β → −∞ (the boundary) that no representable x reaches.
template <typename S>
struct NavScalars {
  S w = S(0);            ///< γd^κ / T
  S one_minus_w = S(1);  ///< β / T
  S omega = S(0);        ///< w / γd
  S d = S(0);            ///< T^(−1/κ)
  S phi = S(0);          ///< γd D
};

template <typename S>
NavScalars<S> nav_scalars(S gd, S ln_beta, S kappa) {
  NavScalars<S> r;
  S ln_t = ln_beta;  // ln T
  if (gd > S(0)) {
    const S ln_gd = math::log(gd);
    const S l = kappa * ln_gd - ln_beta;
    // σ(L), σ(−L) and softplus(L) all use e = exp(−|L|) on their stable branch (the value
    // detail::logistic / detail::softplus compute): one exp instead of three, the same
    // expressions otherwise, so the results are bit-identical (nf_test proves it).
    const S e = math::exp(-fw::abs(l));
    const S ope = S(1) + e;
    if (l >= S(0)) {
      r.w = S(1) / ope;
      r.one_minus_w = e / ope;
    } else {
      r.w = e / ope;
      r.one_minus_w = S(1) / ope;
    }
    const S log_ope = math::log(ope);
    ln_t = ln_beta + (l > S(0) ? S(l + log_ope) : log_ope);
    r.omega = math::exp((kappa - S(1)) * ln_gd - ln_t);
  }
  r.d = math::exp(-ln_t / kappa);
  r.phi = gd * r.d;
  return r;
}

/// φ, ∇φ, ∇²φ at task-space point x (stable form above).
template <typename S>
Status navigation_function(const SphereWorld<S>& w, const Vec2<S>& x, NavValue<S>& out) {
  constexpr int n = SphereWorld<S>::kObstacles + 1;
  constexpr std::size_t nz = static_cast<std::size_t>(n);
  S beta[nz];
  Vec2<S> dbeta[nz];
  S d2beta[nz];  // ∇²βi = d2beta[i] I
  S clearance;
  {
    Vec2<S> e0;
    e0(0) = x(0) - w.c01;
    e0(1) = x(1) - w.c02;
    const S n0 = fw::squared_norm(e0);
    beta[0] = w.r0 * w.r0 - n0;
    dbeta[0] = e0 * S(-2);
    d2beta[0] = S(-2);
    clearance = w.r0 - fw::sqrt(n0);
  }
  for (int i = 0; i < SphereWorld<S>::kObstacles; ++i) {
    Vec2<S> ei;
    ei(0) = x(0) - w.cx[i];
    ei(1) = x(1) - w.cy[i];
    const S ni = fw::squared_norm(ei);
    beta[i + 1] = ni - w.r[i] * w.r[i];
    dbeta[i + 1] = ei * S(2);
    d2beta[i + 1] = S(2);
    const S ci = fw::sqrt(ni) - w.r[i];
    if (ci < clearance) clearance = ci;
  }
  out.clearance = clearance;
  for (int i = 0; i < n; ++i) {
    if (!(beta[i] > S(0))) {
      out.phi = S(1);
      out.grad.setZero();
      out.hess.setZero();
      return Status::kOutsideFreeSpace;
    }
  }
  S ln_beta = S(0);
  Vec2<S> g = Vec2<S>::Zero();      // ∇ ln β
  Mat2<S> dg = Mat2<S>::Zero();     // ∇² ln β
  for (int i = 0; i < n; ++i) {
    ln_beta += math::log(beta[i]);
    const S inv = S(1) / beta[i];
    const Vec2<S> gi = dbeta[i] * inv;
    g += gi;
    // dg += I (d2beta inv) - gi giᵀ, element by element: the same sums (1·s = s, 0·s − x = −x
    // exactly) without the four products by the identity's ones and zeros and with the
    // symmetric off-diagonal formed once (~10 instructions per fixed-point product).
    const S s = d2beta[i] * inv;
    const S off = gi(0) * gi(1);
    dg(0, 0) += s - gi(0) * gi(0);
    dg(1, 1) += s - gi(1) * gi(1);
    dg(0, 1) -= off;
    dg(1, 0) -= off;
  }

  Vec2<S> ed;
  ed(0) = x(0) - w.goal1;
  ed(1) = x(1) - w.goal2;
  const S gd = fw::squared_norm(ed);
  const Vec2<S> dgd = ed * S(2);
  const S kappa = w.kappa;

  const NavScalars<S> sc = nav_scalars(gd, ln_beta, kappa);
  const S wgt = sc.w;
  const S one_m_w = sc.one_minus_w;
  const S omega = sc.omega;
  const S d = sc.d;
  const S a = d * one_m_w;
  const Vec2<S> u = dgd - g * (gd / kappa);
  const Vec2<S> da_over_a = dgd * (-(kappa + S(1)) * omega) + g * (wgt - one_m_w / kappa);
  const Mat2<S> du = Mat2<S>::Identity() * S(2) - (g * dgd.transpose() + dg * gd) / kappa;

  out.phi = sc.phi;
  out.grad = u * a;
  out.hess = (u * da_over_a.transpose() + du) * a;
  // Symmetrise (exact in exact arithmetic; removes rounding asymmetry).
  const S off = (out.hess(0, 1) + out.hess(1, 0)) * S(0.5);
  out.hess(0, 1) = off;
  out.hess(1, 0) = off;
  if (!fw::isfinite(out.phi) || !all_finite(out.grad) || !all_finite(out.hess)) return Status::kNonFinite;
  return Status::kOk;
}

}  // namespace fw::robot
