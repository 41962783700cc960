// Desired position of the UUV simulation, thesis (4.47):
//   p_d(t) = A sin(a t) (1 - exp(-b t^2)) [1 1 1]'  m,   A = 1, a = 0.1 rad/s, b = 0.01 1/s^2
// with its first three time derivatives in closed form (the controller needs p_d, p_d',
// p_d'' in (4.21) and p_d''' in u_bar1_dot, Appendix C). Product rule on f = s g with
// s = A sin(a t), g = 1 - e, e = exp(-b t^2):
//   e'   = -2 b t e,  e'' = (4 b^2 t^2 - 2 b) e,  e''' = (12 b^2 t - 8 b^3 t^3) e
//   f^(n) = sum_k C(n,k) s^(n-k) g^(k),  g^(k) = -e^(k) for k >= 1.
// tests/unit/uuv checks every derivative against finite differences of the previous one.
#pragma once

#include "fw/core/eigen.hpp"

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
    const S b = soft;
    const S sn = fw::sin(a * t);
    const S cs = fw::cos(a * t);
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

}  // namespace fw::uuv
