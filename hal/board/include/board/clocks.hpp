// Board clocks behind fw::timing::Clock, and the instruction counter of the target replay.
//
//  SysTickClock  SysTick (SYST_CVR) on the processor clock. On QEMU mps2-an385/an386 the
//                processor clock is the 25 MHz board clock, so one SysTick tick is 40 ns of
//                virtual time; under `-icount shift=0` (1 instruction = 1 ns) one tick is
//                exactly kInsnPerSysTick = 40 guest instructions. This is proven, not assumed,
//                by tests/target/common/systick_calibration_test.cpp (blocks of a known
//                instruction count). QEMU models no pipeline, wait states or cycles: the count
//                is of instructions, not cycles.
//  DwtClock      DWT CYCCNT, the real Cortex-M3/M4 cycle counter (reads 0 under QEMU).
//
// SysTick is a 24-bit down-counter; SysTickClock extends it to a 32-bit up-counter in software
// and must be read at least once every 2^24 ticks (0.67 s at 25 MHz), which every 1 kHz loop does.
#pragma once

#include <cstdint>

#include "fw/timing/clock.hpp"

namespace board {

namespace reg {
inline volatile std::uint32_t& at(std::uintptr_t a) { return *reinterpret_cast<volatile std::uint32_t*>(a); }
constexpr std::uintptr_t kSystCsr = 0xE000E010u;
constexpr std::uintptr_t kSystRvr = 0xE000E014u;
constexpr std::uintptr_t kSystCvr = 0xE000E018u;
constexpr std::uintptr_t kDemcr = 0xE000EDFCu;
constexpr std::uintptr_t kDwtCtrl = 0xE0001000u;
constexpr std::uintptr_t kDwtCyccnt = 0xE0001004u;
}  // namespace reg

constexpr std::uint32_t kSysTickHz = 25000000u;        ///< QEMU mps2 processor clock
constexpr std::uint32_t kInsnPerSysTick = 40u;         ///< under -icount shift=0 (1 insn = 1 ns)
constexpr std::uint32_t kSysTickMask = 0x00FFFFFFu;

/// Start SysTick free-running on the processor clock, no interrupt, reload 2^24-1.
inline void systick_start() {
  reg::at(reg::kSystCsr) = 0u;
  reg::at(reg::kSystRvr) = kSysTickMask;
  reg::at(reg::kSystCvr) = 0u;                 // any write clears the counter
  reg::at(reg::kSystCsr) = (1u << 2) | 1u;     // CLKSOURCE = processor clock, ENABLE
}

/// Raw 24-bit down-counter value.
inline std::uint32_t systick_raw() { return reg::at(reg::kSystCvr) & kSysTickMask; }

/// Ticks elapsed between two raw readings (one wrap at most).
inline std::uint32_t systick_elapsed(std::uint32_t earlier, std::uint32_t later) {
  return (earlier - later) & kSysTickMask;
}

class SysTickClock final : public fw::timing::Clock {
 public:
  SysTickClock() {
    systick_start();
    last_ = systick_raw();
  }
  std::uint32_t now() override {
    const std::uint32_t v = systick_raw();
    acc_ += systick_elapsed(last_, v);
    last_ = v;
    return acc_;
  }
  std::uint32_t ticks_per_second() const override { return kSysTickHz; }

 private:
  std::uint32_t last_ = 0u;
  std::uint32_t acc_ = 0u;
};

/// DWT CYCCNT: cycles of the real core (ticks_per_second = the core clock you run it at).
class DwtClock final : public fw::timing::Clock {
 public:
  explicit DwtClock(std::uint32_t core_hz = 168000000u) : hz_(core_hz) {
    reg::at(reg::kDemcr) = reg::at(reg::kDemcr) | (1u << 24);  // TRCENA
    reg::at(reg::kDwtCyccnt) = 0u;
    reg::at(reg::kDwtCtrl) = reg::at(reg::kDwtCtrl) | 1u;      // CYCCNTENA
  }
  std::uint32_t now() override { return reg::at(reg::kDwtCyccnt); }
  std::uint32_t ticks_per_second() const override { return hz_; }

 private:
  std::uint32_t hz_;
};

}  // namespace board
