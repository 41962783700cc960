// The loop's time source, one interface for every platform:
//  host:   steady_clock / clock_gettime(CLOCK_MONOTONIC)     (fw/timing/host_clock.hpp)
//  target: DWT CYCCNT on real Cortex-M; SysTick under QEMU (-icount shift=0), where DWT
//          reads 0                                             (hal/board)
// Ticks are 32-bit and wrap; only differences of nearby readings are meaningful.
#pragma once

#include <cstdint>

namespace fw::timing {

class Clock {
 public:
  virtual std::uint32_t now() = 0;                      ///< free-running tick counter
  virtual std::uint32_t ticks_per_second() const = 0;

  /// Tick difference to nanoseconds (64-bit intermediate, saturating at 2^32-1 ns).
  std::uint32_t to_ns(std::uint32_t ticks) const {
    const std::uint64_t ns = static_cast<std::uint64_t>(ticks) * 1000000000ULL / ticks_per_second();
    return ns > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(ns);
  }

 protected:
  ~Clock() = default;
};

}  // namespace fw::timing
