// Robust position tracking of the underactuated UUV (one body-x thruster, three torques),
// thesis chapter 4, equations (4.7)-(4.34), Appendix C. Conventions: fw/core/quaternion.hpp
// ((4.1)-(4.3), R maps body to inertial, R_dot = R S(w)).
//
//   ep = R'(p - pd)                                   (4.7)
//   ev = M v - R' pd'                                 (4.9)
//   r  = ev + mu ep + delta,  delta = [d1 0 0]'       (4.11)
//   B1 u1 + S(w) delta = Bd Omega, Bd = [1 0 0; 0 0 d1; 0 -d1 0], Omega = [u1 w2 w3]'  (4.16)-(4.17)
//   u_bar1 = Bd^-1 [ -mu M^-1 ev + R' pd'' - mu (M^-1 - I) R' pd' - M^-1 ep - Y1 th1_hat
//                    - kr r - rho1^2(|v|_s) r / (rho1(|v|_m) |r|_m + eps1) ]            (4.21)
//   u1 = [1 0 0] u_bar1                                                                  (4.18)
//   z  = w - Bz u_bar1,  Bz = diag(0, 1, 1)                                              (4.20)
//   u2 = S(v) M v - Y2 th2_hat - kz z - Bz' Bd' r - rho2^2 z / (rho2_m |z|_m + eps2)     (4.30)
//   V  = 1/2 r'r + 1/2 z' J z + 1/2 ep'ep                                                (4.34)
//
// Decisions the thesis leaves open (docs/uuv.md has the reasoning and the measurements):
//  * z keeps all three components: z1 = w1. With z = w - Bz u_bar1, J z_dot is exactly
//    (4.26) (-S(v)Mv + g - S(w)Jw - J Bz u_bar1_dot + u2), the r-dynamics see Bd Bz z, and
//    u2 regulates the free roll rate w1 to zero through the same law (-kz z1 - robust).
//  * u_bar1_dot (Appendix C) is computed by forward-mode AD (dual.hpp) over the very code
//    that computes u_bar1: inputs q, p, v, pd, pd', pd'' are seeded with q_dot (4.1),
//    p_dot = R v (4.4), v_dot = M^-1(-S(w)Mv + Y1 th1_hat + B1 u1) (4.5 with the model the
//    controller has) and pd', pd'', pd'''. Two derivative directions are carried so that
//    the applied (saturated) u1 enters v_dot without a second pass. The part the model
//    cannot know, d u_bar1/dv M^-1 Y1 th1_tilde, is parameter mismatch (it is exact when
//    th1_hat = th1; the tests prove it against finite differences of u_bar1).
//  * Bounding functions: with |th_tilde_i| <= |th_hat_i| (a guess within a factor two),
//      |Y1 th1_tilde| <= rho1(|v|) = c10 + c11 |v| + c12 |v|^2,
//      c11 = max(h1,h3,h5)_hat, c12 = max(h2,h4,h6)_hat;
//      |Y2 th2_tilde| <= rho2 = c20 + c21 |w| + c22 |w|^2 + c23 |Bz u_bar1_dot|,
//      c21 = max(g1,g3,g5)_hat, c22 = max(g2,g4,g6)_hat + max(J)_hat, c23 = max(J)_hat.
//    rho2 depends on w and u_bar1_dot (not on p, v): the mismatch does not depend on p,
//    and a bound in |zeta| would add ~270 N m of needless robust torque at |p| = 1.7 m.
//    The smooth norms (4.22) enter as in the thesis: rho(|.|_s) in the numerator,
//    rho(|.|_m) in the denominator; |Bz u_bar1_dot| is used as is in both.
//  * Sampled-data gain cap. Near r = 0 the robust term of (4.21) is a linear gain
//    g1 = rho1^2/eps1 (40 000 1/s for rho1 = 20 N, eps1 = 0.01) on top of kr; a loop sampled
//    at dt is monotone only while (kr + g1) dt < 1 and stable while < 2, so the term is used
//    as min(rho1_s^2/(rho1_m |r|_m + eps1), g1_max), likewise (4.30) with g2_max. Outside the
//    boundary layer (|r| large) the cap is inactive and the term is the thesis's. In the
//    proof, the mismatch residue eps1 of r'(Y1 th1_tilde - robust) becomes
//    max(eps1, rho1^2/(4 g1_max)): the ball widens, the sampled loop stays stable.
//  * Commands are saturated to the actuator limits in Params (the plant's limits); the
//    flags are reported. u_bar1_dot uses the applied u1.
//  * Any non-finite input or result -> ok = false and thrust/torques zero (the safe output).
#pragma once

#include <cstdint>

#include "fw/control/uuv/dual.hpp"  // first: fw::sqrt etc. for Dual must precede the templates
#include "fw/control/uuv/trajectory.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/quaternion.hpp"
#include "fw/core/saturation.hpp"

namespace fw::uuv {

template <typename S>
class RobustTracking {
 public:
  struct Params {
    // Gains, thesis (4.49).
    S kr = S(600);
    S kz = S(600);
    S mu = S(700);
    S delta1 = S(0.1);
    S eps = S(0.001);   ///< smooth norms (4.22)
    S eps1 = S(0.01);   ///< robust term of u_bar1 (4.21)
    S eps2 = S(0.01);   ///< robust term of u2 (4.30)
    // Model: M is known (thesis), J only enters V (4.34) here.
    S m[3] = {S(215), S(265), S(265)};  ///< kg (4.46)
    S j[3] = {S(40), S(80), S(80)};     ///< kg m^2 (4.46), for V only
    // Constant best guesses, 50 % of (4.46) (thesis (4.48)).
    S th1_hat[6] = {S(35), S(50), S(50), S(100), S(100), S(25)};  ///< h1..h6 / 2
    S th2_hat[9] = {S(15), S(25), S(25), S(50), S(25), S(50),     ///< g1..g6 / 2
                    S(20), S(40), S(40)};                         ///< J1..J3 / 2
    // Bounding functions (see header comment).
    S rho1_c[3] = {S(1), S(100), S(100)};
    S rho2_c[4] = {S(1), S(25), S(90), S(40)};
    // Sampled-data caps on the small-signal gain of the robust terms (see header): the
    // boundary-layer gain rho^2/eps of (4.21)/(4.30) is limited so that the sampled loops
    // stay monotone, (kr + g1) dt <= 0.8 and (kz + g2) dt / J_min <= 0.5. Defaults for the
    // chosen 1 kHz loop; scale with the rate (g1_max = 0.8/dt - kr, g2_max = 0.5 J_min/dt - kz).
    S g1_max = S(200);
    S g2_max = S(19400);
    // Actuator limits (the plant's, docs/uuv.md).
    S u1_max = S(2000);                          ///< N
    S u2_max[3] = {S(2.0e5), S(2.0e5), S(2.0e5)};  ///< N m
  };

  struct Input {
    Vec3<S> p = Vec3<S>::Zero();   ///< inertial position, m
    Vec3<S> v = Vec3<S>::Zero();   ///< body linear velocity, m/s
    Vec3<S> w = Vec3<S>::Zero();   ///< body angular velocity, rad/s
    Quat<S> q;                     ///< attitude (renormalised inside)
    Reference<S> ref;
  };

  struct Output {
    bool ok = false;
    S u1 = S(0);                   ///< applied thrust, N (after saturation)
    Vec3<S> u2 = Vec3<S>::Zero();  ///< applied torques, N m (after saturation)
    S u1_raw = S(0);               ///< before saturation
    Vec3<S> u2_raw = Vec3<S>::Zero();
    bool sat_u1 = false;
    bool sat_u2 = false;
    Vec3<S> ep = Vec3<S>::Zero();
    Vec3<S> ev = Vec3<S>::Zero();
    Vec3<S> r = Vec3<S>::Zero();
    Vec3<S> z = Vec3<S>::Zero();
    Vec3<S> ubar1 = Vec3<S>::Zero();
    Vec3<S> ubar1_dot = Vec3<S>::Zero();
    S rho1 = S(0);
    S rho2 = S(0);
    S V = S(0);                    ///< Lyapunov function (4.34)
  };

  struct State {
    std::uint32_t steps = 0;
    std::uint32_t rejected = 0;  ///< inputs refused (non-finite)
  };

  /// The u_bar1 chain of (4.7)-(4.21) on any scalar T (S for values, Dual<S,N> for rates).
  template <typename T>
  struct Terms {
    Vec3<T> ep, ev, r, ubar1;
  };

  template <typename T>
  static Terms<T> ubar1_terms(const Params& P, const Quat<T>& q, const Vec3<T>& p, const Vec3<T>& v,
                              const Vec3<T>& pd, const Vec3<T>& pd1, const Vec3<T>& pd2) {
    const Mat3<T> rt = rotation_transpose(q);
    Terms<T> o;
    o.ep = rt * (p - pd);
    const Vec3<T> rpd1 = rt * pd1;
    const Vec3<T> rpd2 = rt * pd2;
    const T mu = T(P.mu);
    Vec3<T> bracket;
    for (int i = 0; i < 3; ++i) {
      const T mi = T(P.m[i]);
      o.ev(i) = mi * v(i) - rpd1(i);
    }
    o.r = o.ev + mu * o.ep;
    o.r(0) += T(P.delta1);
    const T eps = T(P.eps);
    const T seps = fw::sqrt(eps);
    const T vs = fw::sqrt(v.squaredNorm() + eps);
    const T vm = vs - seps;
    const T rm = fw::sqrt(o.r.squaredNorm() + eps) - seps;
    const T rho_s = rho1(P, vs);
    const T rho_m = rho1(P, vm);
    T robust_gain = rho_s * rho_s / (rho_m * rm + T(P.eps1));
    if (robust_gain > T(P.g1_max)) robust_gain = T(P.g1_max);
    const T kr = T(P.kr);
    for (int i = 0; i < 3; ++i) {
      const T minv = T(S(1) / P.m[i]);
      const T yth = -(T(P.th1_hat[2 * i]) + T(P.th1_hat[2 * i + 1]) * fw::abs(v(i))) * v(i);  // Y1 th1_hat
      bracket(i) = -mu * minv * o.ev(i) + rpd2(i) - mu * (minv - T(1)) * rpd1(i) - minv * o.ep(i) - yth -
                   kr * o.r(i) - robust_gain * o.r(i);
    }
    const T inv_d1 = T(S(1) / P.delta1);
    o.ubar1(0) = bracket(0);          // Bd^-1 = [1 0 0; 0 0 -1/d1; 0 1/d1 0]
    o.ubar1(1) = -bracket(2) * inv_d1;
    o.ubar1(2) = bracket(1) * inv_d1;
    return o;
  }

  template <typename T>
  static T rho1(const Params& P, const T& s) {
    return T(P.rho1_c[0]) + T(P.rho1_c[1]) * s + T(P.rho1_c[2]) * s * s;
  }

  using D = Dual<S, 2>;

  /// u_bar1 and its time derivative along the trajectory, with v_dot = v_dot_drift +
  /// M^-1 B1 u1 (v_dot_drift: everything but the thrust). Returns the terms (values) and
  /// writes the derivative of u_bar1 for the given applied u1 via `rate_for_u1`.
  struct RateTerms {
    Terms<S> t;
    Vec3<S> rate0;   ///< d/dt u_bar1 with u1 = 0
    Vec3<S> rate_u;  ///< d/du1 of d/dt u_bar1 (u_bar1_dot = rate0 + rate_u u1)
  };

  static RateTerms ubar1_with_rate(const Params& P, const Quat<S>& q, const Vec3<S>& p, const Vec3<S>& v,
                                   const Vec3<S>& w, const Vec3<S>& v_dot_drift, const Reference<S>& ref) {
    const Quat<S> qd = quat_rate(q, w);
    const Vec3<S> pdot = rotation(q) * v;
    Quat<D> qq;
    qq.w = D::variable(q.w, qd.w, 0);
    Vec3<D> pp, vv, r0, r1, r2;
    for (int i = 0; i < 3; ++i) {
      qq.v(i) = D::variable(q.v(i), qd.v(i), 0);
      pp(i) = D::variable(p(i), pdot(i), 0);
      vv(i) = D::variable(v(i), v_dot_drift(i), 0);
      r0(i) = D::variable(ref.pd(i), ref.pd1(i), 0);
      r1(i) = D::variable(ref.pd1(i), ref.pd2(i), 0);
      r2(i) = D::variable(ref.pd2(i), ref.pd3(i), 0);
    }
    vv(0).d[1] = S(1) / P.m[0];  // direction 1: d v_dot / d u1 = M^-1 B1
    const Terms<D> td = ubar1_terms<D>(P, qq, pp, vv, r0, r1, r2);
    RateTerms o;
    for (int i = 0; i < 3; ++i) {
      o.t.ep(i) = td.ep(i).a;
      o.t.ev(i) = td.ev(i).a;
      o.t.r(i) = td.r(i).a;
      o.t.ubar1(i) = td.ubar1(i).a;
      o.rate0(i) = td.ubar1(i).d[0];
      o.rate_u(i) = td.ubar1(i).d[1];
    }
    return o;
  }

  /// Model drift of v_dot (everything but the thrust): M^-1 (-S(w) M v + Y1 th1_hat).
  static Vec3<S> v_dot_drift_model(const Params& P, const Vec3<S>& v, const Vec3<S>& w) {
    Vec3<S> mv;
    for (int i = 0; i < 3; ++i) mv(i) = P.m[i] * v(i);
    const Vec3<S> cor = -(fw::skew(w) * mv);
    Vec3<S> out;
    for (int i = 0; i < 3; ++i) {
      const S yth = -(P.th1_hat[2 * i] + P.th1_hat[2 * i + 1] * fw::abs(v(i))) * v(i);
      out(i) = (cor(i) + yth) / P.m[i];
    }
    return out;
  }

  RobustTracking() = default;
  explicit RobustTracking(const Params& p) : p_(p) {}

  const Params& params() const { return p_; }
  Params& params() { return p_; }
  const State& state() const { return st_; }
  void reset() { st_ = State{}; }

  /// One control step (pure: a function of the state and the input; dt is not needed by
  /// this static law and kept for the common controller signature).
  Output step(const Input& in, S dt) {
    (void)dt;
    Output o;  // ok = false, zero commands: the safe output
    if (!input_finite(in)) {
      ++st_.rejected;
      return o;
    }
    Quat<S> q = in.q;
    if (!q.normalize()) {
      ++st_.rejected;
      return o;
    }
    const Params& P = p_;
    const Vec3<S> drift = v_dot_drift_model(P, in.v, in.w);
    const RateTerms rt = ubar1_with_rate(P, q, in.p, in.v, in.w, drift, in.ref);
    o.ep = rt.t.ep;
    o.ev = rt.t.ev;
    o.r = rt.t.r;
    o.ubar1 = rt.t.ubar1;
    o.u1_raw = rt.t.ubar1(0);
    o.u1 = fw::saturate(o.u1_raw, -P.u1_max, P.u1_max);
    o.sat_u1 = !(o.u1 == o.u1_raw);
    o.ubar1_dot = rt.rate0 + rt.rate_u * o.u1;

    const S eps = P.eps;
    const S seps = fw::sqrt(eps);
    const S vs = fw::sqrt(in.v.squaredNorm() + eps);
    o.rho1 = rho1(P, vs);

    // z = w - Bz u_bar1 (4.20), z1 = w1.
    o.z = in.w;
    o.z(1) -= o.ubar1(1);
    o.z(2) -= o.ubar1(2);
    // Y2 th2_hat = g_hat(w) - S(w) J_hat w - J_hat Bz u_bar1_dot (4.27).
    Vec3<S> jw, y2th;
    for (int i = 0; i < 3; ++i) jw(i) = P.th2_hat[6 + i] * in.w(i);
    const Vec3<S> wjw = fw::skew(in.w) * jw;
    for (int i = 0; i < 3; ++i) {
      const S gi = -(P.th2_hat[2 * i] + P.th2_hat[2 * i + 1] * fw::abs(in.w(i))) * in.w(i);
      const S jud = i == 0 ? S(0) : P.th2_hat[6 + i] * o.ubar1_dot(i);
      y2th(i) = gi - wjw(i) - jud;
    }
    Vec3<S> mv;
    for (int i = 0; i < 3; ++i) mv(i) = P.m[i] * in.v(i);
    const Vec3<S> svmv = fw::skew(in.v) * mv;
    // Bz' Bd' r = [0, -d1 r3, d1 r2].
    Vec3<S> cross_r;
    cross_r << S(0), -P.delta1 * o.r(2), P.delta1 * o.r(1);
    const S ws = fw::sqrt(in.w.squaredNorm() + eps);
    const S wm = ws - seps;
    const S ud = fw::sqrt(fw::square(o.ubar1_dot(1)) + fw::square(o.ubar1_dot(2)));
    const S rho2_s = rho2(P, ws, ud);
    const S rho2_m = rho2(P, wm, ud);
    o.rho2 = rho2_s;
    const S zm = fw::sqrt(o.z.squaredNorm() + eps) - seps;
    S g2 = rho2_s * rho2_s / (rho2_m * zm + P.eps2);
    if (g2 > P.g2_max) g2 = P.g2_max;
    o.u2_raw = svmv - y2th - P.kz * o.z - cross_r - g2 * o.z;
    o.u2 = o.u2_raw;
    for (int i = 0; i < 3; ++i) o.u2(i) = fw::saturate(o.u2_raw(i), -P.u2_max[i], P.u2_max[i]);
    o.sat_u2 = !(o.u2 == o.u2_raw);

    S jz = S(0);
    for (int i = 0; i < 3; ++i) jz += P.j[i] * o.z(i) * o.z(i);
    o.V = S(0.5) * (o.r.squaredNorm() + jz + o.ep.squaredNorm());

    if (!(fw::isfinite(o.u1_raw) && all_finite(o.u2_raw) && all_finite(o.ubar1_dot) && fw::isfinite(o.V))) {
      ++st_.rejected;
      return Output{};
    }
    o.ok = true;
    ++st_.steps;
    return o;
  }

  static S rho2(const Params& P, S ws, S ud) {
    return P.rho2_c[0] + P.rho2_c[1] * ws + P.rho2_c[2] * ws * ws + P.rho2_c[3] * ud;
  }

  static bool input_finite(const Input& in) {
    return all_finite(in.p) && all_finite(in.v) && all_finite(in.w) && fw::isfinite(in.q.w) && all_finite(in.q.v) &&
           all_finite(in.ref.pd) && all_finite(in.ref.pd1) && all_finite(in.ref.pd2) && all_finite(in.ref.pd3);
  }

 private:
  Params p_{};
  State st_{};
};

}  // namespace fw::uuv
