// FlutterController<float> on the target, compared with the host double reference
// (wing_reference.inc, provenance: tests/unit/wing/target_reference_test.cpp). Tolerance:
// on the host the float controller tracks the double one on this sequence within 1e-3 of
// max |beta_d| (WingController.FloatTracksDouble); 2e-3 here.
#include "board/clocks.hpp"
#include "fwtest/fwtest.hpp"
#include "wing_reference_inputs.hpp"

namespace {
const double kRef[wing_ref::kNumRef][2] = {
#include "wing_reference.inc"
};
}  // namespace

TEST(WingTarget, FloatStepMatchesHostDoubleReference) {
  fw::wing::FlutterController<float> c(wing_ref::params());  // init: design in double, cast once
  double scale = 0.0;
  for (const auto& r : kRef) scale = scale < (r[0] < 0 ? -r[0] : r[0]) ? (r[0] < 0 ? -r[0] : r[0]) : scale;
  ASSERT_GT(scale, 1e-3);
  int n = 0;
  board::systick_start();
  std::uint32_t max_ticks = 0;
  unsigned long long sum_ticks = 0;
  for (int k = 0; k < wing_ref::kSteps; ++k) {
    const auto in = wing_ref::input_at<float>(k);
    const std::uint32_t t0 = board::systick_raw();
    const auto o = c.step(in);
    const std::uint32_t dt_ticks = board::systick_elapsed(t0, board::systick_raw());
    if (dt_ticks > max_ticks) max_ticks = dt_ticks;
    sum_ticks += dt_ticks;
    ASSERT_TRUE(o.status == fw::StepStatus::kOk);
    if ((k + 1) % wing_ref::kEvery == 0) {
      EXPECT_NEAR(static_cast<double>(o.beta_d), kRef[n][0], 2e-3 * scale);
      EXPECT_NEAR(static_cast<double>(o.flap_cmd), kRef[n][1], 2e-3 * scale + 1e-4);
      ++n;
    }
  }
  EXPECT_EQ(n, wing_ref::kNumRef);
  // instructions per step under QEMU -icount (40 instructions per SysTick tick, calibrated by
  // tests/target/common/systick_calibration_test.cpp); budget: the loop's 500 us step budget at
  // an 168 MHz M4F, taking one instruction as one cycle (QEMU models no cycles)
  const unsigned long long max_insn = static_cast<unsigned long long>(max_ticks) * board::kInsnPerSysTick;
  fwtest::write("wing step instructions: max ");
  fwtest::write_int(static_cast<long long>(max_insn));
  fwtest::write(", mean ");
  fwtest::write_int(static_cast<long long>(sum_ticks * board::kInsnPerSysTick / wing_ref::kSteps));
  fwtest::write("\n");
#if defined(__ARM_FP)
  EXPECT_LT(max_insn, 84000ULL);
#else
  // Cortex-M3 (no FPU): this float step runs on soft-float emulation, which is not how the M3
  // is meant to run (fixed point); the count is reported above, not held to the
  // M4F budget.
#endif
}
