// Fixed-step integrators, scalar- and state-generic (State needs +, * by scalar).
//  - euler_step:  x + dt f(t, x)
//  - rk4_step:    classical 4th-order Runge-Kutta
//  - Trapezoid:   x_{k+1} = x_k + dt/2 (f_k + f_{k-1}), the rule the thesis's QMotor
//                 listings use for the adaptive update laws (the derivative is known only at
//                 the sample instants, so this is the trapezoid on sampled derivatives).
#pragma once

#include "fw/core/eigen.hpp"

namespace fw {

template <typename S, typename State, typename F>
State euler_step(F&& f, const State& x, S t, S dt) {
  return x + f(t, x) * dt;
}

template <typename S, typename State, typename F>
State rk4_step(F&& f, const State& x, S t, S dt) {
  const S h2 = dt * S(0.5);
  const State k1 = f(t, x);
  const State k2 = f(t + h2, State(x + k1 * h2));
  const State k3 = f(t + h2, State(x + k2 * h2));
  const State k4 = f(t + dt, State(x + k3 * dt));
  return x + (k1 + k2 * S(2) + k3 * S(2) + k4) * (dt / S(6));
}

/// Trapezoidal integration of a sampled derivative. The first step after reset is Euler
/// (no previous derivative exists).
template <typename S, int N>
class Trapezoid {
 public:
  using V = Vec<S, N>;
  void reset(const V& x0) {
    x_ = x0;
    prev_.setZero();
    primed_ = false;
  }
  const V& value() const { return x_; }
  /// Advance with the derivative sampled at the current instant.
  const V& step(const V& xdot, S dt) {
    if (primed_) {
      x_ += (xdot + prev_) * (dt * S(0.5));
    } else {
      x_ += xdot * dt;
      primed_ = true;
    }
    prev_ = xdot;
    return x_;
  }

 private:
  V x_ = V::Zero();
  V prev_ = V::Zero();
  bool primed_ = false;
};

}  // namespace fw
