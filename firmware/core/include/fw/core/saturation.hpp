// Saturation and rate limiting. NaN never passes: a NaN input maps to the
// supplied safe value (default 0), so a poisoned computation cannot reach an actuator.
#pragma once

#include "fw/core/eigen.hpp"

namespace fw {

/// Clamp x to [lo, hi]. NaN maps to `nan_value` (itself clamped).
template <typename S>
S saturate(S x, S lo, S hi, S nan_value = S(0)) {
  if (!fw::isfinite(x)) {
    // +/-Inf saturate to the matching bound; NaN goes to the safe value.
    if (x > S(0)) return hi;
    if (x < S(0)) return lo;
    x = nan_value;
  }
  if (x < lo) return lo;
  if (x > hi) return hi;
  return x;
}

/// Symmetric clamp to [-limit, limit].
template <typename S>
S saturate(S x, S limit) {
  return saturate(x, -limit, limit);
}

/// Element-wise symmetric clamp; returns true when any element was limited or non-finite.
template <typename S, int N>
bool saturate(Vec<S, N>& v, const Vec<S, N>& limit) {
  bool hit = false;
  for (int i = 0; i < N; ++i) {
    const S before = v(i);
    v(i) = saturate(before, -limit(i), limit(i));
    if (!(v(i) == before)) hit = true;
  }
  return hit;
}

/// Limit the change from `previous` to at most max_rate*dt (both directions).
template <typename S>
S rate_limit(S target, S previous, S max_rate, S dt) {
  const S step = max_rate * dt;
  return saturate(target, previous - step, previous + step, previous);
}

}  // namespace fw
