// A floating-point scalar that counts its own operations (host analysis only).
//
//   fw::Counted<T>   wraps T (double or float), computes exactly what T computes, and adds
//                    one to a global counter per operation:
//                      add  : a + b, a - b, +=, -=           mul : a * b, *=
//                      div  : a / b, /=                      sqrt: fw::sqrt
//                      trans: sin, cos, exp, log, atan2, tanh (each one library call)
//                      cmp  : <, <=, >, >=, ==, !=, fw::isfinite (not flops)
//                      neg  : unary minus, fw::abs            (not flops: a sign-bit operation)
//   fw::flop_counts() returns the counters; FlopCounts::flops() = add + mul + div + sqrt, the
//   figure reported as "flops per step" (transcendentals are reported separately, as calls).
//
// Instantiating a scalar-generic controller with S = Counted<double> gives the exact number of
// arithmetic operations its step performs for a given input (the physical lower bound of the
// work; compare with the instructions counted on the target). An Eigen scalar via NumTraits;
// Eigen's products and reductions go through the same operators, so they are counted too.
// Same conventions as fw::Fixed: explicit construction from arithmetic types, explicit
// conversion back, trivial default constructor (State structs stay trivially copyable).
// The counters are plain globals: not for the firmware, not thread-safe.
//
// Include this header BEFORE any controller or fw/core header in the TU: the controllers call
// fw::sin(x) qualified, and a qualified call in a template sees only the overloads declared
// before the template's definition (no ADL).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

namespace fw {

struct FlopCounts {
  std::uint64_t add = 0, mul = 0, div = 0, sqrt = 0, trans = 0, cmp = 0, neg = 0;
  std::uint64_t flops() const { return add + mul + div + sqrt; }
  FlopCounts operator-(const FlopCounts& o) const {
    FlopCounts r;
    r.add = add - o.add;
    r.mul = mul - o.mul;
    r.div = div - o.div;
    r.sqrt = sqrt - o.sqrt;
    r.trans = trans - o.trans;
    r.cmp = cmp - o.cmp;
    r.neg = neg - o.neg;
    return r;
  }
};

namespace counting_detail {
inline FlopCounts g_counts;
}  // namespace counting_detail

inline FlopCounts& flop_counts() { return counting_detail::g_counts; }
inline void reset_flop_counts() { counting_detail::g_counts = FlopCounts{}; }

template <typename T>
class Counted {
  static_assert(std::is_floating_point_v<T>, "Counted wraps a floating-point type");

 public:
  using Value = T;
  /// Computes in T: scaling by a power of two is exact (fw::kExactPow2Scaling), so the
  /// controllers take T's code paths and the counts are those of T.
  static constexpr bool kExactPow2Scaling = true;
  Counted() = default;
  template <typename U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
  explicit constexpr Counted(U v) : v_(static_cast<T>(v)) {}

  constexpr T value() const { return v_; }
  template <typename U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
  explicit constexpr operator U() const { return static_cast<U>(v_); }

  friend Counted operator+(Counted a, Counted b) { ++flop_counts().add; return raw(a.v_ + b.v_); }
  friend Counted operator-(Counted a, Counted b) { ++flop_counts().add; return raw(a.v_ - b.v_); }
  friend Counted operator*(Counted a, Counted b) { ++flop_counts().mul; return raw(a.v_ * b.v_); }
  friend Counted operator/(Counted a, Counted b) { ++flop_counts().div; return raw(a.v_ / b.v_); }
  Counted operator-() const { ++flop_counts().neg; return raw(-v_); }
  Counted operator+() const { return *this; }
  Counted& operator+=(Counted b) { return *this = *this + b; }
  Counted& operator-=(Counted b) { return *this = *this - b; }
  Counted& operator*=(Counted b) { return *this = *this * b; }
  Counted& operator/=(Counted b) { return *this = *this / b; }

  friend bool operator<(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ < b.v_; }
  friend bool operator<=(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ <= b.v_; }
  friend bool operator>(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ > b.v_; }
  friend bool operator>=(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ >= b.v_; }
  friend bool operator==(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ == b.v_; }
  friend bool operator!=(Counted a, Counted b) { ++flop_counts().cmp; return a.v_ != b.v_; }

  static constexpr Counted raw(T v) {
    Counted c;
    c.v_ = v;
    return c;
  }

 private:
  T v_;
};

using CountedDouble = Counted<double>;
using CountedFloat = Counted<float>;

// ---- math overloads: fw::xxx(S) in the controllers finds these; Eigen's numext finds them by
// ADL (Counted lives in namespace fw).
template <typename T> inline Counted<T> sqrt(Counted<T> x) { ++flop_counts().sqrt; return Counted<T>::raw(std::sqrt(x.value())); }
template <typename T> inline Counted<T> sin(Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::sin(x.value())); }
template <typename T> inline Counted<T> cos(Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::cos(x.value())); }
template <typename T> inline Counted<T> exp(Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::exp(x.value())); }
template <typename T> inline Counted<T> log(Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::log(x.value())); }
template <typename T> inline Counted<T> tanh(Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::tanh(x.value())); }
template <typename T> inline Counted<T> atan2(Counted<T> y, Counted<T> x) { ++flop_counts().trans; return Counted<T>::raw(std::atan2(y.value(), x.value())); }
template <typename T> inline Counted<T> abs(Counted<T> x) { ++flop_counts().neg; return Counted<T>::raw(std::fabs(x.value())); }
template <typename T> inline Counted<T> fabs(Counted<T> x) { return fw::abs(x); }
template <typename T> inline Counted<T> abs2(Counted<T> x) { return x * x; }
template <typename T> inline bool isfinite(Counted<T> x) { ++flop_counts().cmp; return std::isfinite(x.value()); }
template <typename T> inline bool isnan(Counted<T> x) { ++flop_counts().cmp; return std::isnan(x.value()); }
template <typename T> inline bool isinf(Counted<T> x) { ++flop_counts().cmp; return std::isinf(x.value()); }
template <typename T> inline Counted<T> floor(Counted<T> x) { return Counted<T>::raw(std::floor(x.value())); }
template <typename T> inline Counted<T> ceil(Counted<T> x) { return Counted<T>::raw(std::ceil(x.value())); }
template <typename T> inline Counted<T> round(Counted<T> x) { return Counted<T>::raw(std::round(x.value())); }
template <typename T> inline Counted<T> conj(Counted<T> x) { return x; }
template <typename T> inline Counted<T> real(Counted<T> x) { return x; }
template <typename T> inline Counted<T> imag(Counted<T>) { return Counted<T>::raw(T(0)); }

}  // namespace fw

namespace Eigen {
template <typename T>
struct NumTraits<fw::Counted<T>> : GenericNumTraits<fw::Counted<T>> {
  using Real = fw::Counted<T>;
  using NonInteger = fw::Counted<T>;
  using Literal = fw::Counted<T>;
  using Nested = fw::Counted<T>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
  static inline Real epsilon() { return Real::raw(std::numeric_limits<T>::epsilon()); }
  static inline Real dummy_precision() { return Real::raw(NumTraits<T>::dummy_precision()); }
  static inline Real highest() { return Real::raw(std::numeric_limits<T>::max()); }
  static inline Real lowest() { return Real::raw(std::numeric_limits<T>::lowest()); }
  static inline Real infinity() { return Real::raw(std::numeric_limits<T>::infinity()); }
  static inline Real quiet_NaN() { return Real::raw(std::numeric_limits<T>::quiet_NaN()); }
  static inline int digits10() { return std::numeric_limits<T>::digits10; }
  static inline int digits() { return std::numeric_limits<T>::digits; }
};
}  // namespace Eigen
