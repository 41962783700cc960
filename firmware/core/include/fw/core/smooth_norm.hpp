// Smooth norms of the UUV controller (thesis 4.22):
//   ||y||_s = sqrt(y'y + eps)            (strictly positive, smooth)
//   ||y||_m = sqrt(y'y + eps) - sqrt(eps) (zero at y = 0, smooth, <= ||y||)
// and their gradients d||y||/dy = y / sqrt(y'y + eps) (same for both).
#pragma once

#include "fw/core/eigen.hpp"

namespace fw {

template <typename S, int N>
S norm_s(const Vec<S, N>& y, S eps) {
  return fw::sqrt(y.squaredNorm() + eps);
}

template <typename S, int N>
S norm_m(const Vec<S, N>& y, S eps) {
  return fw::sqrt(y.squaredNorm() + eps) - fw::sqrt(eps);
}

/// Gradient of both smooth norms with respect to y.
template <typename S, int N>
Vec<S, N> smooth_norm_gradient(const Vec<S, N>& y, S eps) {
  return y / fw::sqrt(y.squaredNorm() + eps);
}

/// Smooth scalar absolute value sqrt(x^2 + eps) - sqrt(eps).
template <typename S>
S smooth_abs(S x, S eps) {
  return fw::sqrt(x * x + eps) - fw::sqrt(eps);
}

}  // namespace fw
