// Forward-mode automatic differentiation: a fixed-size dual number a + sum_i d_i eps_i
// (eps_i eps_j = 0) over any scalar S of the project (double, float, fixed point).
//
// Used for the exact time derivative of the UUV's auxiliary control u_bar1 (thesis (4.21),
// Appendix C): evaluating u_bar1 on Dual<S, N> inputs whose derivative parts are seeded with
// the state derivatives (q_dot from (4.1), p_dot = R v, v_dot, p_d^(k+1)) yields
// d/dt u_bar1 along the trajectory without transcribing (C.1). N > 1 carries several
// directional derivatives at once.
//
// The overloads fw::sqrt/sin/cos/exp/abs below must be visible before any template that
// calls them on a Dual is defined (qualified calls are bound at the template definition),
// so include this header first.
#pragma once

#include <Eigen/Core>

#include "fw/core/scalar.hpp"

namespace fw {

template <typename S, int N = 1>
struct Dual {
  // No default member initialisers: a default-constructed Dual is left uninitialised like a
  // plain float, so that Eigen's fixed-size Dual matrices (every temporary of the AD chain)
  // are not zero-filled before they are written (a memset per temporary on the target). Use
  // Dual(S(0)) or value-initialisation (Dual{}) for a zero.
  S a;                                ///< value
  S d[static_cast<unsigned>(N)];      ///< derivative parts (directions 0..N-1)
  static constexpr int kDirections = N;

  // cppcheck-suppress uninitMemberVar ; deliberately trivial (uninitialised, like a double)
  Dual() = default;
  /// A constant (all derivative parts zero).
  constexpr Dual(S value) : a(value), d{} {}  // NOLINT(google-explicit-constructor): Eigen needs Dual(S)
  /// A constant from another arithmetic type (explicit, as S(0.1) is explicit).
  template <typename U, std::enable_if_t<std::is_arithmetic_v<U> && !std::is_same_v<U, S>, int> = 0>
  constexpr explicit Dual(U value) : a(static_cast<S>(value)), d{} {}

  /// Independent variable: value x with derivative part `dx` in direction `dir`.
  static constexpr Dual variable(S x, S dx, int dir = 0) {
    Dual r(x);
    r.d[dir] = dx;
    return r;
  }

  constexpr Dual& operator+=(const Dual& o) {
    a += o.a;
    for (int i = 0; i < N; ++i) d[i] += o.d[i];
    return *this;
  }
  constexpr Dual& operator-=(const Dual& o) {
    a -= o.a;
    for (int i = 0; i < N; ++i) d[i] -= o.d[i];
    return *this;
  }
  constexpr Dual& operator*=(const Dual& o) {
    if constexpr (kIsFixed<S>) {
      // d a' + a d' summed exactly and rounded once (fw::FixedAcc): two raw products are each
      // below 2^62 in magnitude, so their int64 sum cannot overflow for any operands
      for (int i = 0; i < N; ++i) {
        FixedAcc<S::kFrac> acc;
        acc.mac(d[i], o.a);
        acc.mac(a, o.d[i]);
        d[i] = acc.template add_to<0>(S(0));
      }
    } else {
      for (int i = 0; i < N; ++i) d[i] = d[i] * o.a + a * o.d[i];
    }
    a *= o.a;
    return *this;
  }
  constexpr Dual& operator/=(const Dual& o) {
    const S inv = S(1) / o.a;
    const S q = a * inv;
    for (int i = 0; i < N; ++i) d[i] = (d[i] - q * o.d[i]) * inv;
    a = q;
    return *this;
  }
};

template <typename S, int N>
constexpr Dual<S, N> operator+(Dual<S, N> x, const Dual<S, N>& y) { return x += y; }
template <typename S, int N>
constexpr Dual<S, N> operator-(Dual<S, N> x, const Dual<S, N>& y) { return x -= y; }
template <typename S, int N>
constexpr Dual<S, N> operator*(Dual<S, N> x, const Dual<S, N>& y) { return x *= y; }
template <typename S, int N>
constexpr Dual<S, N> operator/(Dual<S, N> x, const Dual<S, N>& y) { return x /= y; }
// Mixed operations with a constant of the underlying scalar: the derivative parts of a
// constant are zero, so c * x is (c x.a, c x.d) without the products x.a * 0 that
// Dual(c) * x would form. The value part is computed exactly as with Dual(c); the
// derivative parts equal Dual(c)'s (d c + a 0) but for the sign of a zero part.
template <typename S, int N>
constexpr Dual<S, N> operator*(const S& c, Dual<S, N> x) {
  x.a = c * x.a;
  for (int i = 0; i < N; ++i) x.d[i] = c * x.d[i];
  return x;
}
template <typename S, int N>
constexpr Dual<S, N> operator*(Dual<S, N> x, const S& c) {
  x.a = x.a * c;
  for (int i = 0; i < N; ++i) x.d[i] = x.d[i] * c;
  return x;
}
template <typename S, int N>
constexpr Dual<S, N> operator+(Dual<S, N> x, const S& c) {
  x.a = x.a + c;
  return x;
}
template <typename S, int N>
constexpr Dual<S, N> operator+(const S& c, Dual<S, N> x) {
  x.a = c + x.a;
  return x;
}
template <typename S, int N>
constexpr Dual<S, N> operator-(Dual<S, N> x, const S& c) {
  x.a = x.a - c;
  return x;
}

template <typename S, int N>
constexpr Dual<S, N> operator-(const Dual<S, N>& x) {
  Dual<S, N> r;
  r.a = -x.a;
  for (int i = 0; i < N; ++i) r.d[i] = -x.d[i];
  return r;
}
template <typename S, int N>
constexpr Dual<S, N> operator+(const Dual<S, N>& x) { return x; }

// Comparisons look at the value only (branches of |x|, max, the safety checks).
template <typename S, int N> constexpr bool operator<(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a < y.a; }
template <typename S, int N> constexpr bool operator>(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a > y.a; }
template <typename S, int N> constexpr bool operator<=(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a <= y.a; }
template <typename S, int N> constexpr bool operator>=(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a >= y.a; }
template <typename S, int N> constexpr bool operator==(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a == y.a; }
template <typename S, int N> constexpr bool operator!=(const Dual<S, N>& x, const Dual<S, N>& y) { return x.a != y.a; }

/// Chain rule for a unary function with value f and derivative df at x.a.
template <typename S, int N>
constexpr Dual<S, N> chain(const Dual<S, N>& x, S f, S df) {
  Dual<S, N> r(f);
  for (int i = 0; i < N; ++i) r.d[i] = df * x.d[i];
  return r;
}

template <typename S, int N>
Dual<S, N> sqrt(const Dual<S, N>& x) {
  const S s = fw::sqrt(x.a);
  return chain(x, s, S(0.5) / s);
}
template <typename S, int N>
Dual<S, N> sin(const Dual<S, N>& x) { return chain(x, fw::sin(x.a), fw::cos(x.a)); }
template <typename S, int N>
Dual<S, N> cos(const Dual<S, N>& x) { return chain(x, fw::cos(x.a), -fw::sin(x.a)); }
template <typename S, int N>
Dual<S, N> exp(const Dual<S, N>& x) {
  const S e = fw::exp(x.a);
  return chain(x, e, e);
}
/// |x| with d|x|/dx = sign(x) (0 at x = 0: the one-sided derivatives of |x| v agree there).
template <typename S, int N>
Dual<S, N> abs(const Dual<S, N>& x) {
  return x.a < S(0) ? -x : x;
}
template <typename S, int N>
bool isfinite(const Dual<S, N>& x) {
  if (!fw::isfinite(x.a)) return false;
  for (int i = 0; i < N; ++i) {
    if (!fw::isfinite(x.d[i])) return false;
  }
  return true;
}

/// x with M >= N directions, parts N..M-1 zero: for a quantity that does not depend on those
/// directions, evaluated on the narrower Dual (its products skip the parts known to be zero;
/// in fixed point the parts it keeps are bit-identical to the wider evaluation's, whose zero
/// parts stay exactly zero).
template <int M, typename S, int N>
constexpr Dual<S, M> widen(const Dual<S, N>& x) {
  static_assert(M >= N, "widen adds directions, it does not drop them");
  Dual<S, M> r(x.a);
  for (int i = 0; i < N; ++i) r.d[i] = x.d[i];
  return r;
}

/// Value part of a scalar (identity for plain scalars).
template <typename S>
constexpr S value_of(const S& x) { return x; }
template <typename S, int N>
constexpr S value_of(const Dual<S, N>& x) { return x.a; }

}  // namespace fw

namespace Eigen {
template <typename S, int N>
struct NumTraits<fw::Dual<S, N>> : GenericNumTraits<fw::Dual<S, N>> {
  using Real = fw::Dual<S, N>;
  using NonInteger = fw::Dual<S, N>;
  using Literal = fw::Dual<S, N>;
  using Nested = fw::Dual<S, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = 2 * N + 1,
  };
  static inline Real epsilon() { return Real(NumTraits<S>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<S>::dummy_precision()); }
  static inline int digits10() { return NumTraits<S>::digits10(); }
};
}  // namespace Eigen
