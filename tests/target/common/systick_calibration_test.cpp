// Proof of the instruction-count resolution claimed for SysTick under QEMU -icount shift=0
// (hal/board/include/board/clocks.hpp): blocks of an exactly known number of guest
// instructions are timed by two SysTick reads inside one asm statement.
//  1. C = 40·m instructions read exactly m ticks, at every phase of the counter
//     (phase shifted by 0..79 leading nops)  -> one tick = 40 instructions, no jitter;
//  2. C = 40·m + r (0 < r < 40) reads m or m+1 ticks, and both occur as the phase moves
//     -> the resolution is one tick, a reading is floor or ceil of C/40;
//  3. a 4,000,001-instruction loop reads 100,000 ± 1 ticks -> the rate is 40 insn/tick to
//     better than 1e-5 over long intervals.
// QEMU counts instructions, not cycles: these are instruction counts.
#include <cstdint>

#include "board/clocks.hpp"
#include "fwtest/fwtest.hpp"

namespace {

// (Blocks stay below ~1,500 nops so the literal pool stays in range of the ldr.)
// Between the two `ldr` of SYST_CVR exactly N + 1 instructions retire (N nops + the first ldr).
template <int N>
__attribute__((noinline)) std::uint32_t ticks_of_block(int phase) {
  volatile std::uint32_t* cvr = reinterpret_cast<volatile std::uint32_t*>(board::reg::kSystCvr);
  for (int i = 0; i < phase; ++i) __asm volatile("nop");
  std::uint32_t a = 0, b = 0;
  __asm volatile(
      "ldr %0, [%2]\n"
      ".rept %c3\n nop\n .endr\n"
      "ldr %1, [%2]\n"
      : "=&r"(a), "=&r"(b)
      : "r"(cvr), "i"(N)
      : "memory");
  return board::systick_elapsed(a & board::kSysTickMask, b & board::kSysTickMask);
}

template <int N>
void check_block(const char* what) {
  constexpr std::uint32_t c = static_cast<std::uint32_t>(N) + 1u;  // instructions between reads
  constexpr std::uint32_t lo = c / board::kInsnPerSysTick;
  constexpr std::uint32_t hi = (c + board::kInsnPerSysTick - 1u) / board::kInsnPerSysTick;
  std::uint32_t seen_lo = 0, seen_hi = 0;
  for (int phase = 0; phase < 80; ++phase) {
    const std::uint32_t t = ticks_of_block<N>(phase);
    EXPECT_GE(t, lo) << what;
    EXPECT_LE(t, hi) << what;
    if (t == lo) ++seen_lo;
    if (t == hi) ++seen_hi;
  }
  constexpr std::uint32_t r = c % board::kInsnPerSysTick;
  if (lo == hi) {
    EXPECT_EQ(seen_lo, 80u) << what;
  } else if (r >= 8u && r <= 32u) {
    // The phase loop moves the start by a few instructions per step, so only remainders
    // well inside (0, 40) are sure to show both neighbours within 80 phases.
    // Both neighbours occur as the phase moves: the reading really is floor/ceil (one tick).
    EXPECT_GT(seen_lo, 0u) << what;
    EXPECT_GT(seen_hi, 0u) << what;
  }
}

}  // namespace

TEST(SysTickCalibration, MultiplesOf40InstructionsAreExact) {
  board::systick_start();
  check_block<39>("40 insns");
  check_block<79>("80 insns");
  check_block<399>("400 insns");
  check_block<1199>("1200 insns");
}

TEST(SysTickCalibration, ResolutionIsOneTickOf40Instructions) {
  board::systick_start();
  check_block<40>("41 insns");
  check_block<59>("60 insns");
  check_block<78>("79 insns");     // bounds only (remainder 39)
  check_block<1000>("1001 insns");  // bounds only (remainder 1)
  check_block<1019>("1020 insns");
}

TEST(SysTickCalibration, LongIntervalRateIs40InstructionsPerTick) {
  board::systick_start();
  volatile std::uint32_t* cvr = reinterpret_cast<volatile std::uint32_t*>(board::reg::kSystCvr);
  std::uint32_t a = 0, b = 0, n = 1000000u;
  // loop body: subs + bne + 2 nops = 4 instructions per iteration, 1e6 iterations;
  // plus the first ldr and the mov: 4,000,002 instructions between the reads.
  __asm volatile(
      "ldr %0, [%3]\n"
      "mov r3, %2\n"
      "1:\n nop\n nop\n subs r3, r3, #1\n bne 1b\n"
      "ldr %1, [%3]\n"
      : "=&r"(a), "=&r"(b)
      : "r"(n), "r"(cvr)
      : "r3", "cc", "memory");
  const std::uint32_t t = board::systick_elapsed(a & board::kSysTickMask, b & board::kSysTickMask);
  fwtest::write("long interval ticks: ");
  fwtest::write_int(t);
  fwtest::write("\n");
  EXPECT_GE(t, 100000u);
  EXPECT_LE(t, 100001u);
}

TEST(SysTickCalibration, ClockInterfaceAdvancesMonotonically) {
  board::SysTickClock clk;
  std::uint32_t prev = clk.now();
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t t = clk.now();
    EXPECT_GE(t, prev);
    EXPECT_LT(t - prev, 100u);
    prev = t;
  }
  EXPECT_EQ(clk.ticks_per_second(), board::kSysTickHz);
  EXPECT_EQ(clk.to_ns(25u), 1000u);
}
