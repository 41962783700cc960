// Helpers of the robot unit tests: a deterministic generator (no <random>: the same source
// runs under QEMU) and central finite differences.
#pragma once

#include <cstdint>

#include "fw/control/robot/two_link_model.hpp"
#include "fw/core/eigen.hpp"

namespace robot_test {

class Lcg {
 public:
  explicit Lcg(std::uint32_t seed) : s_(seed) {}
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) {
    s_ = s_ * 1664525U + 1013904223U;
    return lo + (hi - lo) * (static_cast<double>(s_ >> 8) / 16777216.0);
  }

 private:
  std::uint32_t s_;
};

/// True parameters used by the unit tests (the plant's defaults, docs/robot.md).
inline fw::robot::Theta<double> theta_true() {
  fw::robot::Theta<double> t;
  t << 1.851374, 0.46872, 0.2516, 6.8, 3.8;
  return t;
}

inline double max_abs(const fw::Mat2<double>& m) { return m.cwiseAbs().maxCoeff(); }
inline double max_abs(const fw::Vec2<double>& v) { return v.cwiseAbs().maxCoeff(); }

}  // namespace robot_test
