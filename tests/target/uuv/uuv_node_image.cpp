// Flash image of the UUV node (float) on the realistic MCU budget (1 MiB flash, 192 KiB RAM),
// with the no-heap symbol check: UuvNode<float> run by fw::app::ControlLoop on board SysTick,
// its navigation sensor replaying the 16 recorded messages of the thesis run
// (uuv_reference.hpp) for 1600 periods, the thrusters checking every command against the
// actuator limits. Prints the step phase (controller + conversions) in virtual ns, which is
// guest instructions under qemu-run.sh's -icount shift=0. Exits 0 if no period was safe and
// every command was within the limits.
#include <cstdint>

#include "board/clocks.hpp"
#include "board/semihosting.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "uuv_reference.hpp"

namespace {

struct ReplayNav final : hal::NavSensor {
  hal::Sample<hal::NavState> read() override {
    const uuv_target::Case& c = uuv_target::kCasesTable[k % uuv_target::kCases];
    ++k;
    hal::Sample<hal::NavState> s;
    for (int j = 0; j < 3; ++j) {
      s.value.p[j] = c.p[j];
      s.value.v[j] = c.v[j];
      s.value.w[j] = c.w[j];
    }
    for (int j = 0; j < 4; ++j) s.value.q[j] = c.q[j];
    s.status = hal::Status::kOk;
    return s;
  }
  std::uint32_t k = 0;
};

struct CheckedThrusters final : hal::Thrusters {
  hal::Status write(const hal::ThrustCommand& c) override {
    if (c.thrust_dN > 20000 || c.thrust_dN < -20000) ++violations;
    for (int i = 0; i < 3; ++i) {
      if (c.torque_cNm[i] > 20000000 || c.torque_cNm[i] < -20000000) ++violations;
    }
    return hal::Status::kOk;
  }
  std::uint32_t violations = 0;
};

ReplayNav g_nav;
CheckedThrusters g_thr;

void write_uint(const char* label, std::uint32_t v) {
  char buf[16];
  int n = 0;
  char tmp[12];
  do {
    tmp[n++] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0U && n < 11);
  int i = 0;
  while (n > 0) buf[i++] = tmp[--n];
  buf[i] = '\0';
  board::semihost_write(label);
  board::semihost_write(buf);
}

}  // namespace

int main() {
  board::SysTickClock clk;
  fw::app::UuvNode<float> node(g_nav, g_thr, fw::app::UuvNode<float>::Params{}, 1e-3f,
                               fw::uuv::SoftStartSine<float>{}, 1e-3);
  fw::app::LoopConfig lc;
  lc.step_budget_ns = 0xFFFFFFFFu;  // QEMU virtual time is not a deadline here
  fw::app::ControlLoop<fw::app::UuvNode<float>> loop(node, clk, lc);
  for (std::uint32_t k = 0; k < 1600; ++k) loop.run_once(k);
  const auto& st = loop.stats(fw::app::kPhaseStep);
  write_uint("uuv node image: step max ", st.max());
  write_uint(" ns, mean ", static_cast<std::uint32_t>(st.mean()));
  write_uint(" ns (virtual; = instructions), safe periods ", loop.safe_periods());
  write_uint(", limit violations ", g_thr.violations);
  board::semihost_write("\n");
  board::semihost_exit(loop.safe_periods() == 0U && g_thr.violations == 0U ? 0 : 1);
}
