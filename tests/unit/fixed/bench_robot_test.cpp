// Robot node replay bench: the encoder counts of a host double run (data/*.inc,
// tests/unit/fixed/make_replay.py) go through fw::app::RobotNode<S>::step, and its torque
// words are compared with the double controller's. Dual test:
//  - host: S = fw::RobotFixed and S = float, open-loop deviation from double (same inputs,
//    so the difference is the arithmetic alone, not a diverged closed loop);
//  - target: S = BENCH_SCALAR (fw::RobotFixed on mps2-an385 / Cortex-M3, float on
//    mps2-an386 / Cortex-M4F), plus instructions per step from SysTick under QEMU -icount
//    (1 tick = 40 instructions, board/clocks.hpp; the clock-read overhead is subtracted).
// Output line: [fixed-bench] <scenario> <scalar> steps N insn/step max M mean A
//              max|d tau| a b mN m  sizeof(node) B
#include <cstdint>
#include <cstdio>
#include <new>

#include "fw/app/robot_node.hpp"
#include "fwtest/fwtest.hpp"
#ifdef FWTEST_TARGET
#include "board/clocks.hpp"
#endif

#ifndef BENCH_SCALAR
#define BENCH_SCALAR fw::RobotFixed
#endif

namespace {

struct Rec {
  std::int32_t c1, c2, t1, t2;
};
const Rec kVfc[] = {
#include "data/robot_vfc.inc"
};
const Rec kNf[] = {
#include "data/robot_nf.inc"
};

struct Enc final : hal::Encoder {
  std::int32_t value = 0;
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = value;
    s.status = hal::Status::kOk;
    return s;
  }
};
struct Dac final : hal::MotorDac {
  std::int32_t value = 0;
  hal::Status write(std::int32_t v) override {
    value = v;
    return hal::Status::kOk;
  }
};

struct Result {
  std::int32_t maxdiff[2] = {0, 0};
  std::uint32_t max_at[2] = {0, 0};
  std::int32_t ref_at[2] = {0, 0};
  std::uint32_t failed_steps = 0;
  std::uint32_t insn_max = 0;
  std::uint64_t insn_sum = 0;
  std::uint32_t steps = 0;
  std::uint32_t node_bytes = 0;
};

template <typename S>
const char* sname() {
  if constexpr (std::is_same_v<S, float>) return "float";
  else if constexpr (std::is_same_v<S, double>) return "double";
  else return "fixed";
}

void print(const char* scen, const char* scalar, const Result& r) {
#ifdef FWTEST_TARGET
  fwtest::write("[fixed-bench] ");
  fwtest::write(scen);
  fwtest::write(" ");
  fwtest::write(scalar);
  fwtest::write(" steps ");
  fwtest::write_int(r.steps);
  fwtest::write(" insn/step max ");
  fwtest::write_int(r.insn_max);
  fwtest::write(" mean ");
  fwtest::write_int(static_cast<long long>(r.insn_sum / (r.steps == 0 ? 1U : r.steps)));
  fwtest::write(" max|d tau| ");
  fwtest::write_int(r.maxdiff[0]);
  fwtest::write(" ");
  fwtest::write_int(r.maxdiff[1]);
  fwtest::write(" mN m failed ");
  fwtest::write_int(r.failed_steps);
  fwtest::write(" sizeof(node) ");
  fwtest::write_int(r.node_bytes);
  fwtest::write("\n");
#else
  std::printf("[fixed-bench] %s %s steps %u max|d tau| %d %d mN m (at periods %u %u, double tau %d %d mN m) failed %u "
              "sizeof(node) %u\n",
              scen, scalar, r.steps, r.maxdiff[0], r.maxdiff[1], r.max_at[0], r.max_at[1], r.ref_at[0], r.ref_at[1],
              r.failed_steps, r.node_bytes);
#endif
}

template <typename S, std::size_t N>
Result replay(const Rec (&rec)[N], fw::app::RobotMode mode) {
  Enc e1, e2;
  Dac d1, d2;
  fw::app::RobotNodeConfig<S> cfg;
  cfg.mode = mode;
  alignas(fw::app::RobotNode<S>) static unsigned char storage[sizeof(fw::app::RobotNode<S>)];
  auto* node = new (storage) fw::app::RobotNode<S>(e1, e2, d1, d2, cfg);  // placement: no heap
  Result r;
  r.node_bytes = static_cast<std::uint32_t>(sizeof(fw::app::RobotNode<S>));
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
    typename fw::app::RobotNode<S>::Measurement m;
    m.counts[0] = rec[k].c1;
    m.counts[1] = rec[k].c2;
    typename fw::app::RobotNode<S>::Command cmd{};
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
    const std::int32_t ref[2] = {rec[k].t1, rec[k].t2};
    for (int i = 0; i < 2; ++i) {
      const std::int32_t d = cmd.torque_mNm[i] > ref[i] ? cmd.torque_mNm[i] - ref[i] : ref[i] - cmd.torque_mNm[i];
      if (d > r.maxdiff[i]) {
        r.maxdiff[i] = d;
        r.max_at[i] = static_cast<std::uint32_t>(k);
        r.ref_at[i] = ref[i];
      }
    }
    ++r.steps;
  }
  node->~RobotNode<S>();
  return r;
}

}  // namespace

// Bounds: the measured open-loop deviation with margin (docs/fixed_point.md); a fixed-point
// regression (a lost LSB scale, a saturation) moves these by orders of magnitude.
TEST(FixedBench, RobotVfcReplay) {
  const Result r = replay<BENCH_SCALAR>(kVfc, fw::app::RobotMode::kVelocityField);
  print("robot-vfc", sname<BENCH_SCALAR>(), r);
  EXPECT_EQ(r.failed_steps, 0U);
  EXPECT_LE(r.maxdiff[0], 150);  // measured 58 mN m (fixed), 1 (float)
  EXPECT_LE(r.maxdiff[1], 150);
#ifndef FWTEST_TARGET
  const Result f = replay<float>(kVfc, fw::app::RobotMode::kVelocityField);
  print("robot-vfc", "float", f);
  EXPECT_EQ(f.failed_steps, 0U);
#endif
}

TEST(FixedBench, RobotNfReplay) {
  const Result r = replay<BENCH_SCALAR>(kNf, fw::app::RobotMode::kNavigation);
  print("robot-nf", sname<BENCH_SCALAR>(), r);
  EXPECT_EQ(r.failed_steps, 0U);
  EXPECT_LE(r.maxdiff[0], 800);  // measured 508 mN m of 34.8 N m at period 36 (fixed), 1 (float)
  EXPECT_LE(r.maxdiff[1], 300);
#ifndef FWTEST_TARGET
  const Result f = replay<float>(kNf, fw::app::RobotMode::kNavigation);
  print("robot-nf", "float", f);
  EXPECT_EQ(f.failed_steps, 0U);
#endif
}
