// Wing node replay bench, the pattern of bench_robot_test.cpp: the sensor words of a
// host double closed loop (wing_replay_u20.inc, wing_replay_u15_lco.inc, generated and checked
// by fixed_wing_replay_test) go through fw::app::WingNode<S>::step (range checks, conversions,
// FlutterController: K-filters, adaptive backstepping, flap actuator control, travel limit),
// and its flap command words are compared with the double node's. Dual test:
//  - host: S = fw::WingFixed and S = float;
//  - target: S = BENCH_SCALAR (fw::WingFixed on mps2-an385 / Cortex-M3, float on mps2-an386 /
//    Cortex-M4F), plus instructions per step from SysTick under QEMU -icount shift=0
//    (1 tick = 40 instructions; the clock-read overhead is subtracted).
// Output line: [wing-bench] <scenario> <scalar> steps N insn/step max M mean A
//              max|d flap| D urad failed F saturations X sizeof(node) B
#include <cstdint>
#include <cstdio>
#include <new>
#include <type_traits>

#include "fw/app/wing_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "fwtest/fwtest.hpp"
#include "wing_bench_config.hpp"
#ifdef FWTEST_TARGET
#include "board/clocks.hpp"
#endif

#ifndef BENCH_SCALAR
#define BENCH_SCALAR fw::WingFixed
#endif

namespace {

struct Rec {
  std::int32_t pitch, angle, rate, on, cmd;
};
const Rec kU20[] = {
#include "wing_replay_u20.inc"
};
const Rec kLco[] = {
#include "wing_replay_u15_lco.inc"
};
static_assert(sizeof(kU20) / sizeof(kU20[0]) == WING_U20_PERIODS, "table length");
static_assert(sizeof(kLco) / sizeof(kLco[0]) == WING_LCO_PERIODS, "table length");

struct Pitch final : hal::PitchSensor {
  hal::Sample<std::int32_t> s{};
  hal::Sample<std::int32_t> read() override { return s; }
};
struct Flap final : hal::FlapActuator {
  hal::Sample<hal::FlapState> s{};
  hal::Status command(std::int32_t) override { return hal::Status::kOk; }
  hal::Sample<hal::FlapState> read() override { return s; }
};

/// The scenarios' controller parameters (sim_host/scenarios/wing make_config; design model =
/// plant model, servo p1/p2 of the plant, travel 0.26 rad).
fw::wing::FlutterParams params(double U) {
  fw::wing::FlutterParams p;
  p.ab.U = U;
  p.ab.dt = 1e-3;
  p.act.p1 = 140.0;
  p.act.p2 = 10000.0;
  p.travel = 0.26;
  return p;
}

struct Result {
  std::int32_t maxdiff = 0;
  std::uint32_t max_at = 0;
  std::uint32_t failed_steps = 0;
  std::uint32_t insn_max = 0;
  std::uint64_t insn_sum = 0;
  std::uint32_t steps = 0;
  std::uint32_t node_bytes = 0;
  std::uint32_t saturations = 0;
};

template <typename S>
const char* sname() {
  if constexpr (std::is_same_v<S, float>) return "float";
  else if constexpr (std::is_same_v<S, double>) return "double";
  else return "fixed";
}

void print(const char* scen, const char* scalar, const Result& r) {
#ifdef FWTEST_TARGET
  fwtest::write("[wing-bench] ");
  fwtest::write(scen);
  fwtest::write(" ");
  fwtest::write(scalar);
  fwtest::write(" steps ");
  fwtest::write_int(r.steps);
  fwtest::write(" insn/step max ");
  fwtest::write_int(r.insn_max);
  fwtest::write(" mean ");
  fwtest::write_int(static_cast<long long>(r.insn_sum / (r.steps == 0 ? 1U : r.steps)));
  fwtest::write(" max|d flap| ");
  fwtest::write_int(r.maxdiff);
  fwtest::write(" urad at row ");
  fwtest::write_int(r.max_at);
  fwtest::write(" failed ");
  fwtest::write_int(r.failed_steps);
  fwtest::write(" saturations ");
  fwtest::write_int(r.saturations);
  fwtest::write(" sizeof(node) ");
  fwtest::write_int(r.node_bytes);
  fwtest::write("\n");
#else
  std::printf("[wing-bench] %s %s steps %u max|d flap| %d urad at row %u failed %u saturations %u sizeof(node) %u\n",
              scen, scalar, r.steps, r.maxdiff, r.max_at, r.failed_steps, r.saturations, r.node_bytes);
#endif
}

template <typename S, std::size_t N>
Result replay(const Rec (&rec)[N], double U, std::size_t compare_from) {
  Pitch pitch;
  Flap flap;
  using Node = fw::app::WingNode<S>;
  alignas(Node) static unsigned char storage[sizeof(Node)];
  auto* node = new (storage) Node(pitch, flap, params(U));  // placement: no heap
  Result r;
  r.node_bytes = static_cast<std::uint32_t>(sizeof(Node));
  fw::fixed_reset_saturation_count();
#ifdef FWTEST_TARGET
  board::systick_start();
  std::uint32_t overhead = 0xFFFFFFFFU;
  for (int i = 0; i < 50; ++i) {
    const std::uint32_t a = board::systick_raw();
    const std::uint32_t b = board::systick_raw();
    const std::uint32_t d = board::systick_elapsed(a, b);
    if (d < overhead) overhead = d;
  }
#endif
  for (std::size_t k = 0; k < N; ++k) {
    typename Node::Measurement m;
    m.pitch.value = rec[k].pitch;
    m.pitch.status = hal::Status::kOk;
    m.flap.value.angle_urad = rec[k].angle;
    m.flap.value.rate_10urad_s = rec[k].rate;
    m.flap.status = hal::Status::kOk;
    node->set_control_enabled(rec[k].on != 0);
    typename Node::Command cmd{};
#ifdef FWTEST_TARGET
    const std::uint32_t a = board::systick_raw();
#endif
    const bool ok = node->step(m, cmd);
#ifdef FWTEST_TARGET
    const std::uint32_t b = board::systick_raw();
    const std::uint32_t ticks = board::systick_elapsed(a, b);
    const std::uint32_t insn = (ticks > overhead ? ticks - overhead : 0U) * board::kInsnPerSysTick;
    if (insn > r.insn_max) r.insn_max = insn;
    r.insn_sum += insn;
#endif
    if (!ok) {
      ++r.failed_steps;
      cmd = node->safe_command();
    }
    if (k >= compare_from) {
      const std::int32_t d = cmd.flap_urad > rec[k].cmd ? cmd.flap_urad - rec[k].cmd : rec[k].cmd - cmd.flap_urad;
      if (d > r.maxdiff) {
        r.maxdiff = d;
        r.max_at = static_cast<std::uint32_t>(k);
      }
    }
    ++r.steps;
  }
  r.saturations = fw::fixed_saturation_count();
  node->~Node();
  return r;
}

}  // namespace

// Bounds: the measured open-loop deviation with margin (docs/fixed/wing.md); before the scaled
// reformulation the fixed node saturated from the first period (flap command 0.29 rad off).
TEST(WingBench, U20Replay) {
  const Result r = replay<BENCH_SCALAR>(kU20, 20.0, 0);
  print("wing-u20", sname<BENCH_SCALAR>(), r);
  EXPECT_EQ(r.failed_steps, 0U);
  EXPECT_EQ(r.saturations, 0U);
  EXPECT_LE(r.maxdiff, WING_BENCH_U20_MAX_URAD);
#ifndef FWTEST_TARGET
  const Result f = replay<float>(kU20, 20.0, 0);
  print("wing-u20", "float", f);
  EXPECT_EQ(f.failed_steps, 0U);
  EXPECT_LE(f.maxdiff, 200);
#endif
}

TEST(WingBench, U15LcoSwitchOnReplay) {
  const Result r = replay<BENCH_SCALAR>(kLco, 15.0, WING_LCO_COMPARE_FROM);
  print("wing-u15-lco", sname<BENCH_SCALAR>(), r);
  EXPECT_EQ(r.failed_steps, 0U);
  EXPECT_EQ(r.saturations, 0U);
  EXPECT_LE(r.maxdiff, WING_BENCH_LCO_MAX_URAD);
#ifndef FWTEST_TARGET
  const Result f = replay<float>(kLco, 15.0, WING_LCO_COMPARE_FROM);
  print("wing-u15-lco", "float", f);
  EXPECT_EQ(f.failed_steps, 0U);
#endif
}
