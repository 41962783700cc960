// The loop's time source, one interface for every platform:
//  host:   steady_clock / clock_gettime(CLOCK_MONOTONIC)     (fw/timing/host_clock.hpp)
//  target: DWT CYCCNT on real Cortex-M; SysTick under QEMU (-icount shift=0), where DWT
//          reads 0                                             (hal/board)
// Ticks are 32-bit and wrap; only differences of nearby readings are meaningful.
#pragma once

#include <cstdint>

namespace fw::timing {

/// Tick differences of a clock of fixed rate r to nanoseconds, min(floor(t 1e9 / r), 2^32 - 1),
/// exact for every tick count t and rate, with every division done once at construction.
/// Write 1e9 / r = q + m / r (q, m integers, m < r): floor(t 1e9 / r) = t q + floor(t m / r), and
/// floor(t m / r) is the high word of t times frac_ = ceil(2^64 m / r) (a 32 x 64 -> 96-bit
/// product: two UMULLs on Cortex-M). Exact: frac_ / 2^64 exceeds m / r by e < 2^-64, so
/// t m / r + t e differs from t m / r by less than 2^-32, below the 1 / r gap from the fraction
/// of t m / r (at most (r - 1) / r) to the next integer, for every t < 2^32 and r < 2^32.
/// When r divides 1 GHz (the host's 1 GHz clock, SysTick's 25 MHz) m = 0, frac_ = 0 and the
/// conversion is the one multiply t q; at 168 MHz (DWT on an STM32F4) it is a few instructions
/// more instead of a 64-bit division (tests/target/common/tick_scale_cost_test.cpp).
/// A rate of 0 converts as a rate of 1.
class TickScale {
 public:
  explicit constexpr TickScale(std::uint32_t ticks_per_second)
      : TickScale(Rate{ticks_per_second != 0U ? ticks_per_second : 1U}) {}

  constexpr std::uint32_t to_ns(std::uint32_t ticks) const {
    const std::uint64_t t = ticks;
    std::uint64_t ns = t * q_;  // t q < 2^32 1e9 < 2^62: no overflow
    if (frac_ != 0U) {
      // + floor(t frac_ / 2^64), from the two 32 x 32 products of t with frac_'s words.
      const std::uint64_t lo = t * static_cast<std::uint32_t>(frac_);
      const std::uint64_t hi = t * static_cast<std::uint32_t>(frac_ >> 32U);
      ns += (hi + (lo >> 32U)) >> 32U;
    }
    return ns > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(ns);
  }

 private:
  struct Rate {
    std::uint32_t r;  ///< > 0
  };
  explicit constexpr TickScale(Rate rate)
      : q_(1000000000U / rate.r), frac_(ceil_frac64(1000000000U % rate.r, rate.r)) {}

  /// ceil(2^64 m / r) for m < r, by two 64 / 32 long-division steps (m 2^32 < 2^64). At most
  /// 2^64 - 1: 2^64 m / r <= 2^64 - 2^64 / r and 2^64 / r > 1.
  static constexpr std::uint64_t ceil_frac64(std::uint32_t m, std::uint32_t r) {
    const std::uint64_t n1 = static_cast<std::uint64_t>(m) << 32U;
    const std::uint64_t w1 = n1 / r;
    const std::uint64_t n0 = (n1 % r) << 32U;
    const std::uint64_t w0 = n0 / r;
    return ((w1 << 32U) | w0) + ((n0 % r) != 0U ? 1U : 0U);
  }

  std::uint32_t q_;     ///< floor(1e9 / rate)
  std::uint64_t frac_;  ///< ceil(2^64 (1e9 mod rate) / rate)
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
