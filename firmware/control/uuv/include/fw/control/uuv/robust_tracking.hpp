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
//  * The control period is Params::dt, set at construction: the prefilters integrate over
//    it, the static law does not need it.
//  * A refused step returns the safe output (thrust/torques zero) with a fw::StepStatus that
//    says why: kBadPeriod (Params::dt not > 0 or not finite), kBadInput (a non-finite input),
//    kBadAttitude (q not normalisable), kNonFinite (a non-finite result); the state
//    (prefilters, step count) is left as it was.
#pragma once

#include <cstdint>
#include <type_traits>

#include "fw/control/uuv/dual.hpp"  // first: fw::sqrt etc. for Dual must precede the templates
#include "fw/control/uuv/trajectory.hpp"
#include "fw/core/core_instances.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/fixed_formats.hpp"  // fw::Fixed (declaration): the scaled formulation dispatch
#include "fw/core/quaternion.hpp"
#include "fw/core/saturation.hpp"
#include "fw/core/step_status.hpp"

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
    /// Bound on |J| for the u_bar1_dot mismatch term of rho2 (see header); 0 = term off.
    S rho2_ud = S(0);
    /// Low-pass time constants on the measured v and w, s; 0 = no filter (thesis).
    S tau_v = S(0);
    S tau_w = S(0);
    /// Complementary position filter, s (0 = off): the measured p corrects, with time constant
    /// tau_p, a position propagated with R(q) v_f dt (the filtered velocity): p noise and
    /// position-fix steps reach the law low-passed, the motion without lag.
    S tau_p = S(0);
    // Sampled-data caps on the small-signal gain of the robust terms (see header): the
    // boundary-layer gain rho^2/eps of (4.21)/(4.30) is limited so that the sampled loops
    // stay monotone, (kr + g1) dt <= 0.8 and (kz + g2) dt / J_min <= 0.5. Defaults for the
    // chosen 1 kHz loop; scale with the rate (g1_max = 0.8/dt - kr, g2_max = 0.5 J_min/dt - kz).
    S g1_max = S(200);
    S g2_max = S(19400);
    S dt = S(1e-3);  ///< control period [s]: the prefilters integrate over it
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
    StepStatus status = StepStatus::kBadInput;  ///< kOk: the commands are valid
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
    S g2 = S(0);                   ///< robust gain of the z-loop (4.30) after its cap, N m s
    S V = S(0);                    ///< Lyapunov function (4.34)
  };

  struct State {
    std::uint32_t steps = 0;     ///< steps that returned kOk
    bool filt_init = false;      ///< the prefilters (tau_v, tau_w, tau_p) hold a value
    S vf[3] = {S(0), S(0), S(0)};  ///< kFilt v_f (plain arrays: State stays trivially copyable)
    S wf[3] = {S(0), S(0), S(0)};  ///< kFilt w_f
    S pf[3] = {S(0), S(0), S(0)};  ///< kFilt p_f
  };

  /// The u_bar1 chain of (4.7)-(4.21) on any scalar T (S for values, Dual<S,N> for rates).
  template <typename T>
  struct Terms {
    Vec3<T> ep, ev, r, ubar1;
  };

  /// R(q)' = (q0^2 - |qv|^2) I + 2 qv qv' - 2 q0 S(qv) (fw::rotation_transpose) entry by
  /// entry: the same products and sums per entry as the Eigen expression, without its
  /// products by the zeros and ones of I and S(qv) (which on a Dual are full Dual products).
  template <typename T>
  static Mat3<T> rt_entrywise(const Quat<T>& q) {
    const T s = q.w * q.w - q.v.squaredNorm();
    const T tw = S(2) * q.w;
    T tv[3];
    for (int i = 0; i < 3; ++i) tv[i] = S(2) * q.v(i);
    // S(qv) = [0 -v2 v1; v2 0 -v0; -v1 v0 0]
    const T sk01 = -q.v(2), sk02 = q.v(1), sk10 = q.v(2), sk12 = -q.v(0), sk20 = -q.v(1), sk21 = q.v(0);
    Mat3<T> m;
    for (int i = 0; i < 3; ++i) m(i, i) = s + tv[i] * q.v(i);
    m(0, 1) = tv[0] * q.v(1) - tw * sk01;
    m(0, 2) = tv[0] * q.v(2) - tw * sk02;
    m(1, 0) = tv[1] * q.v(0) - tw * sk10;
    m(1, 2) = tv[1] * q.v(2) - tw * sk12;
    m(2, 0) = tv[2] * q.v(0) - tw * sk20;
    m(2, 1) = tv[2] * q.v(1) - tw * sk21;
    return m;
  }

  /// m x with Eigen's summation order for a fixed-size 3x3 product (a0 + (a1 + a2)).
  template <typename T>
  static Vec3<T> mat_vec(const Mat3<T>& m, const Vec3<T>& x) {
    Vec3<T> r;
    for (int i = 0; i < 3; ++i) r(i) = m(i, 0) * x(0) + (m(i, 1) * x(1) + m(i, 2) * x(2));
    return r;
  }

  // Constants enter as S (not T(c)): on a Dual, c * x is then three products instead of a
  // full Dual product with a zero derivative part (dual.hpp, mixed operations).
  template <typename T>
  static Terms<T> ubar1_terms(const Params& P, const Quat<T>& q, const Vec3<T>& p, const Vec3<T>& v,
                              const Vec3<T>& pd, const Vec3<T>& pd1, const Vec3<T>& pd2) {
    const Mat3<T> rt = rt_entrywise(q);
    Terms<T> o;
    Vec3<T> dp;
    for (int i = 0; i < 3; ++i) dp(i) = p(i) - pd(i);
    o.ep = mat_vec(rt, dp);
    const Vec3<T> rpd1 = mat_vec(rt, pd1);
    const Vec3<T> rpd2 = mat_vec(rt, pd2);
    const S mu = P.mu;
    Vec3<T> bracket;
    for (int i = 0; i < 3; ++i) o.ev(i) = P.m[i] * v(i) - rpd1(i);
    for (int i = 0; i < 3; ++i) o.r(i) = o.ev(i) + mu * o.ep(i);
    o.r(0) = o.r(0) + P.delta1;
    const S eps = P.eps;
    const S seps = fw::sqrt(eps);
    const T vs = fw::sqrt(v.squaredNorm() + eps);
    const T vm = vs - seps;
    const T rm = fw::sqrt(o.r.squaredNorm() + eps) - seps;
    const T rho_s = rho1(P, vs);
    const T rho_m = rho1(P, vm);
    T robust_gain = rho_s * rho_s / (rho_m * rm + P.eps1);
    if (robust_gain > T(P.g1_max)) robust_gain = T(P.g1_max);
    const S kr = P.kr;
    for (int i = 0; i < 3; ++i) {
      const S minv = S(1) / P.m[i];
      const T yth = -(P.th1_hat[2 * i] + P.th1_hat[2 * i + 1] * fw::abs(v(i))) * v(i);  // Y1 th1_hat
      bracket(i) = (-mu * minv) * o.ev(i) + rpd2(i) - (mu * (minv - S(1))) * rpd1(i) - minv * o.ep(i) - yth -
                   kr * o.r(i) - robust_gain * o.r(i);
    }
    const S inv_d1 = S(1) / P.delta1;
    o.ubar1(0) = bracket(0);          // Bd^-1 = [1 0 0; 0 0 -1/d1; 0 1/d1 0]
    o.ubar1(1) = -bracket(2) * inv_d1;
    o.ubar1(2) = bracket(1) * inv_d1;
    return o;
  }

  template <typename T>
  static T rho1(const Params& P, const T& s) {
    return P.rho1_c[0] + P.rho1_c[1] * s + (P.rho1_c[2] * s) * s;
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

  RobustTracking() : RobustTracking(Params{}) {}
  explicit RobustTracking(const Params& p) : p_(p), period_ok_(p.dt > S(0) && fw::isfinite(p.dt)) {
    for (int i = 0; i < 3; ++i) {
      m_ratio_[i][0] = p.m[(i + 1) % 3] / p.m[i];
      m_ratio_[i][1] = p.m[(i + 2) % 3] / p.m[i];
    }
  }

  const Params& params() const { return p_; }
  const State& state() const { return st_; }
  void set_state(const State& s) { st_ = s; }
  void reset() { st_ = State{}; }

  /// The zero-command output of a refused step.
  static Output refused(StepStatus why) {
    Output o;
    o.status = why;
    return o;
  }
  /// Any of the v, w, p prefilters is configured (tau > 0).
  bool prefilters_on() const { return p_.tau_v > S(0) || p_.tau_w > S(0) || p_.tau_p > S(0); }
  /// The law this scalar runs on physical inputs: the scaled formulation for fixed point,
  /// the reference one for double, float and the flop-counting scalar.
  Output step_law(const Input& in);

  /// One control period of Params::dt. The static law does not need dt; the prefilters
  /// (tau_v, tau_w, tau_p > 0) integrate over it. A Params::dt that is not > 0 or not finite
  /// is refused (kBadPeriod), as by the other cores. A refused step leaves the prefilter
  /// state as it was.
  Output step(const Input& in);

  /// Over dt = Params::dt: first-order low-pass of v and w (time constants tau_v, tau_w; backward Euler,
  /// x_f += dt / (tau + dt) (x - x_f)) and the complementary position filter (tau_p:
  /// p_f = p_pred + dt / (tau_p + dt) (p - p_pred), p_pred = p_f + R(q) v_f dt), started on
  /// the first sample; replaces in.p, in.v, in.w. A filter with tau = 0 passes its input.
  /// The states are kept as kFilt times the physical values (a power of two: exact in double
  /// and float) so that in fixed point the small increments dt/tau (x - x_f) and R v_f dt
  /// (a few LSB of Q18.13 per period) are resolved and the filters neither stick nor drift.
  static constexpr double kFilt = 4096.0;
  void prefilter(Input& in) { prefilter_core(in.p, in.v, in.w, in.q, S(1), S(kFilt), S(1.0 / kFilt)); }

  /// The prefilters on p and v given in units of c times the physical values (c = 1 for
  /// Input, kSig for ScaledInput; w is physical in both): the states stay kFilt times the
  /// physical values, the inputs are multiplied by kin = kFilt/c and the results by
  /// ikin = c/kFilt. q may be unnormalised: R(q) v_f is divided by qn2 = |q|^2 when qn2 != 1.
  void prefilter_core(Vec3<S>& p_in, Vec3<S>& v_in, Vec3<S>& w_in, const Quat<S>& q, S qn2, S kin, S ikin);

  /// The u_bar1_dot mismatch part of rho2 (header) in units of 1/k N m (k = 1: physical;
  /// the scaled path passes 1/kRho so that no intermediate exceeds the fixed-point range).
  static S rho2_ud_term(const Params& P, S v_norm, S rho1_v, S k) {
    if (!(P.rho2_ud > S(0))) return S(0);
    S mmin = P.m[0];
    for (int i = 1; i < 3; ++i) mmin = P.m[i] < mmin ? P.m[i] : mmin;
    // The robust gain of (4.21) is at most min(g1_max, rho1^2 / eps1).
    S g1 = (rho1_v / P.eps1) * rho1_v;
    if (g1 > P.g1_max) g1 = P.g1_max;
    const S fac = P.kr + g1 + (P.mu + P.rho1_c[1] + S(2) * P.rho1_c[2] * v_norm) / mmin;
    return ((P.rho2_ud * k) * fac) * (rho1_v / P.delta1);
  }

  /// Entry check shared by both formulations: finite inputs (else kBadInput), then a
  /// normalisable attitude q (normalised in place; else kBadAttitude). On a refusal the
  /// caller returns the safe output with this status.
  static StepStatus accept(const Input& in, Quat<S>& q) {
    if (!input_finite(in)) return StepStatus::kBadInput;
    if (!q.normalize()) return StepStatus::kBadAttitude;
    return StepStatus::kOk;
  }


  /// The law as written in the thesis's physical units (the reference formulation; THE
  /// implementation for double and float).
  Output step_reference(const Input& in);


  // ---- Scaled formulation (fixed point; docs/fixed/uuv.md) ---------------------
  // The same law (4.7)-(4.34), evaluated in internal units chosen so that every
  // intermediate of the thesis run stays well inside an int32 Q format with ~13 fraction
  // bits and keeps the resolution the commands need. All scale factors are powers of two
  // (exact in double, float and fixed point); the re-expressed gains are formed once per
  // step from Params (so any rate / gain cap the scenario passes is honoured).
  //   kinematic chain (Dual): x_hat = kSig * x for p, p_d, v, p_d', p_d'', ep, ev, r
  //     (value and time-derivative parts alike); u_bar1 and its parts physical;
  //   u_bar1_dot = rate0 + rate_u u1 formed in kUd rad/s^2 (rate_u u1 reaches 4e5 N/s in the
  //     thrust component at |u1| = 500 N);
  //   rho2 in units of kRho N m; g2 evaluated as rho2_s kappa / (zm + eta) with kappa =
  //     rho2_s / rho2_m, eta = eps2 / rho2_m, in units of 1 / kZ rad/s;
  //   torques (u2, its terms, V) in kTau N m; |Bz u_bar1_dot| in units of kUd rad/s^2.
  // tests/unit/uuv/scaled_law_test.cpp proves it equal in double to step_reference().
  struct Scale {
    static constexpr double kSig = 32.0;
    static constexpr double kQ = 8.0;  ///< attitude quaternion inside the chain
    static constexpr double kRho = 256.0;
    static constexpr double kZ = 256.0;
    static constexpr double kTau = 1024.0;
    static constexpr double kUd = 64.0;
    static constexpr double kUbar = 8.0;  ///< the 1/(delta1 kSig) factor is kUbar/(delta1 kSig) * (1/kUbar)
  };
  // Coarse units for a large error r (the approach from an offset start: |r| ~ 400, commanded
  // rates u_bar1 ~ 2e6 rad/s, u_bar1_dot ~ 7e7 rad/s^2, torque demands ~ 1e9 N m, beyond
  // Q18.13 in the units above). step_scaled() uses them for a step whose evaluation in Scale's
  // units saturated; everything else as in Scale:
  //   time-derivative seeds divided by kT (the Dual's derivative parts are d/dt / kT);
  //   the rows and u_bar1 in kC units (thrust kC N, rates kC rad/s), u_bar1_dot in kC kT rad/s^2;
  //   z in kC rad/s; u2 and its terms in kTau kC N m; rho2 in kTau kC N m (so that
  //   rho2 kappa / (|z|_m + eta) is g2 / kTau directly); |r|_m from r / kRm.
  // Resolution there: u2 8 N m, z 8e-3 rad/s, u_bar1_dot 0.5 rad/s^2 (J times it: 40 N m);
  // range: u_bar1 to 1.6e7 rad/s, u_bar1_dot to 1e9 rad/s^2.
  struct Coarse {
    static constexpr double kC = 64.0;
    static constexpr double kT = 64.0;
    static constexpr double kRm = 256.0;
  };
  // The scaled formulation is for fixed point only; every other scalar (double, float, and
  // wrappers of them such as fw::Counted<double>, which counts the float path's operations)
  // runs step_reference().
  template <typename X>
  struct IsFixed : std::false_type {};
  template <int F>
  struct IsFixed<Fixed<F>> : std::true_type {};
  static constexpr bool kScaledByDefault = IsFixed<S>::value;

  /// The u_bar1 chain in scaled units: ep, ev, r are kSig times the physical values,
  /// ubar1 physical (N, rad/s).
  ///
  /// kCoarse (Coarse): the rows and u_bar1 in units of Coarse::kC (thrust kC N, rates kC rad/s),
  /// and |r|_m and the robust gain's denominator formed from r / Coarse::kRm; the caller seeds
  /// the time derivatives divided by Coarse::kT.
  ///
  /// TK, the type of q, p_h and the reference, may carry fewer directions than T (the type of
  /// v_h and of the results): the rotation chain (R', ep, R' p_d', R' p_d'') depends on none of
  /// the directions only v is seeded in (d/du1), so it is evaluated on TK and widened where it
  /// meets v. In fixed point the results are the same words as with TK = T (the skipped parts
  /// are exact zeros there), in double the same values (tests/unit/uuv/scaled_law_test.cpp).
  template <typename T, bool kCoarse = false, typename TK = T>
  static Terms<T> ubar1_terms_scaled(const Params& P, const Quat<TK>& q, const Vec3<TK>& p_h, const Vec3<T>& v_h,
                                     const Vec3<TK>& pd_h, const Vec3<TK>& pd1_h, const Vec3<TK>& pd2_h) {
    const S sig = S(Scale::kSig);
    const S isig = S(1.0 / Scale::kSig);
    // q_h = kQ q: rotation_transpose(q_h) = |q_h|^2 R' exactly (the form is quadratic), and
    // dividing the products by n2 = |q_h|^2 removes both kQ^2 and the norm error of q
    // (d n2/dt = 2 q.q_dot = 0 along (4.1)). In fixed point R' then carries ~6 more bits.
    const S n2 = value_of(q.w) * value_of(q.w) + value_of(q.v(0)) * value_of(q.v(0)) +
                 value_of(q.v(1)) * value_of(q.v(1)) + value_of(q.v(2)) * value_of(q.v(2));
    // Constants enter as S (mixed Dual-scalar operations, as in ubar1_terms): in fixed point
    // c * x equals Dual(c) * x exactly (x.a * 0 = 0), without its products.
    const Mat3<TK> rt = rt_entrywise(q);
    Terms<T> o;
    Vec3<TK> dp;
    for (int i = 0; i < 3; ++i) dp(i) = p_h(i) - pd_h(i);
    const Vec3<TK> ep = div_by(mat_vec(rt, dp), n2);
    const Vec3<TK> rpd1 = div_by(mat_vec(rt, pd1_h), n2);
    const Vec3<TK> rpd2 = div_by(mat_vec(rt, pd2_h), n2);
    for (int i = 0; i < 3; ++i) o.ep(i) = lift<T>(ep(i));
    for (int i = 0; i < 3; ++i) o.ev(i) = P.m[i] * v_h(i) - lift<T>(rpd1(i));
    for (int i = 0; i < 3; ++i) o.r(i) = o.ev(i) + lift<T>(P.mu * ep(i));
    o.r(0) = o.r(0) + sig * P.delta1;
    const S eps_h = sig * sig * P.eps;  // eps in kSig^2 units
    const S seps = fw::sqrt(eps_h);
    const T vs = fw::sqrt(v_h.squaredNorm() + eps_h);  // kSig |v|_s
    const T vm = vs - seps;
    // kSig |r|_m; coarse: kSig |r|_m / kRm, with r / kRm squared (|r_hat|^2 of the approach,
    // 2e8, exceeds Q18.13) where |r_hat| > 128, else kRm = 1.
    T rm;
    S irm = S(1);
    if constexpr (kCoarse) {
      S rmax = S(0);
      for (int i = 0; i < 3; ++i) rmax = fw::abs(value_of(o.r(i))) > rmax ? fw::abs(value_of(o.r(i))) : rmax;
      if (rmax > S(128)) irm = S(1.0 / Coarse::kRm);
      rm = fw::sqrt((o.r * irm).squaredNorm() + eps_h * irm * irm) - seps * irm;
    } else {
      rm = fw::sqrt(o.r.squaredNorm() + eps_h) - seps;
    }
    // rho1(s) = c0 + c1 s + c2 s^2 with s = s_hat / kSig.
    const S c1 = P.rho1_c[1] * isig;
    const S c2 = P.rho1_c[2] * isig * isig;
    const T rho_s = P.rho1_c[0] + c1 * vs + (c2 * vs) * vs;
    const T rho_m = P.rho1_c[0] + c1 * vm + (c2 * vm) * vm;
    // rho_s^2 / (rho_m |r|_m + eps1) = kSig rho_s^2 / (rho_m rm_hat + kSig eps1), capped at
    // g1_max; the cap is decided before the division (the uncapped quotient's time
    // derivative, e.g. 40 000 1/s changing at 1e3 per step, would not fit, and is unused).
    // Coarse: den / kRm, and kSig / kRm in place of kSig (the same quotient).
    const S sig_g = kCoarse ? sig * irm : sig;
    const T den = rho_m * rm + sig_g * P.eps1;
    const S rho_sv = value_of(rho_s);
    // Coarse: both sides of the cap test / 256 (kSig rho^2 exceeds Q18.13 for rho > 90 N).
    const S cap_k = S(kCoarse ? 1.0 / 256.0 : 1.0);
    const bool capped = kCoarse ? (sig_g * cap_k) * rho_sv * rho_sv > (P.g1_max * cap_k) * value_of(den)
                                : sig_g * rho_sv * rho_sv > P.g1_max * value_of(den);
    const T robust_gain = capped ? T(P.g1_max) : (sig_g * rho_s) * (rho_s / den);
    // The bracket of (4.21) row by row with a row factor f folded into every term before it
    // is multiplied by a gain: f = 1/kSig for the thrust row (its time-derivative part is the
    // thrust rate, 6.4e4 N/s at start-up), f = 1/kUbar for the rate rows. Then
    // Bd^-1: u1 = f0 b0 kSig = row 0; rates = -/+ (f b) * (kUbar / (delta1 kSig)).
    // Coarse: every f divided by kC, so u_bar1 comes out in kC units.
    constexpr double kc = kCoarse ? Coarse::kC : 1.0;
    Vec3<T> row;
    for (int i = 0; i < 3; ++i) {
      const S f = i == 0 ? S(1.0 / (Scale::kSig * kc)) : S(1.0 / (Scale::kUbar * kc));
      const S mu_m = P.mu / P.m[i];
      const S minv = S(1) / P.m[i];
      const T fv = v_h(i) * f;
      const T yth_f = -(P.th1_hat[2 * i] + (P.th1_hat[2 * i + 1] * isig) * fw::abs(v_h(i))) * fv;
      row(i) = (-mu_m) * (o.ev(i) * f) + lift<T>(rpd2(i) * f) - lift<T>((mu_m - P.mu) * (rpd1(i) * f)) -
               lift<T>(minv * (ep(i) * f)) - yth_f - (P.kr * f) * o.r(i) - (robust_gain * f) * o.r(i);
    }
    const S c_rate = S(Scale::kUbar) / (sig * P.delta1);
    o.ubar1(0) = row(0);
    o.ubar1(1) = -row(2) * c_rate;
    o.ubar1(2) = row(1) * c_rate;
    return o;
  }

  /// x / c for a constant c, per component (a Dual's parts divided as its value: no
  /// reciprocal is formed, so each result is rounded once in fixed point).
  static Vec3<S> div_by(const Vec3<S>& x, S c) {
    Vec3<S> r;
    for (int i = 0; i < 3; ++i) r(i) = x(i) / c;
    return r;
  }
  template <int N>
  static Vec3<Dual<S, N>> div_by(const Vec3<Dual<S, N>>& x, S c) {
    Vec3<Dual<S, N>> r;
    for (int i = 0; i < 3; ++i) {
      r(i).a = x(i).a / c;
      for (int j = 0; j < N; ++j) r(i).d[j] = x(i).d[j] / c;
    }
    return r;
  }

  /// A Dual of the rotation chain as the result type T (fw::widen: the added parts zero).
  template <typename T, int N>
  static T lift(const Dual<S, N>& x) {
    return widen<T::kDirections>(x);
  }

  /// |x|_m = sqrt(|x|^2 + eps) - sqrt(eps) in the rationalised form |x|^2 / (sqrt(|x|^2 + eps)
  /// + sqrt(eps)) for small |x| (no cancellation), scaled by `k` (a power of two).
  static S smooth_m_scaled(S x2, S eps, S seps, S k) {
    const S s = fw::sqrt(x2 + eps);
    if (x2 > S(1)) return k * (s - seps);
    return (k * x2) / (s + seps);
  }

  /// Inputs of the scaled formulation in its internal units (Scale). A fixed-point node forms
  /// them straight from the navigation integers (fw::app::UuvNode), so each signal keeps the
  /// resolution of its own unit: through the physical Input of one Q18.13 scalar, p and v are
  /// rounded to 1.2e-4 m, m/s before the kSig scaling, 32 times coarser than here, and one
  /// such LSB of p or v is ~500 or ~200 rad/s of commanded rate (docs/fixed/uuv.md).
  struct ScaledInput {
    Vec3<S> p_h = Vec3<S>::Zero();  ///< kSig p
    Vec3<S> v_h = Vec3<S>::Zero();  ///< kSig v
    Vec3<S> w = Vec3<S>::Zero();    ///< rad/s
    /// kQ q, not renormalised: the law divides every product of it by |q_h|^2. Refused
    /// (kBadAttitude) unless kQ/2 <= |q_h| <= 2 kQ (a navigation quaternion is unit).
    Quat<S> q_h = Quat<S>::from(S(Scale::kQ), S(0), S(0), S(0));
    Reference<S> ref_h;             ///< kSig p_d, p_d', p_d'', p_d'''
  };

  /// The physical Input in scaled units (q normalised by accept() first).
  static ScaledInput to_scaled(const Input& in, const Quat<S>& q) {
    const S sig = S(Scale::kSig);
    ScaledInput s;
    s.p_h = sig * in.p;
    s.v_h = sig * in.v;
    s.w = in.w;
    s.q_h.w = S(Scale::kQ) * q.w;
    s.q_h.v = S(Scale::kQ) * q.v;
    s.ref_h.pd = sig * in.ref.pd;
    s.ref_h.pd1 = sig * in.ref.pd1;
    s.ref_h.pd2 = sig * in.ref.pd2;
    s.ref_h.pd3 = sig * in.ref.pd3;
    return s;
  }

  static bool scaled_finite(const ScaledInput& in) {
    return all_finite(in.p_h) && all_finite(in.v_h) && all_finite(in.w) && fw::isfinite(in.q_h.w) &&
           all_finite(in.q_h.v) && all_finite(in.ref_h.pd) && all_finite(in.ref_h.pd1) && all_finite(in.ref_h.pd2) &&
           all_finite(in.ref_h.pd3);
  }

  /// One control period on inputs in the scaled units, with the contract of step(const Input&):
  /// kBadPeriod, kBadInput (non-finite), kBadAttitude (|q_h| outside [kQ/2, 2 kQ]), kNonFinite;
  /// a refused step leaves the state as it was.
  Output step(const ScaledInput& in);

  /// One step of the scaled formulation; inputs and outputs in the physical units of
  /// Input/Output (converted once at the boundary).
  Output step_scaled(const Input& in);

  /// The scaled formulation on scaled inputs (no prefilter: step() applies it): in Scale's
  /// units, and, in fixed point, again in Coarse's when that evaluation left the format (a
  /// fixed-point operation saturated: fw::fixed_saturation_count() moved), as in the approach
  /// from a large initial error, where u_bar1 and u_bar1_dot exceed Q18.13 in Scale's units.
  Output step_scaled(const ScaledInput& in);

  /// The law in Coarse's units on a physical Input, whatever the error (the proof runs both
  /// unit sets on every state); refusals as step_scaled(const Input&); the state is not touched.
  Output step_scaled_coarse(const Input& in) const;

  /// One evaluation of the scaled law in Scale's units (kCoarse false) or Coarse's; the
  /// state is not touched.
  template <bool kCoarse>
  Output step_scaled_units(const ScaledInput& in, S qn2) const {
    Output o;  // zero commands: the safe output
    const Quat<S>& qh = in.q_h;
    // Coarse (see Coarse): kc = kC, kt = kT; Scale's units: both 1.
    constexpr double kc = kCoarse ? Coarse::kC : 1.0;
    constexpr double kt = kCoarse ? Coarse::kT : 1.0;
    const S ikc = S(1.0 / kc);
    const S ikt = S(1.0 / kt);
    const Params& P = p_;
    const S sig = S(Scale::kSig);
    const S isig = S(1.0 / Scale::kSig);
    const S itau = S(1.0 / Scale::kTau);
    const Vec3<S>& v_h = in.v_h;
    // Physical v (rounded to the scalar's resolution) where its resolution does not reach the
    // commanded rates: S(v) M v of (4.30) and the rho2_ud bound.
    const Vec3<S> v = v_h * isig;

    // v_dot model drift M^-1 (-S(w) M v + Y1 th1_hat) in kSig units, from v_h: Coriolis row i
    // as w_j (m_k/m_i) v_h,k - w_k (m_j/m_i) v_h,j (no M v_h product: it exceeds Q18.13 at
    // |w| ~ 20 rad/s), and v_h itself (through a Q18.13 v, one LSB of v is 1e-3 m/s^2 of
    // drift at 7 rad/s, ~5e4 N m of torque through J u_bar1_dot).
    Vec3<S> vdot_h;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const int k = (i + 2) % 3;
      const S cor = -(in.w(j) * (m_ratio_[i][1] * v_h(k)) - in.w(k) * (m_ratio_[i][0] * v_h(j)));
      const S yth = -(P.th1_hat[2 * i] + (P.th1_hat[2 * i + 1] * isig) * fw::abs(v_h(i))) * v_h(i);
      vdot_h(i) = cor + yth / P.m[i];
    }
    // Seeds: direction 0 = d/dt, direction 1 = d/du1.
    // q_h = kQ q (see ubar1_terms_scaled); p_dot_h = kSig R v = R(q_h) (kSig v) / |q_h|^2.
    const Quat<S> qd = quat_rate(qh, in.w);
    const Vec3<S> pdot_h = div_by(Vec3<S>(rotation(qh) * v_h), qn2);
    // Derivative parts d/dt, in Coarse's units d/dt / kT (the time seeds and the d/du1 seed
    // alike); Scale's units multiply by nothing.
    auto per_kt = [&](S d) -> S {
      if constexpr (kCoarse) return d * ikt;
      return d;
    };
    // Only v is seeded in direction 1, so q, p and the reference carry d/dt alone (DT).
    using DT = Dual<S, 1>;
    Quat<DT> qq;
    Vec3<DT> pp, r0, r1, r2;
    Vec3<D> vv;
    qq.w = DT::variable(qh.w, per_kt(qd.w), 0);
    for (int i = 0; i < 3; ++i) {
      qq.v(i) = DT::variable(qh.v(i), per_kt(qd.v(i)), 0);
      pp(i) = DT::variable(in.p_h(i), per_kt(pdot_h(i)), 0);
      vv(i) = D::variable(v_h(i), per_kt(vdot_h(i)), 0);
      r0(i) = DT::variable(in.ref_h.pd(i), per_kt(in.ref_h.pd1(i)), 0);
      r1(i) = DT::variable(in.ref_h.pd1(i), per_kt(in.ref_h.pd2(i)), 0);
      r2(i) = DT::variable(in.ref_h.pd2(i), per_kt(in.ref_h.pd3(i)), 0);
    }
    vv(0).d[1] = per_kt(sig) / P.m[0];
    const Terms<D> td = ubar1_terms_scaled<D, kCoarse, DT>(P, qq, pp, vv, r0, r1, r2);

    Vec3<S> ep_h, r_h, ub, rate0, rate_u;
    for (int i = 0; i < 3; ++i) {
      ep_h(i) = td.ep(i).a;
      r_h(i) = td.r(i).a;
      ub(i) = td.ubar1(i).a;
      rate0(i) = td.ubar1(i).d[0];
      rate_u(i) = td.ubar1(i).d[1];
      o.ep(i) = ep_h(i) * isig;
      o.ev(i) = td.ev(i).a * isig;
      o.r(i) = r_h(i) * isig;
    }
    Vec3<S> ubd_k;  // kUd rad/s^2 (N/s for the thrust); coarse: kC kT
    if constexpr (kCoarse) {
      // ub in kC units: the thrust is limited in them (u1_max / kC), then made physical.
      o.ubar1 = report(ub, S(kc));
      o.u1_raw = report(ub(0), S(kc));
      const S u1_c = fw::saturate(ub(0), -(P.u1_max * ikc), P.u1_max * ikc);
      o.sat_u1 = !(u1_c == ub(0));
      o.u1 = u1_c * S(kc);
      ubd_k = rate0 + rate_u * o.u1;
    } else {
      o.ubar1 = ub;
      o.u1_raw = ub(0);
      o.u1 = fw::saturate(o.u1_raw, -P.u1_max, P.u1_max);
      o.sat_u1 = !(o.u1 == o.u1_raw);
      const S iud = S(1.0 / Scale::kUd);
      ubd_k = rate0 * iud + rate_u * (o.u1 * iud);
    }

    const S eps = P.eps;
    const S seps = fw::sqrt(eps);
    {
      const S eps_h = sig * sig * eps;
      const S vs_h = fw::sqrt(v_h.squaredNorm() + eps_h);
      const S c1 = P.rho1_c[1] * isig;
      const S c2 = P.rho1_c[2] * isig * isig;
      o.rho1 = P.rho1_c[0] + c1 * vs_h + c2 * vs_h * vs_h;
    }

    // z = w - Bz u_bar1 (4.20), physical rad/s (coarse: kC rad/s).
    Vec3<S> z = kCoarse ? Vec3<S>(in.w * ikc) : in.w;
    z(1) -= ub(1);
    z(2) -= ub(2);
    if constexpr (!std::is_floating_point_v<S>) {
      // Range guard (fixed point only): beyond 4096 rad/s of rate error (kz |z| > 12 u2_max)
      // every torque is on its limit; clamping keeps (kz + g2) z inside the format. Coarse:
      // at 65536 kC rad/s, beyond the approach's 2e6 rad/s.
      const S zlim = S(kCoarse ? 65536.0 : 4096.0);
      for (int i = 0; i < 3; ++i) z(i) = fw::saturate(z(i), -zlim, zlim);
    }
    // Y2 th2_hat in kTau N m (coarse: kTau kC).
    Vec3<S> jw, y2th;
    for (int i = 0; i < 3; ++i) jw(i) = (P.th2_hat[6 + i] * itau) * in.w(i);
    const Vec3<S> wjw = fw::skew(in.w) * jw;
    // J u_bar1_dot: kUd units in, kTau out; coarse: kC kT in, kTau kC out.
    const S c_jud = S(kCoarse ? kt : Scale::kUd);
    for (int i = 0; i < 3; ++i) {
      const S gi = -((P.th2_hat[2 * i] * itau) + (P.th2_hat[2 * i + 1] * itau) * fw::abs(in.w(i))) * in.w(i);
      const S jud = i == 0 ? S(0) : ((P.th2_hat[6 + i] * itau) * c_jud) * ubd_k(i);
      y2th(i) = kCoarse ? (gi - wjw(i)) * ikc - jud : gi - wjw(i) - jud;
    }
    Vec3<S> mv;
    for (int i = 0; i < 3; ++i) mv(i) = P.m[i] * v(i);
    Vec3<S> svmv = (fw::skew(v) * mv) * itau;
    // Bz' Bd' r = [0, -d1 r3, d1 r2], r = r_hat / kSig, in kTau N m (coarse: kTau kC).
    const S c_cr = P.delta1 * isig;
    Vec3<S> cross_r;
    cross_r << S(0), -((c_cr * r_h(2)) * itau), (c_cr * r_h(1)) * itau;
    if constexpr (kCoarse) {
      svmv = svmv * ikc;
      cross_r = cross_r * ikc;
    }
    // rho2, g2, u2 and V: Scale's units below (else), Coarse's first.
    S rho2_s, g2_t, v_t;  // g2_t = g2 / kTau
    Vec3<S> u2_t;
    if constexpr (kCoarse) {
      // rho2 in kTau kC N m: the w part in kRho N m as below, then / (kTau kC / kRho); the
      // u_bar1_dot part c3 |Bz u_bar1_dot| with u_bar1_dot in kC kT: (c3 kT / kTau) ud.
      const S irho = S(1.0 / Scale::kRho);
      const S c_rho = S(Scale::kRho / (Scale::kTau * kc));
      const S ws = fw::sqrt(in.w.squaredNorm() + eps);
      const S wm = ws - seps;
      // |Bz u_bar1_dot| as k |x / k|, k = 256 beyond 4096 units, 16 beyond 256 (squares in range).
      const S udmax = fw::abs(ubd_k(1)) > fw::abs(ubd_k(2)) ? fw::abs(ubd_k(1)) : fw::abs(ubd_k(2));
      const S uk = udmax > S(4096) ? S(256) : (udmax > S(256) ? S(16) : S(1));
      const S ud = uk * fw::sqrt(fw::square(ubd_k(1) / uk) + fw::square(ubd_k(2) / uk));
      const S a0 = P.rho2_c[0] * irho;
      const S a1 = P.rho2_c[1] * irho;
      const S a2 = P.rho2_c[2] * irho;
      const S a3 = (P.rho2_c[3] * itau) * S(kt);
      const S r2ud = rho2_ud_term(P, fw::sqrt(v.squaredNorm()), o.rho1, irho);
      rho2_s = (a0 + a1 * ws + a2 * ws * ws + r2ud) * c_rho + a3 * ud;
      S rho2_m = (a0 + a1 * wm + a2 * wm * wm + r2ud) * c_rho + a3 * ud;
      // rho2_m >= c0 > 0 in exact arithmetic; below one LSB of these units it is one LSB.
      if (!(rho2_m > S(0))) rho2_m = Eigen::NumTraits<S>::epsilon();
      // g2 = rho2_s kappa / (|z|_m + eta) (as below) with z, |z|_m, eta in kC rad/s and rho2 in
      // kTau kC N m: the quotient is g2 / kTau. eta = eps2 / rho2_m.
      const S kappa = rho2_s / rho2_m;
      const S lhs = rho2_s * kappa;
      const S zmax = z.cwiseAbs().maxCoeff();
      const S zk = zmax > S(1024) ? S(256) : (zmax > S(64) ? S(16) : S(1));  // |z / zk|^2 in range
      const S zm = zk * fw::sqrt((z / zk).squaredNorm() + (eps * ikc * ikc) / (zk * zk)) - seps * ikc;
      const S eta = (((P.eps2 * ikc) / rho2_m) * itau) * ikc;
      const S den = zm + eta;
      const S cap = P.g2_max * itau;
      if (!(den > S(0))) {
        g2_t = cap;
      } else {
        const S q2 = lhs / den;
        g2_t = q2 >= cap ? cap : q2;
      }
      u2_t = svmv - y2th - (P.kz * itau + g2_t) * z - cross_r;
      // V's 1/2 z'Jz in 2^16 kTau kC^2 units (1e14 in the approach: reported clipped).
      S jz = S(0);
      for (int i = 0; i < 3; ++i) jz += ((P.j[i] * itau) * (z(i) * S(1.0 / 64.0))) * (z(i) * S(1.0 / 1024.0));
      v_t = S(0.5) * jz;
    } else {
      // rho2 in kRho N m: c0 + c1 |w|_s + c2 |w|_s^2 + c3 |Bz u_bar1_dot|.
      const S irho = S(1.0 / Scale::kRho);
      const S ws = fw::sqrt(in.w.squaredNorm() + eps);
      const S wm = ws - seps;
      // |Bz u_bar1_dot| in kUd rad/s^2; beyond 256 kUd as 16 |x / 16| (no overflow of the squares).
      S ud_k;
      if (fw::abs(ubd_k(1)) > S(256) || fw::abs(ubd_k(2)) > S(256)) {
        ud_k = S(16) * fw::sqrt(fw::square(ubd_k(1) * S(1.0 / 16.0)) + fw::square(ubd_k(2) * S(1.0 / 16.0)));
      } else {
        ud_k = fw::sqrt(fw::square(ubd_k(1)) + fw::square(ubd_k(2)));
      }
      const S a0 = P.rho2_c[0] * irho;
      const S a1 = P.rho2_c[1] * irho;
      const S a2 = P.rho2_c[2] * irho;
      const S a3 = (P.rho2_c[3] * irho) * S(Scale::kUd);
      const S r2ud = rho2_ud_term(P, fw::sqrt(v.squaredNorm()), o.rho1, irho);
      rho2_s = a0 + a1 * ws + a2 * ws * ws + a3 * ud_k + r2ud;
      const S rho2_m = a0 + a1 * wm + a2 * wm * wm + a3 * ud_k + r2ud;
      // g2 = rho2_s^2 / (rho2_m |z|_m + eps2) = rho2_s kappa / (|z|_m + eta), capped at g2_max,
      // kappa = rho2_s / rho2_m, eta = eps2 / rho2_m. |z| <= 128 rad/s: in units of 1/kZ rad/s
      // (zm_h = kZ |z|_m, eta_h = kZ eta; resolves the boundary layer); beyond (commanded rates
      // of several 100 rad/s during the flips at 400 Hz): |z|_m = 16 |z/16|_m in rad/s.
      const S kappa = rho2_s / rho2_m;
      const S lhs = rho2_s * kappa;
      const S zmax = z.cwiseAbs().maxCoeff();
      if (zmax > S(64)) {
        const S zk = zmax > S(1024) ? S(256) : S(16);  // |z / zk|^2 stays inside the format
        const S zm = zk * fw::sqrt((z / zk).squaredNorm() + eps / (zk * zk)) - seps;
        const S eta = (P.eps2 * irho) / rho2_m;
        const S q2 = lhs / (zm + eta);  // g2 / kRho
        g2_t = q2 >= P.g2_max * irho ? P.g2_max * itau : q2 * S(Scale::kRho / Scale::kTau);
      } else {
        const S zm_h = smooth_m_scaled(z.squaredNorm(), eps, seps, S(Scale::kZ));
        // eta_h = kZ eps2 / (kRho rho2_m). For eps2 > 1 N m (the practical configuration's 40)
        // kZ eps2 / rho2_m exceeds Q18.13 at rho2 ~ 5 N m: the 1/kRho factor comes first.
        const S eta_h = P.eps2 > S(1) ? ((P.eps2 * irho) * S(Scale::kZ)) / rho2_m
                                      : ((P.eps2 * S(Scale::kZ)) / rho2_m) * irho;
        S den = zm_h + eta_h;
        if (!(den > S(0))) den = Eigen::NumTraits<S>::epsilon();
        // g2 = kRho kZ lhs / den is capped where den g2_max / (kRho kZ) <= lhs. The factor is
        // formed in two steps: 1/(kRho kZ) = 2^-16 is below Q18.13's resolution (it would round
        // to 0 and pin g2 at g2_max for every rho2 and eps2).
        const S c_cap = (P.g2_max * irho) * S(1.0 / Scale::kZ);
        if (c_cap * den <= lhs) {
          g2_t = P.g2_max * itau;
        } else {
          constexpr double kG = Scale::kRho * Scale::kZ / Scale::kTau;  // 64
          g2_t = lhs < S(1024) ? (lhs * S(kG)) / den : (lhs / den) * S(kG);
        }
      }
      u2_t = svmv - y2th - (P.kz * itau + g2_t) * z - cross_r;
      // V (4.34): the 1/2 z'Jz part in 64 kTau units (2.5e5 at the 1 kHz start-up, more during
      // the 400 Hz flips), the rest physical.
      S jz = S(0);
      for (int i = 0; i < 3; ++i) jz += ((P.j[i] * itau) * (z(i) * S(1.0 / 64.0))) * z(i);
      v_t = S(0.5) * jz;
    }
    // Torque limits in the units u2_t is in (1/(kTau kC) = 2^-15 is below Q18.13's LSB: two
    // factors).
    Vec3<S> u2_t_sat;
    for (int i = 0; i < 3; ++i) {
      const S lim = kCoarse ? (P.u2_max[i] * itau) * ikc : P.u2_max[i] * itau;
      u2_t_sat(i) = fw::saturate(u2_t(i), -lim, lim);
    }
    o.sat_u2 = !(u2_t_sat == u2_t);
    o.u2 = (u2_t_sat * S(Scale::kTau)) * S(kc);
    const S v_small = S(0.5) * (o.r.squaredNorm() + o.ep.squaredNorm());

    // Refusal on a non-finite result. In fixed point a rail is the format's "beyond range"
    // (inputs were checked above): the commands u1, u2 then go to their actuator limits
    // (fw::saturate maps a rail to the limit), as a double law demanding 1e7 N m would be
    // clipped; only a railed thrust demand is refused. Rails are counted by
    // fw::fixed_saturation_count() (tests/closed_loop/uuv reports them).
    bool finite_out = fw::isfinite(ub(0));
    if constexpr (std::is_floating_point_v<S>) {
      finite_out = finite_out && all_finite(u2_t) && all_finite(ubd_k) && fw::isfinite(v_t) && fw::isfinite(rho2_s);
    }
    if (!finite_out) {
      o = Output{};
      o.status = StepStatus::kNonFinite;
      return o;
    }
    // Diagnostics back in physical units (clipped to the scalar's range in fixed point:
    // u2_raw, rho2 and V of the thesis run's start-up exceed a Q18.13 format).
    if constexpr (kCoarse) {
      o.z = report(z, S(kc));
    } else {
      o.z = z;
    }
    o.g2 = report(g2_t, S(Scale::kTau));
    if constexpr (kCoarse) {
      o.u2_raw = report(u2_t, S(Scale::kTau * kc));
      o.ubar1_dot = report(ubd_k, S(kc * kt));
      o.rho2 = report(rho2_s, S(Scale::kTau * kc));
      o.V = report3(v_t, S(64.0 * Scale::kTau), S(kc * kc), S(1024.0)) + v_small;
    } else {
      o.u2_raw = report(u2_t, S(Scale::kTau));
      o.ubar1_dot = report(ubd_k, S(Scale::kUd));
      o.rho2 = report(rho2_s, S(Scale::kRho));
      o.V = report(v_t, S(64.0 * Scale::kTau)) + v_small;
    }
    o.status = StepStatus::kOk;
    return o;
  }

  /// x * k for a diagnostic output; in fixed point clipped below the rail.
  static S report(S x, S k) {
    if constexpr (!std::is_floating_point_v<S>) {
      const S lim = S(0.5) * (Eigen::NumTraits<S>::highest() / k);
      x = fw::saturate(x, -lim, lim);
    }
    return x * k;
  }
  /// x * k1 * k2 * k3 (k1 k2 k3 beyond the format), clipped as report().
  static S report3(S x, S k1, S k2, S k3) {
    if constexpr (!std::is_floating_point_v<S>) {
      const S lim = S(0.5) * (((Eigen::NumTraits<S>::highest() / k1) / k2) / k3);
      x = fw::saturate(x, -lim, lim);
    }
    return ((x * k1) * k2) * k3;
  }
  static Vec3<S> report(const Vec3<S>& x, S k) {
    Vec3<S> r;
    for (int i = 0; i < 3; ++i) r(i) = report(x(i), k);
    return r;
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
  bool period_ok_;  ///< Params::dt > 0 and finite (checked once at construction)
  S m_ratio_[3][2];  ///< m_{i+1}/m_i, m_{i+2}/m_i (indices mod 3): the scaled law's Coriolis rows
};

// RobustTracking members, inline on the target and compiled once per scalar on the host
// (fw/core/core_instances.hpp).
template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step_law(const Input& in) -> Output {
  if constexpr (kScaledByDefault) {
    return step_scaled(in);
  } else {
    return step_reference(in);
  }
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step(const Input& in) -> Output {
  if (!period_ok_) return refused(StepStatus::kBadPeriod);
  if (prefilters_on() && input_finite(in)) {
    const State before = st_;
    Input f = in;
    prefilter(f);
    Output o = step_law(f);
    if (o.status != StepStatus::kOk) st_ = before;
    return o;
  }
  return step_law(in);
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step(const ScaledInput& in) -> Output {
  if (!period_ok_) return refused(StepStatus::kBadPeriod);
  if (prefilters_on() && scaled_finite(in)) {
    const State before = st_;
    ScaledInput f = in;
    const S qn2 = f.q_h.w * f.q_h.w + f.q_h.v.squaredNorm();
    prefilter_core(f.p_h, f.v_h, f.w, f.q_h, qn2, S(kFilt / Scale::kSig), S(Scale::kSig / kFilt));
    Output o = step_scaled(f);
    if (o.status != StepStatus::kOk) st_ = before;
    return o;
  }
  return step_scaled(in);
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step_reference(const Input& in) -> Output {
  Output o;  // zero commands: the safe output
  Quat<S> q = in.q;
  o.status = accept(in, q);
  if (o.status != StepStatus::kOk) return o;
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
  const S r2ud = rho2_ud_term(P, fw::sqrt(in.v.squaredNorm()), o.rho1, S(1));
  const S rho2_s = rho2(P, ws, ud) + r2ud;
  const S rho2_m = rho2(P, wm, ud) + r2ud;
  o.rho2 = rho2_s;
  const S zm = fw::sqrt(o.z.squaredNorm() + eps) - seps;
  S g2 = rho2_s * rho2_s / (rho2_m * zm + P.eps2);
  if (g2 > P.g2_max) g2 = P.g2_max;
  o.g2 = g2;
  o.u2_raw = svmv - y2th - P.kz * o.z - cross_r - g2 * o.z;
  o.u2 = o.u2_raw;
  for (int i = 0; i < 3; ++i) o.u2(i) = fw::saturate(o.u2_raw(i), -P.u2_max[i], P.u2_max[i]);
  o.sat_u2 = !(o.u2 == o.u2_raw);

  S jz = S(0);
  for (int i = 0; i < 3; ++i) jz += P.j[i] * o.z(i) * o.z(i);
  o.V = S(0.5) * (o.r.squaredNorm() + jz + o.ep.squaredNorm());

  if (!(fw::isfinite(o.u1_raw) && all_finite(o.u2_raw) && all_finite(o.ubar1_dot) && fw::isfinite(o.V))) {
    o = Output{};
    o.status = StepStatus::kNonFinite;
    return o;
  }
  o.status = StepStatus::kOk;
  ++st_.steps;
  return o;
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step_scaled(const Input& in) -> Output {
  Quat<S> q = in.q;
  const StepStatus st = accept(in, q);
  if (st != StepStatus::kOk) {
    Output o;  // zero commands: the safe output
    o.status = st;
    return o;
  }
  return step_scaled(to_scaled(in, q));
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step_scaled(const ScaledInput& in) -> Output {
  if (!scaled_finite(in)) return refused(StepStatus::kBadInput);
  const Quat<S>& qh = in.q_h;
  const S qn2 = qh.w * qh.w + qh.v.squaredNorm();
  const S kq2 = S(Scale::kQ * Scale::kQ);
  if (!(qn2 >= S(0.25) * kq2 && qn2 <= S(4) * kq2)) return refused(StepStatus::kBadAttitude);
  Output o;
  if constexpr (kScaledByDefault) {
    const std::uint32_t rails = fw::fixed_saturation_count();
    o = step_scaled_units<false>(in, qn2);
    if (fw::fixed_saturation_count() != rails) o = step_scaled_units<true>(in, qn2);
  } else {
    o = step_scaled_units<false>(in, qn2);
  }
  if (o.status == StepStatus::kOk) ++st_.steps;
  return o;
}

template <typename S>
FW_CORE_INLINE auto RobustTracking<S>::step_scaled_coarse(const Input& in) const -> Output {
  Quat<S> q = in.q;
  const StepStatus st = accept(in, q);
  if (st != StepStatus::kOk) return refused(st);
  const ScaledInput s = to_scaled(in, q);
  return step_scaled_units<true>(s, s.q_h.w * s.q_h.w + s.q_h.v.squaredNorm());
}

template <typename S>
FW_CORE_INLINE void RobustTracking<S>::prefilter_core(Vec3<S>& p_in, Vec3<S>& v_in, Vec3<S>& w_in, const Quat<S>& q, S qn2, S kin, S ikin) {
  const S k = S(kFilt);
  const S ik = S(1.0 / kFilt);
  const S kdt = k * p_.dt;
  Vec3<S> vf, wf, pf;
  if (!st_.filt_init) {
    vf = kin * v_in;
    wf = k * w_in;
    pf = kin * p_in;
    st_.filt_init = true;
  } else {
    for (int i = 0; i < 3; ++i) {
      vf(i) = st_.vf[i];
      wf(i) = st_.wf[i];
      pf(i) = st_.pf[i];
    }
    const S av = p_.tau_v > S(0) ? kdt / (k * p_.tau_v + kdt) : S(1);
    const S aw = p_.tau_w > S(0) ? kdt / (k * p_.tau_w + kdt) : S(1);
    vf = vf + av * (kin * v_in - vf);
    wf = wf + aw * (k * w_in - wf);
    if (p_.tau_p > S(0)) {
      Vec3<S> rv = rotation(q) * vf;
      if (!(qn2 == S(1))) rv = div_by(rv, qn2);
      const Vec3<S> pred = pf + rv * (kdt * ik);
      pf = pred + (kdt / (k * p_.tau_p + kdt)) * (kin * p_in - pred);
    } else {
      pf = kin * p_in;
    }
  }
  for (int i = 0; i < 3; ++i) {
    st_.vf[i] = vf(i);
    st_.wf[i] = wf(i);
    st_.pf[i] = pf(i);
  }
  p_in = pf * ikin;
  v_in = vf * ikin;
  w_in = wf * ik;
}

FW_CORE_EXTERN_INSTANCES(RobustTracking, UuvFixed);

}  // namespace fw::uuv
