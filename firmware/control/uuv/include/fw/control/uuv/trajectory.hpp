// Desired position of the UUV simulation, thesis (4.47):
//   p_d(t) = A sin(a t) (1 - exp(-b t^2)) [1 1 1]'  m,   A = 1, a = 0.1 rad/s, b = 0.01 1/s^2
// with its first three time derivatives in closed form (the controller needs p_d, p_d',
// p_d'' in (4.21) and p_d''' in u_bar1_dot, Appendix C). Product rule on f = s g with
// s = A sin(a t), g = 1 - e, e = exp(-b t^2):
//   e'   = -2 b t e,  e'' = (4 b^2 t^2 - 2 b) e,  e''' = (12 b^2 t - 8 b^3 t^3) e
//   f^(n) = sum_k C(n,k) s^(n-k) g^(k),  g^(k) = -e^(k) for k >= 1.
// tests/unit/uuv checks every derivative against finite differences of the previous one.
#pragma once

#include <cmath>
#include <cstdint>

#include "fw/core/eigen.hpp"
#include "fw/core/fixed.hpp"
#include "fw/core/lsb.hpp"

namespace fw::uuv {

template <typename S>
struct Reference {
  Vec3<S> pd = Vec3<S>::Zero();   ///< p_d
  Vec3<S> pd1 = Vec3<S>::Zero();  ///< p_d'
  Vec3<S> pd2 = Vec3<S>::Zero();  ///< p_d''
  Vec3<S> pd3 = Vec3<S>::Zero();  ///< p_d'''
};

template <typename S>
struct SoftStartSine {
  S amplitude = S(1);   ///< A, m
  S omega = S(0.1);     ///< a, rad/s
  S soft = S(0.01);     ///< b, 1/s^2
  Vec3<S> axis = Vec3<S>::Ones();

  Reference<S> at(S t) const {
    const S a = omega;
    return eval(fw::sin(a * t), fw::cos(a * t), t);
  }

  /// The product rule for given sn = sin(a t), cs = cos(a t) and t.
  Reference<S> eval(S sn, S cs, S t) const {
    const S a = omega;
    const S b = soft;
    const S s0 = amplitude * sn;
    const S s1 = amplitude * a * cs;
    const S s2 = -amplitude * a * a * sn;
    const S s3 = -amplitude * a * a * a * cs;
    const S e = fw::exp(-b * t * t);
    const S g0 = S(1) - e;
    const S g1 = S(2) * b * t * e;
    const S g2 = -(S(4) * b * b * t * t - S(2) * b) * e;
    const S g3 = -(S(12) * b * b * t - S(8) * b * b * b * t * t * t) * e;
    const S f0 = s0 * g0;
    const S f1 = s1 * g0 + s0 * g1;
    const S f2 = s2 * g0 + S(2) * s1 * g1 + s0 * g2;
    const S f3 = s3 * g0 + S(3) * s2 * g1 + S(3) * s1 * g2 + s0 * g3;
    Reference<S> r;
    r.pd = axis * f0;
    r.pd1 = axis * f1;
    r.pd2 = axis * f2;
    r.pd3 = axis * f3;
    return r;
  }
};

/// SoftStartSine for a fixed-point node at the period index k (t = k dt), in Fixed<F>
/// (default Q11.20: 9.5e-7 m, 128 times finer than Q18.13), so that p_d reaches the scaled
/// law (x kSig) with the resolution of its internal units. Evaluating (4.47) in the node's
/// Q18.13 scalar rounds sin(a t) and p_d to 1.2e-4, ~500 rad/s of commanded rate per LSB
/// (docs/fixed/uuv.md).
///  * The phase a k dt is a binary angle k * step accumulated mod 2^64 (exact reduction mod
///    2 pi for any t; step = a dt / 2 pi in units of 2^-64 turn, rounded once).
///  * The soft-start terms use t clamped at t_c = sqrt(24 / b): there e = exp(-b t^2) < 4e-11
///    and every term carrying e is below the format's resolution (they are 0 either way);
///    t_c must fit the format (b >= 24 / (0.9 * range)^2, checked by valid()).
/// The parameters come in double (converted once here, outside the step); the product rule is
/// SoftStartSine::eval, the code of the float/double path.
template <int F = 20>
class SoftStartSineFixed {
 public:
  using T = Fixed<F>;

  SoftStartSineFixed(const SoftStartSine<double>& s, double period_s)
      : traj_{T(s.amplitude), T(s.omega), T(s.soft), Vec3<T>(T(s.axis(0)), T(s.axis(1)), T(s.axis(2)))},
        t_of_k_(period_s) {
    double turns = s.omega * period_s / (2.0 * 3.14159265358979323846);
    turns -= std::floor(turns);
    step_ = static_cast<std::uint64_t>(std::ldexp(turns, 63)) << 1;  // 2^64 turns (lsb 2^-63 resolution)
    const double range = std::ldexp(1.0, 30 - F);  // |x| < 2^(31 - F - 1)
    const double tc = s.soft > 0.0 ? std::sqrt(24.0 / s.soft) : 0.0;
    valid_ = tc <= 0.9 * range && period_s > 0.0;
    const double kc = period_s > 0.0 ? std::ceil(tc / period_s) : 0.0;
    k_c_ = kc < 2.0e9 ? static_cast<std::uint32_t>(kc) : 2000000000U;
    t_c_ = T(valid_ ? tc : 0.0);
  }

  /// The parameters fit the format (else at() is not meaningful; callers keep the S path).
  bool valid() const { return valid_; }

  Reference<T> at(std::uint32_t k) const {
    const auto turns = static_cast<std::uint32_t>((static_cast<std::uint64_t>(k) * step_) >> 32);
    T sn, cs;
    fw::sincos_turns(turns, sn, cs);
    const T t = k < k_c_ ? t_of_k_(static_cast<std::int32_t>(k)) : t_c_;
    return traj_.eval(sn, cs, t);
  }

 private:
  SoftStartSine<T> traj_;
  LsbScale<T> t_of_k_;
  std::uint64_t step_ = 0;
  std::uint32_t k_c_ = 0;
  T t_c_{};
  bool valid_ = false;
};

}  // namespace fw::uuv
