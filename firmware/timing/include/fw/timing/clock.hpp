// The loop's time source, one interface for every platform:
//  host:   steady_clock / clock_gettime(CLOCK_MONOTONIC)     (fw/timing/host_clock.hpp)
//  target: DWT CYCCNT on real Cortex-M; SysTick under QEMU (-icount shift=0), where DWT
//          reads 0                                             (hal/board)
// Ticks are 32-bit and wrap; only differences of nearby readings are meaningful.
#pragma once

#include <cstdint>

namespace fw::timing {

/// Tick differences of a clock of fixed rate to nanoseconds (saturating at 2^32-1 ns), with the
/// rate's divisions done once: when the rate divides 1 GHz (1 GHz host clock, 25 MHz SysTick:
/// 40 ns/tick) a conversion is one 32x32->64 multiply; otherwise a 64-bit division
/// (__aeabi_uldivmod on Cortex-M, ~100+ instructions, measured in the target replay). A rate of
/// 0 converts as a rate of 1.
class TickScale {
 public:
  explicit constexpr TickScale(std::uint32_t ticks_per_second)
      : tps_(ticks_per_second != 0U ? ticks_per_second : 1U),
        ns_per_tick_(1000000000U % tps_ == 0U ? 1000000000U / tps_ : 0U) {}

  constexpr std::uint32_t to_ns(std::uint32_t ticks) const {
    const std::uint64_t ns = ns_per_tick_ != 0U ? static_cast<std::uint64_t>(ticks) * ns_per_tick_
                                                : static_cast<std::uint64_t>(ticks) * 1000000000ULL / tps_;
    return ns > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(ns);
  }

 private:
  std::uint32_t tps_;
  std::uint32_t ns_per_tick_;  ///< 1e9 / rate when the rate divides 1 GHz, else 0
};

class Clock {
 public:
  virtual std::uint32_t now() = 0;                      ///< free-running tick counter
  virtual std::uint32_t ticks_per_second() const = 0;   ///< constant for the clock's lifetime

  /// Tick difference to nanoseconds (TickScale of this clock's rate). A caller converting every
  /// period keeps the clock's TickScale instead (the rate is a constant of the clock).
  std::uint32_t to_ns(std::uint32_t ticks) const { return TickScale(ticks_per_second()).to_ns(ticks); }
  TickScale scale() const { return TickScale(ticks_per_second()); }

 protected:
  ~Clock() = default;
};

}  // namespace fw::timing
