// UUV node replay bench: the navigation words of a host double uuv-track run
// (data/uuv_track.inc, tests/unit/fixed/uuv_make_replay.py) go through
// fw::app::UuvNode<S>::step, and its command words are compared with the double node's.
// Dual test, as the robot bench (bench_robot_test.cpp):
//  - host: S = fw::UuvFixed (the scaled law, docs/fixed/uuv.md) and S = float, open-loop
//    deviation from double (same words, so the difference is the arithmetic alone); the
//    stored double words are checked against UuvNode<double> on the same words;
//  - target: S = BENCH_SCALAR (fw::UuvFixed on mps2-an385 / Cortex-M3, float on
//    mps2-an386 / Cortex-M4F), plus instructions per step from SysTick under QEMU -icount
//    (1 tick = 40 instructions, board/clocks.hpp; the clock-read overhead is subtracted).
// Output line: [fixed-bench] uuv-track <scalar> steps N insn/step max M mean A
//              max|d u1| a dN max|d u2| b cN m (...)
#include <cstdint>
#include <cstdio>
#include <new>
#include <type_traits>

#include "fw/app/uuv_node.hpp"
#include "fwtest/fwtest.hpp"
#ifdef FWTEST_TARGET
#include "board/clocks.hpp"
#endif

#ifndef BENCH_SCALAR
#define BENCH_SCALAR fw::UuvFixed
#endif
// Gates: the measured figures (docs/fixed/uuv.md) with margin. Arithmetic only (the double
// law on exactly the fixed node's inputs): measured 9 dN and 1.37e6 cN m (13.7 kN m, during a
// flip at 400 Hz, where one 1e-6 m/s of velocity is ~1e3 N m of torque). Full comparison (the
// node's input conversion + arithmetic, same words): measured 69 dN and 6.8e6 cN m (68 kN m,
// one record of a flip). Through the physical Input of one Q18.13 scalar the node was
// 17 346 dN and 2.76e7 cN m off: these gates fail on it.
#define UUV_BENCH_MAX_ARITH_DU1 50
#define UUV_BENCH_MAX_ARITH_DU2 3000000
#define UUV_BENCH_MAX_DU1 200
#define UUV_BENCH_MAX_DU2 10000000

namespace {

struct Rec {
  std::int32_t period;
  std::int32_t p[3], v[3], w[3], q[4];
  std::int32_t thrust_dN, torque_cNm[3];
};
const Rec kTrack[] = {
#include "data/uuv_track.inc"
};
constexpr std::size_t kN = sizeof(kTrack) / sizeof(kTrack[0]);
// The recorded run's loop period and robust-gain caps (the node must be configured as the
// recording node was, or the "double" reference would not be the double node's output).
struct ReplayConfig {
  double period_s, g1_max, g2_max;
};
#define UUV_REPLAY_CONFIG(period, g1, g2) constexpr ReplayConfig kConfig{period, g1, g2};
#include "data/uuv_track.inc"
#undef UUV_REPLAY_CONFIG

struct NullNav final : hal::NavSensor {
  hal::Sample<hal::NavState> read() override { return hal::Sample<hal::NavState>{}; }
};
struct NullThr final : hal::Thrusters {
  hal::Status write(const hal::ThrustCommand&) override { return hal::Status::kOk; }
};

struct Result {
  std::int32_t max_du1 = 0;    ///< dN
  std::int32_t max_du2 = 0;    ///< cN m, any axis
  std::int32_t max_du2_small = 0;  ///< cN m, records where the double torque is unsaturated
  std::int32_t at_u2 = -1;     ///< period of max_du2
  std::int32_t ref_u2 = 0;     ///< the double torque there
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

void print(const char* scalar, const Result& r) {
#ifdef FWTEST_TARGET
  fwtest::write("[fixed-bench] uuv-track ");
  fwtest::write(scalar);
  fwtest::write(" steps ");
  fwtest::write_int(r.steps);
  fwtest::write(" insn/step max ");
  fwtest::write_int(r.insn_max);
  fwtest::write(" mean ");
  fwtest::write_int(static_cast<long long>(r.insn_sum / (r.steps == 0 ? 1U : r.steps)));
  fwtest::write(" max|d u1| ");
  fwtest::write_int(r.max_du1);
  fwtest::write(" dN max|d u2| ");
  fwtest::write_int(r.max_du2);
  fwtest::write(" cN m failed ");
  fwtest::write_int(r.failed_steps);
  fwtest::write(" sizeof(node) ");
  fwtest::write_int(r.node_bytes);
  fwtest::write("\n");
#else
  std::printf("[fixed-bench] uuv-track %s steps %u max|d u1| %d dN max|d u2| %d cN m (period %d, double %d cN m); "
              "unsaturated records %d cN m; failed %u sizeof(node) %u\n",
              scalar, r.steps, r.max_du1, r.max_du2, r.at_u2, r.ref_u2, r.max_du2_small, r.failed_steps,
              r.node_bytes);
#endif
}

std::int32_t absdiff(std::int32_t a, std::int32_t b) { return a > b ? a - b : b - a; }

template <typename S>
Result replay() {
  NullNav nav;
  NullThr thr;
  using Node = fw::app::UuvNode<S>;
  alignas(Node) static unsigned char storage[sizeof(Node)];
  typename Node::Params params;
  params.g1_max = S(kConfig.g1_max);
  params.g2_max = S(kConfig.g2_max);
  auto* node = new (storage) Node(nav, thr, params, kConfig.period_s);
  Result r;
  r.node_bytes = static_cast<std::uint32_t>(sizeof(Node));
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
  for (std::size_t k = 0; k < kN; ++k) {
    const Rec& e = kTrack[k];
    typename Node::Measurement m;
    for (int i = 0; i < 3; ++i) {
      m.nav.p[i] = e.p[i];
      m.nav.v[i] = e.v[i];
      m.nav.w[i] = e.w[i];
    }
    for (int i = 0; i < 4; ++i) m.nav.q[i] = e.q[i];
    m.period = static_cast<std::uint32_t>(e.period);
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
    const std::int32_t du1 = absdiff(cmd.thrust_dN, e.thrust_dN);
    if (du1 > r.max_du1) r.max_du1 = du1;
    for (int i = 0; i < 3; ++i) {
      const std::int32_t d = absdiff(cmd.torque_cNm[i], e.torque_cNm[i]);
      if (d > r.max_du2) {
        r.max_du2 = d;
        r.at_u2 = e.period;
        r.ref_u2 = e.torque_cNm[i];
      }
      const bool sat = e.torque_cNm[i] >= 20000000 || e.torque_cNm[i] <= -20000000;
      if (!sat && d > r.max_du2_small) r.max_du2_small = d;
    }
    ++r.steps;
  }
  node->~Node();
  return r;
}

#ifndef FWTEST_TARGET
/// The arithmetic alone: the double law on exactly the inputs the fixed-point node's
/// controller sees (navigation words converted to the scaled law's units and p_d from
/// SoftStartSineFixed, as UuvNode<fw::UuvFixed> does, then divided back by the powers of two),
/// against the fixed-point node's words. Separates the fixed-point arithmetic of the scaled
/// law from the quantisation of its inputs.
Result replay_double_on_fixed_inputs() {
  using F = fw::UuvFixed;
  using Ctl = fw::uuv::RobustTracking<double>;
  using Scale = fw::uuv::RobustTracking<F>::Scale;
  NullNav nav;
  NullThr thr;
  typename fw::app::UuvNode<F>::Params pf;
  pf.g1_max = F(kConfig.g1_max);
  pf.g2_max = F(kConfig.g2_max);
  fw::app::UuvNode<F> node(nav, thr, pf, kConfig.period_s);
  Ctl::Params pd;
  pd.g1_max = kConfig.g1_max;
  pd.g2_max = kConfig.g2_max;
  pd.dt = kConfig.period_s;
  Ctl ctl(pd);
  const fw::uuv::SoftStartSineFixed<20> traj(fw::uuv::SoftStartSine<double>{}, kConfig.period_s);
  constexpr double ks = Scale::kSig;
  constexpr double kq = Scale::kQ;
  constexpr double kr = ks / 1048576.0;  // Q11.20 word -> kSig units
  auto h = [](std::int32_t n, double unit, double k) {
    return static_cast<double>(fw::from_lsb<F>(n, k * unit)) / k;
  };
  Result r;
  for (std::size_t k = 0; k < kN; ++k) {
    const Rec& e = kTrack[k];
    typename fw::app::UuvNode<F>::Measurement m;
    Ctl::Input in;
    for (int i = 0; i < 3; ++i) {
      m.nav.p[i] = e.p[i];
      m.nav.v[i] = e.v[i];
      m.nav.w[i] = e.w[i];
      in.p(i) = h(e.p[i], hal::units::kPositionPerLsb, ks);
      in.v(i) = h(e.v[i], hal::units::kVelocityPerLsb, ks);
      in.w(i) = h(e.w[i], hal::units::kAngularRatePerLsb, 1.0);
    }
    for (int i = 0; i < 4; ++i) m.nav.q[i] = e.q[i];
    in.q = fw::Quat<double>::from(h(e.q[0], hal::units::kQuatPerLsb, kq), h(e.q[1], hal::units::kQuatPerLsb, kq),
                                  h(e.q[2], hal::units::kQuatPerLsb, kq), h(e.q[3], hal::units::kQuatPerLsb, kq));
    const auto rf = traj.at(static_cast<std::uint32_t>(e.period));
    for (int i = 0; i < 3; ++i) {
      in.ref.pd(i) = static_cast<double>(fw::from_lsb<F>(rf.pd(i).raw(), kr)) / ks;
      in.ref.pd1(i) = static_cast<double>(fw::from_lsb<F>(rf.pd1(i).raw(), kr)) / ks;
      in.ref.pd2(i) = static_cast<double>(fw::from_lsb<F>(rf.pd2(i).raw(), kr)) / ks;
      in.ref.pd3(i) = static_cast<double>(fw::from_lsb<F>(rf.pd3(i).raw(), kr)) / ks;
    }
    m.period = static_cast<std::uint32_t>(e.period);
    hal::ThrustCommand cmd{};
    if (!node.step(m, cmd)) ++r.failed_steps;
    const Ctl::Output o = ctl.step(in);
    if (o.status != fw::StepStatus::kOk) ++r.failed_steps;
    const std::int32_t du1 = absdiff(cmd.thrust_dN, fw::to_lsb<double>(o.u1, hal::units::kThrustPerLsb));
    if (du1 > r.max_du1) r.max_du1 = du1;
    for (int i = 0; i < 3; ++i) {
      const std::int32_t ref = fw::to_lsb<double>(o.u2(i), hal::units::kBodyTorquePerLsb);
      const std::int32_t d = absdiff(cmd.torque_cNm[i], ref);
      if (d > r.max_du2) {
        r.max_du2 = d;
        r.at_u2 = e.period;
        r.ref_u2 = ref;
      }
      const bool sat = ref >= 20000000 || ref <= -20000000;
      if (!sat && d > r.max_du2_small) r.max_du2_small = d;
    }
    ++r.steps;
  }
  return r;
}
#endif

}  // namespace

// Bounds: the measured open-loop deviation with margin (docs/fixed/uuv.md); the unscaled law
// in fixed point (every step refused, or 1e5 N m off) and a lost LSB scale fail them.
TEST(FixedBench, UuvTrackReplay) {
  const Result r = replay<BENCH_SCALAR>();
  print(sname<BENCH_SCALAR>(), r);
  EXPECT_EQ(r.steps, static_cast<std::uint32_t>(kN));
  EXPECT_EQ(r.failed_steps, 0U);
  if constexpr (std::is_same_v<BENCH_SCALAR, float>) {
    EXPECT_LE(r.max_du1, 20);
  } else {
    EXPECT_LE(r.max_du1, UUV_BENCH_MAX_DU1);
    EXPECT_LE(r.max_du2_small, UUV_BENCH_MAX_DU2);
  }
#ifndef FWTEST_TARGET
  // The table is the double node's output on its own words (so the comparison is open loop).
  const Result d = replay<double>();
  print("double", d);
  EXPECT_EQ(d.failed_steps, 0U);
  EXPECT_LE(d.max_du1, 1);
  EXPECT_LE(d.max_du2, 1);
  const Result f = replay<float>();
  print("float", f);
  EXPECT_EQ(f.failed_steps, 0U);
  const Result a = replay_double_on_fixed_inputs();
  print("fixed-vs-double-on-Q-inputs", a);
  EXPECT_EQ(a.failed_steps, 0U);
  EXPECT_LE(a.max_du1, UUV_BENCH_MAX_ARITH_DU1);
  EXPECT_LE(a.max_du2_small, UUV_BENCH_MAX_ARITH_DU2);
#endif
}
