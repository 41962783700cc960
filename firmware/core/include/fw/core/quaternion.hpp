// Unit quaternion q = (q0, qv) of a body frame B with respect to the inertial frame I,
// conventions of thesis (4.1)-(4.3):
//   qv_dot = 1/2 (S(qv) + q0 I3) w,   q0_dot = -1/2 qv' w        (w: body angular velocity)
//   R'(q)  = (q0^2 - qv'qv) I3 + 2 qv qv' - 2 q0 S(qv)            (R: body -> inertial)
// so that p_dot = R v (v in body axes) and R_dot = R S(w). tests/unit/core proves both.
#pragma once

#include "fw/core/eigen.hpp"

namespace fw {

template <typename S>
struct Quat {
  S w = S(1);                     // q0, the scalar part
  Vec3<S> v = Vec3<S>::Zero();    // qv, the vector part

  static Quat identity() { return Quat{}; }
  static Quat from(S q0, S q1, S q2, S q3) {
    Quat q;
    q.w = q0;
    q.v << q1, q2, q3;
    return q;
  }
  S squared_norm() const { return w * w + v.squaredNorm(); }

  /// Renormalise to unit length; returns false (and resets to identity) if the
  /// quaternion is degenerate or non-finite.
  bool normalize() {
    const S n2 = squared_norm();
    if (!(n2 > S(1e-12)) || !fw::isfinite(n2)) {
      *this = identity();
      return false;
    }
    const S inv = S(1) / fw::sqrt(n2);
    w = w * inv;
    v = v * inv;
    return true;
  }
};

/// R'(q) of (4.2): maps inertial vectors into body axes.
template <typename S>
Mat3<S> rotation_transpose(const Quat<S>& q) {
  return (q.w * q.w - q.v.squaredNorm()) * Mat3<S>::Identity() + S(2) * q.v * q.v.transpose() -
         S(2) * q.w * skew(q.v);
}

/// R(q): maps body vectors into inertial axes.
template <typename S>
Mat3<S> rotation(const Quat<S>& q) {
  return (q.w * q.w - q.v.squaredNorm()) * Mat3<S>::Identity() + S(2) * q.v * q.v.transpose() +
         S(2) * q.w * skew(q.v);
}

/// Quaternion rate (4.1) for body angular velocity w.
template <typename S>
Quat<S> quat_rate(const Quat<S>& q, const Vec3<S>& w) {
  Quat<S> d;
  d.w = S(-0.5) * q.v.dot(w);
  d.v = S(0.5) * (skew(q.v) + q.w * Mat3<S>::Identity()) * w;
  return d;
}

/// Stack (q0, qv) into a 4-vector and back, for integrators.
template <typename S>
Vec4<S> to_vec4(const Quat<S>& q) {
  Vec4<S> r;
  r << q.w, q.v(0), q.v(1), q.v(2);
  return r;
}
template <typename S>
Quat<S> from_vec4(const Vec4<S>& r) {
  return Quat<S>::from(r(0), r(1), r(2), r(3));
}

}  // namespace fw
