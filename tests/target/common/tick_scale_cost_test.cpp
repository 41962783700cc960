// Instructions per tick-to-nanosecond conversion (fw::timing::TickScale::to_ns) on the target,
// at the rates the loop runs with: SysTick's 25 MHz under QEMU (divides 1 GHz) and the DWT cycle
// counter at 168 MHz (STM32F4 core clock, does not divide 1 GHz), where the loop converts its
// four phase times every period. Counted with SysTick under -icount shift=0 (one tick = 40
// instructions, systick_calibration_test): kN conversions of varying tick counts, minus the
// same loop without the conversion. The results are checked against the formula too.
#include <cstdint>

#include "board/clocks.hpp"
#include "fw/timing/clock.hpp"
#include "fwtest/fwtest.hpp"

namespace {

constexpr std::uint32_t kN = 4000U;
volatile std::uint32_t g_sink;

// The scale is read through a volatile pointer in every iteration, so that the compiler can
// neither fold the rate into the loop nor hoist the scale's test out of it (the control loop
// converts four phase times a period from its TickScale member, read at run time).
template <bool kConvert>
__attribute__((noinline)) std::uint32_t ticks_of_loop(const fw::timing::TickScale* volatile scale_ptr) {
  const std::uint32_t a = board::systick_raw();
  std::uint32_t x = 12345U, acc = 0U;
  for (std::uint32_t i = 0; i < kN; ++i) {
    x = x * 1664525U + 1013904223U;
    if (kConvert) {
      const fw::timing::TickScale* scale = scale_ptr;
      acc += scale->to_ns(x >> 4U);
    } else {
      const fw::timing::TickScale* scale = scale_ptr;  // the same volatile load, no conversion
      acc += (x >> 4U) + (scale != nullptr ? 0U : 1U);
    }
  }
  const std::uint32_t b = board::systick_raw();
  g_sink = acc;
  return board::systick_elapsed(a, b);
}

std::uint32_t instructions_per_conversion(std::uint32_t hz) {
  board::systick_start();
  const fw::timing::TickScale scale(hz);
  const std::uint32_t with = ticks_of_loop<true>(&scale);
  const std::uint32_t without = ticks_of_loop<false>(&scale);
  const std::uint32_t insn = (with - without) * board::kInsnPerSysTick / kN;
  fwtest::write("[tick-scale] rate ");
  fwtest::write_int(static_cast<int>(hz));
  fwtest::write(" Hz: ");
  fwtest::write_int(static_cast<int>(insn));
  fwtest::write(" instructions per conversion\n");
  return insn;
}

}  // namespace

TEST(TickScaleCost, ConversionIsAFewInstructionsAtEveryRate) {
  const std::uint32_t rates[] = {25000000U, 168000000U};
  const std::uint32_t ticks[] = {0U, 1U, 167999999U, 4294967295U};
  for (const std::uint32_t hz : rates) {
    const fw::timing::TickScale scale(hz);
    for (const std::uint32_t t : ticks) {
      const std::uint64_t exact = static_cast<std::uint64_t>(t) * 1000000000ULL / hz;
      EXPECT_EQ(scale.to_ns(t), exact > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(exact));
    }
    // Two UMULLs for the fraction, one for the integer part, the saturation test and the
    // loads: a bound well below one 64-bit division (__aeabi_uldivmod).
    EXPECT_LE(instructions_per_conversion(hz), 24U);
  }
}
