// Flash image of the UUV node on the realistic MCU budget (1 MiB flash, 192 KiB RAM), with the
// no-heap symbol check: UuvNode<S> (S = float; uuv_fixed_node_image on the Cortex-M3:
// S = fw::UuvFixed, the scaled fixed-point law of docs/fixed/uuv.md) run by fw::app::ControlLoop on board SysTick,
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

#ifndef UUV_IMAGE_SCALAR
#define UUV_IMAGE_SCALAR float
#endif

namespace {

#ifdef UUV_IMAGE_TRACK
// uuv_fixed_node_image: the 638 navigation words of a continuous host double run of the shipped
// uuv-track configuration (400 Hz, its gain caps): the contiguous first second (periods 0..400,
// the start-up transient with the largest demands; the table samples every 200th period after
// that). The node stamps its own period counter, so only a gap-free stretch is a valid input;
// the 16 cases of uuv_reference.hpp are out of time order, and the fixed-point law, sized for
// the scenario's ranges, rightly refuses the jumps between them as out-of-range demands.
struct Rec {
  std::int32_t period;
  std::int32_t p[3], v[3], w[3], q[4];
  std::int32_t thrust_dN, torque_cNm[3];
};
const Rec kTrack[] = {
#include "data/uuv_track.inc"
};
struct ReplayConfig {
  double period_s, g1_max, g2_max;
};
#define UUV_REPLAY_CONFIG(period, g1, g2) constexpr ReplayConfig kConfig{period, g1, g2};
#include "data/uuv_track.inc"
#undef UUV_REPLAY_CONFIG
constexpr std::uint32_t kRecords = sizeof(kTrack) / sizeof(kTrack[0]);

struct ReplayNav final : hal::NavSensor {
  hal::Sample<hal::NavState> read() override {
    const Rec& c = kTrack[k % kRecords];
    ++k;
#else
struct ReplayNav final : hal::NavSensor {
  hal::Sample<hal::NavState> read() override {
    const uuv_target::Case& c = uuv_target::kCasesTable[k % uuv_target::kCases];
    ++k;
#endif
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
  using S = UUV_IMAGE_SCALAR;
  // static storage: the node's size shows in .bss (the RAM figure), not on the stack
  fw::app::UuvNode<S>::Params params{};
#ifdef UUV_IMAGE_TRACK
  params.g1_max = S(kConfig.g1_max);
  params.g2_max = S(kConfig.g2_max);
  const double period_s = kConfig.period_s;
#else
  const double period_s = 1e-3;
#endif
  static fw::app::UuvNode<S> node(g_nav, g_thr, params, S(period_s), fw::uuv::SoftStartSine<S>{}, period_s);
  fw::app::LoopConfig lc;
  lc.step_budget_ns = 0xFFFFFFFFu;  // QEMU virtual time is not a deadline here
  static fw::app::ControlLoop<fw::app::UuvNode<S>> loop(node, clk, lc);
#ifdef UUV_IMAGE_TRACK
  std::uint32_t n = 0;
  while (n < kRecords && kTrack[n].period == static_cast<std::int32_t>(n)) loop.run_once(n++);
  write_uint("uuv fixed node image: contiguous periods replayed ", n);
  board::semihost_write("\n");
  if (n < 400U) board::semihost_exit(1);
#else
  for (std::uint32_t k = 0; k < 1600; ++k) loop.run_once(k);
#endif
  const auto& st = loop.stats(fw::app::kPhaseStep);
  write_uint("uuv node image: step max ", st.max());
  write_uint(" ns, mean ", static_cast<std::uint32_t>(st.mean()));
  write_uint(" ns (virtual; = instructions), safe periods ", loop.safe_periods());
  write_uint(", limit violations ", g_thr.violations);
  board::semihost_write("\n");
  board::semihost_exit(loop.safe_periods() == 0U && g_thr.violations == 0U ? 0 : 1);
}
