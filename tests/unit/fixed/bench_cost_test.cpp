// Step cost of the wing and UUV controllers in the target's scalar: fixed point
// (fw::WingFixed, fw::UuvFixed) on mps2-an385 / Cortex-M3, float on mps2-an386 / Cortex-M4F,
// instructions per step from SysTick under QEMU -icount (board/clocks.hpp). Inputs are
// synthetic but in the scenarios' ranges (a decaying 7 Hz pitch oscillation; the UUV's
// thesis start attitude and reference). The fixed-point wing and UUV controllers do NOT
// regulate (docs/fixed_point.md): the figures are the cost of the step, and the number of
// saturations seen is printed with them so the reader knows which paths ran.
// On the host the same source only checks that the steps run and stay finite in float.
#include <cmath>
#include <cstdint>

#include "fw/control/uuv/robust_tracking.hpp"  // first (Dual overloads)
#include "fw/control/wing/flutter_controller.hpp"
#include "fwtest/fwtest.hpp"
#ifdef FWTEST_TARGET
#include "board/clocks.hpp"
#endif

#ifndef WING_SCALAR
#define WING_SCALAR float
#endif
#ifndef UUV_SCALAR
#define UUV_SCALAR float
#endif

namespace {

struct Cost {
  std::uint32_t max = 0;
  std::uint64_t sum = 0;
  std::uint32_t n = 0;
  std::uint32_t not_ok = 0;
};

#ifdef FWTEST_TARGET
std::uint32_t g_overhead = 0;
void calibrate() {
  board::systick_start();
  g_overhead = 0xFFFFFFFFU;
  for (int i = 0; i < 50; ++i) {
    const std::uint32_t a = board::systick_raw();
    const std::uint32_t b = board::systick_raw();
    const std::uint32_t d = board::systick_elapsed(a, b);
    if (d < g_overhead) g_overhead = d;
  }
}
#endif

void print(const char* name, const Cost& c) {
#ifdef FWTEST_TARGET
  fwtest::write("[fixed-cost-step] ");
  fwtest::write(name);
  fwtest::write(" steps ");
  fwtest::write_int(c.n);
  fwtest::write(" insn/step max ");
  fwtest::write_int(c.max);
  fwtest::write(" mean ");
  fwtest::write_int(static_cast<long long>(c.sum / (c.n == 0 ? 1U : c.n)));
  fwtest::write(" not-ok steps ");
  fwtest::write_int(c.not_ok);
  fwtest::write(" saturations ");
  fwtest::write_int(fw::fixed_saturation_count());
  fwtest::write("\n");
#else
  (void)name;
  (void)c;
#endif
}

// The controllers are large (the wing's 80 filter states and its 4x20 bank): static storage.
fw::wing::FlutterController<WING_SCALAR> g_wing;
fw::uuv::RobustTracking<UUV_SCALAR> g_uuv;

}  // namespace

TEST(FixedStepCost, Wing) {
  using S = WING_SCALAR;
  fw::fixed_reset_saturation_count();
#ifdef FWTEST_TARGET
  calibrate();
#endif
  Cost c;
  for (int k = 0; k < 500; ++k) {
    const double t = 1e-3 * k;
    typename fw::wing::FlutterController<S>::Input in;
    in.y = S(0.1 * std::exp(-0.5 * t) * std::cos(44.0 * t));
    in.beta = S(0.0);
    in.beta_dot = S(0.0);
#ifdef FWTEST_TARGET
    const std::uint32_t a = board::systick_raw();
#endif
    const auto o = g_wing.step(in);
#ifdef FWTEST_TARGET
    const std::uint32_t d = board::systick_elapsed(a, board::systick_raw());
    const std::uint32_t insn = (d > g_overhead ? d - g_overhead : 0U) * board::kInsnPerSysTick;
    if (insn > c.max) c.max = insn;
    c.sum += insn;
#endif
    if (o.status != fw::StepStatus::kOk) ++c.not_ok;
    ++c.n;
  }
  print("wing", c);
  EXPECT_EQ(c.n, 500U);
#ifndef FWTEST_TARGET
  EXPECT_EQ(c.not_ok, 0U);  // float on the host: every step valid
#endif
}

TEST(FixedStepCost, Uuv) {
  using S = UUV_SCALAR;
  fw::fixed_reset_saturation_count();
#ifdef FWTEST_TARGET
  calibrate();
#endif
  Cost c;
  fw::uuv::SoftStartSine<S> traj;
  for (int k = 0; k < 500; ++k) {
    typename fw::uuv::RobustTracking<S>::Input in;
    in.q = fw::Quat<S>::from(S(0.9486), S(0.1826), S(0.1826), S(0.1826));
    in.p << S(0.001), S(-0.002), S(0.0015);
    in.v << S(0.01), S(0.0), S(0.0);
    in.w << S(0.0), S(0.01), S(-0.01);
    in.ref = traj.at(S(0.001) * S(k));
#ifdef FWTEST_TARGET
    const std::uint32_t a = board::systick_raw();
#endif
    const auto o = g_uuv.step(in);
#ifdef FWTEST_TARGET
    const std::uint32_t d = board::systick_elapsed(a, board::systick_raw());
    const std::uint32_t insn = (d > g_overhead ? d - g_overhead : 0U) * board::kInsnPerSysTick;
    if (insn > c.max) c.max = insn;
    c.sum += insn;
#endif
    if (o.status != fw::StepStatus::kOk) ++c.not_ok;
    ++c.n;
  }
  print("uuv", c);
  EXPECT_EQ(c.n, 500U);
#ifndef FWTEST_TARGET
  EXPECT_EQ(c.not_ok, 0U);
#endif
}
