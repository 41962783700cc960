// Eigen support for fw::Fixed<F>: NumTraits so that fixed-size matrices of the
// fixed-point scalar work in products, sums, squaredNorm, dot, transpose, norm, cwiseAbs.
// Eigen reaches the math through ADL (numext::sqrt -> fw::sqrt, numext::abs -> fw::abs,
// numext::isfinite -> fw::isfinite). Fixed is not vectorisable (packet_traits default), so
// every kernel is the scalar coefficient-based path: no GEMM, no heap.
#pragma once

#include <Eigen/Core>

#include "fw/core/fixed.hpp"

namespace Eigen {

template <int F>
struct NumTraits<fw::Fixed<F>> : GenericNumTraits<fw::Fixed<F>> {
  using Real = fw::Fixed<F>;
  using NonInteger = fw::Fixed<F>;
  using Nested = fw::Fixed<F>;
  using Literal = fw::Fixed<F>;
  enum {
    IsInteger = 0,
    IsSigned = 1,
    IsComplex = 0,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 2,  // add + saturation test
    MulCost = 4   // SMULL + rounding + saturation test
  };
  static constexpr Real epsilon() { return Real::epsilon(); }
  /// isApprox()/isMuchSmallerThan() tolerance: 2^-(F/2), i.e. half the fraction bits.
  static constexpr Real dummy_precision() { return Real::from_raw(std::int64_t{1} << (F / 2)); }
  static constexpr Real highest() { return Real::max(); }
  static constexpr Real lowest() { return Real::lowest(); }
  static constexpr Real infinity() { return Real::rail(); }
  static constexpr Real quiet_NaN() { return Real::rail(); }
  static constexpr int digits10() { return F * 3 / 10; }
  static constexpr int digits() { return 31; }
  static constexpr int min_exponent() { return 0; }
  static constexpr int max_exponent() { return 0; }
};

}  // namespace Eigen
