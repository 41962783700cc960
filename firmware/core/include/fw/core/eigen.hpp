// Eigen configuration and fixed-size aliases for the firmware cores.
//
// Configuration (set as compile definitions by fw_core, repeated here as a guard):
//  - EIGEN_NO_MALLOC on target: any heap use inside Eigen is an assert; the link-time symbol
//    check (toolchain/check_no_heap.cmake) is the actual proof.
//  - EIGEN_RUNTIME_NO_MALLOC on host: tests switch allocation off around step().
//  - EIGEN_MAX_STATIC_ALIGN_BYTES=0 on Cortex-M: no 16-byte alignment demands on the stack.
//  - EIGEN_GEMM_TO_COEFFBASED_THRESHOLD large: fixed-size products never route through GEMM.
#pragma once

#ifndef EIGEN_GEMM_TO_COEFFBASED_THRESHOLD
#define EIGEN_GEMM_TO_COEFFBASED_THRESHOLD 10000
#endif
#ifndef EIGEN_DONT_PARALLELIZE
#define EIGEN_DONT_PARALLELIZE
#endif

#include <type_traits>
#include <Eigen/Core>

#include "fw/core/scalar.hpp"
#include "fw/core/fixed_eigen.hpp"  // NumTraits for the fixed-point scalar

namespace fw {

template <typename S, int R, int C>
using Mat = Eigen::Matrix<S, R, C>;
template <typename S, int N>
using Vec = Eigen::Matrix<S, N, 1>;
template <typename S, int N>
using RowVec = Eigen::Matrix<S, 1, N>;

template <typename S> using Vec2 = Vec<S, 2>;
template <typename S> using Vec3 = Vec<S, 3>;
template <typename S> using Vec4 = Vec<S, 4>;
template <typename S> using Mat2 = Mat<S, 2, 2>;
template <typename S> using Mat3 = Mat<S, 3, 3>;
template <typename S> using Mat4 = Mat<S, 4, 4>;

/// Tag of the constructors of result structs that leave their Eigen members unset (Eigen's
/// fixed-size default constructor does not fill), for a producer that assigns every member:
/// no zero fill that is overwritten in full.
struct Uninitialized {};

/// True when every coefficient is finite (no NaN, no Inf).
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  if constexpr (std::is_floating_point_v<S>) {
    // x * 0 is (+-)0 for every finite x and NaN for an infinity or a NaN (IEEE 754; the
    // build has no -ffast-math): one multiply-add per coefficient and one test at the end
    // instead of a test and a branch per coefficient.
    S acc = S(0);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) acc += m(i, j) * S(0);
    }
    return fw::isfinite(acc);
  } else {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        if (!fw::isfinite(m(i, j))) return false;
      }
    }
    return true;
  }
}

/// a b of fixed-size matrices, evaluated. For fw::Fixed with an inner dimension of 2, each entry
/// a_i0 b_0j + a_i1 b_1j is summed exactly and rounded once (fw::exact_sum2, whose range proof
/// holds for every input). It is at
/// least as accurate as the two rounded products and the checked sum it replaces (one rounding
/// instead of two) and takes about half the Cortex-M3 instructions; saturation of the result
/// clamps and counts as for every Fixed operation. Every other scalar and size: Eigen's a * b,
/// the same bits.
template <typename A, typename B>
Eigen::Matrix<typename A::Scalar, A::RowsAtCompileTime, B::ColsAtCompileTime> mul(const Eigen::MatrixBase<A>& a,
                                                                                  const Eigen::MatrixBase<B>& b) {
  using S = typename A::Scalar;
  using Out = Eigen::Matrix<S, A::RowsAtCompileTime, B::ColsAtCompileTime>;
  static_assert(std::is_same_v<S, typename B::Scalar>, "fw::mul: one scalar");
  constexpr int kInner = static_cast<int>(A::ColsAtCompileTime);
  static_assert(kInner == static_cast<int>(B::RowsAtCompileTime) && kInner != Eigen::Dynamic,
                "fw::mul: fixed, matching inner dimensions");
  if constexpr (is_fixed<S>::value && kInner == 2) {
    // Operands that are expressions (a sum of products, say) are evaluated once, as Eigen's
    // own product would; plain matrices and transposes of them are read in place.
    const typename Eigen::internal::nested_eval<A, static_cast<int>(B::ColsAtCompileTime)>::type ae(a.derived());
    const typename Eigen::internal::nested_eval<B, static_cast<int>(A::RowsAtCompileTime)>::type be(b.derived());
    Out r;  // every entry assigned below
    for (Eigen::Index i = 0; i < r.rows(); ++i) {
      for (Eigen::Index j = 0; j < r.cols(); ++j) r(i, j) = exact_sum2(ae(i, 0), be(0, j), ae(i, 1), be(1, j));
    }
    return r;
  } else {
    return Out(a * b);
  }
}

/// u . v of two fixed-size vectors: for fw::Fixed of size 2 summed exactly and rounded once
/// (as fw::mul), otherwise Eigen's dot (the same bits).
template <typename A, typename B>
typename A::Scalar dot(const Eigen::MatrixBase<A>& u, const Eigen::MatrixBase<B>& v) {
  using S = typename A::Scalar;
  if constexpr (is_fixed<S>::value && static_cast<int>(A::SizeAtCompileTime) == 2) {
    return exact_sum2(S(u(0)), S(v(0)), S(u(1)), S(v(1)));
  } else {
    return u.dot(v);
  }
}

/// ||v||^2 of a fixed-size vector (fw::dot(v, v)).
template <typename A>
typename A::Scalar squared_norm(const Eigen::MatrixBase<A>& v) {
  using S = typename A::Scalar;
  if constexpr (is_fixed<S>::value && static_cast<int>(A::SizeAtCompileTime) == 2) {
    return dot(v, v);
  } else {
    return v.squaredNorm();
  }
}

/// Inverse of a 2x2 matrix; returns false (and leaves `out` untouched) when
/// |det| <= min_abs_det. PX4-style: failure is a status, never garbage.
template <typename S>
bool inverse2(const Mat2<S>& a, Mat2<S>& out, S min_abs_det) {
  S det;
  if constexpr (is_fixed<S>::value) {
    det = exact_sum2(a(0, 0), a(1, 1), S(-a(0, 1)), a(1, 0));
  } else {
    det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  }
  if (!(fw::abs(det) > min_abs_det)) return false;
  const S inv = S(1) / det;
  out(0, 0) = a(1, 1) * inv;
  out(0, 1) = -a(0, 1) * inv;
  out(1, 0) = -a(1, 0) * inv;
  out(1, 1) = a(0, 0) * inv;
  return true;
}

/// Skew-symmetric cross-product matrix S(y) with S(y) x = y × x (thesis 4.3).
template <typename S>
Mat3<S> skew(const Vec3<S>& y) {
  Mat3<S> m;
  m << S(0), -y(2), y(1),
       y(2), S(0), -y(0),
       -y(1), y(0), S(0);
  return m;
}

}  // namespace fw
