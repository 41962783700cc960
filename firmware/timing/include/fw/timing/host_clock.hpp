// Host clock: std::chrono::steady_clock in nanoseconds (32-bit wrap is fine for deltas).
#pragma once

#include <chrono>

#include "fw/timing/clock.hpp"

namespace fw::timing {

class HostClock final : public Clock {
 public:
  std::uint32_t now() override {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count();
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(ns));
  }
  std::uint32_t ticks_per_second() const override { return 1000000000U; }
};

/// A clock that never advances (deterministic lockstep traces; timing figures all 0).
class NullClock final : public Clock {
 public:
  std::uint32_t now() override { return 0U; }
  std::uint32_t ticks_per_second() const override { return 1000000000U; }
};

}  // namespace fw::timing
