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

  /// Tick difference to nanoseconds (saturating at 2^32-1 ns). When the tick rate divides
  /// 1 GHz (1 GHz host clock, 25 MHz SysTick: 40 ns/tick) this is one 32-bit divide and one
  /// 32x32->64 multiply; otherwise a 64-bit division (__aeabi_uldivmod on Cortex-M, ~100+
  /// instructions, measured in the target replay).
  std::uint32_t to_ns(std::uint32_t ticks) const {
    const std::uint32_t tps = ticks_per_second();
    std::uint64_t ns;
    if (tps != 0U && 1000000000U % tps == 0U) {
      ns = static_cast<std::uint64_t>(ticks) * (1000000000U / tps);
    } else {
      ns = static_cast<std::uint64_t>(ticks) * 1000000000ULL / (tps != 0U ? tps : 1U);
    }
    return ns > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(ns);
  }

 protected:
  ~Clock() = default;
};

}  // namespace fw::timing
