// K-filter identity (3.17)-(3.18), structural da2d/d(.) vs finite differences, heap-free
// step, float vs double, trivially copyable state.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>

#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/control/wing/adaptive_backstepping_reference.hpp"
#include "fw/control/wing/flutter_controller.hpp"
#include "fw/core/fixed_formats.hpp"
#include "wing_plant.hpp"

using namespace fw::wing;
using fw::Mat4;
using fw::Vec4;

static_assert(std::is_trivially_copyable_v<FlutterController<float>::State>, "State must be trivially copyable");
static_assert(std::is_trivially_copyable_v<FlutterController<double>::State>, "State must be trivially copyable");
static_assert(KFilterBank<float>::kStates == 80, "4 + 64 + 12 filter states");

// With the true theta, beta: xhat = xi0 + sum theta_j Xi_j + sum beta_i v_i converges to x,
// and xtilde follows e^{A0 t} xtilde(0) (3.18). Physical plant, nonlinear, with a flap input.
// U = 12 m/s (below the divergence speed, so the open-loop run stays smooth: the identity is
// exact in continuous time and the FOH discretisation error grows with the signal's frequency
// content; at U = 20 the open-loop motion leaves 0.1 rad within a second).
TEST(WingKFilters, FilterIdentityExponentialConvergence) {
  const double U = 12.0, dt = 1e-3;
  sim::wing::PlantConfig pc;
  pc.U = U;
  pc.servo = true;  // continuous flap angle (a ZOH flap would violate the FOH assumption)
  sim::wing::WingPlant plant(pc);
  const auto of = derive_output_feedback(pc.wing, U);
  KFilterBank<double>::Design d;
  d.k = kfilter_gain_for_pole(-8.0);
  d.dt = dt;
  KFilterBank<double> kf(d);
  KFilterBank<double>::State s;
  const Mat4<double> A0 = kfilter_a0(d.k);
  Vec4<double> xt0 = Vec4<double>::Zero();
  double worst_dev = 0.0, xt_end = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    const double beta = 0.03 * std::sin(2.0 * k * dt) + 0.02 * std::cos(11.0 * k * dt);
    hal::WingActuatorMsg m;
    m.flap_cmd_urad = static_cast<std::int32_t>(std::lround(beta * 1e6));
    plant.actuate(m);
    const auto& z = plant.z();
    kf.step(s, z[1], U * U * z[4]);  // true (unquantised) y and flap angle
    Vec4<double> zz;
    zz << z[0], z[1], z[2], z[3];
    const Vec4<double> xhat = KFilterBank<double>::estimate(KFilterBank<double>::bank(s), of.theta, of.B);
    const Vec4<double> xt = of.T * zz - xhat;
    if (k == 0) xt0 = xt;
    const Vec4<double> pred = expm<4>(Mat4<double>(A0 * (k * dt))) * xt0;
    worst_dev = std::max(worst_dev, (xt - pred).norm() / xt0.norm());
    xt_end = xt.norm();
    plant.advance(dt);
  }
  EXPECT_GT(xt0.norm(), 1.0);  // filters start at 0, x(0) = T z(0) != 0
  // measured: worst deviation 0.9 % of |xtilde(0)|, |xtilde(3 s)| / |xtilde(0)| = 1.0e-3: the
  // decay follows e^{A0 t} (poles -8) down to the first-order-hold discretisation floor of the
  // 1 kHz filters (~2e-4 of |x|, from the y^k inputs' curvature between samples).
  EXPECT_LT(worst_dev, 0.02) << "xtilde deviates from e^{A0 t} xtilde(0)";
  EXPECT_LT(xt_end / xt0.norm(), 2e-3) << "no exponential convergence after 3 s";
}

// da2d/d(.) (structural, a2d bilinear in w1 and theta0hat) vs central finite differences.
// (on the reference formulation, which carries a2d and its partials explicitly; the scaled
// implementation is proved equal to it in scaled_equivalence_test.cpp)
TEST(WingBackstepping, Alpha2dPartialsMatchFiniteDifferences) {
  using AB = ReferenceBackstepping<double>;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double cd1 = 5.1, yd = 0.01;
  for (int trial = 0; trial < 20; ++trial) {
    Alpha2dArgs<double> a;
    a.y = 0.2 * u(rng);
    a.xi0_2 = u(rng);
    for (int j = 0; j < kNumTheta; ++j) a.Xi_2(j) = u(rng) * std::pow(0.1, j / 3);
    a.v3_2 = u(rng);
    a.v4_2 = u(rng);
    for (int i = 0; i < kNumTheta0; ++i) a.th0(i) = 10.0 * u(rng) * std::pow(10.0, i / 4);
    const auto g = AB::alpha2d_grad(a, cd1, yd);
    auto fd = [&](auto&& poke, double step) {
      Alpha2dArgs<double> p = a, m = a;
      poke(p, step);
      poke(m, -step);
      return (AB::alpha2d(p, cd1, yd) - AB::alpha2d(m, cd1, yd)) / (2 * step);
    };
    auto near = [](double x, double ref) { return std::fabs(x - ref) <= 1e-6 * (1.0 + std::fabs(ref)); };
    EXPECT_TRUE(near(g.y, fd([](auto& p, double h) { p.y += h; }, 1e-3)));
    EXPECT_TRUE(near(g.xi0_2, fd([](auto& p, double h) { p.xi0_2 += h; }, 1e-3)));
    EXPECT_TRUE(near(g.v3_2, fd([](auto& p, double h) { p.v3_2 += h; }, 1e-3)));
    EXPECT_TRUE(near(g.v4_2, fd([](auto& p, double h) { p.v4_2 += h; }, 1e-3)));
    for (int j = 0; j < kNumTheta; ++j) {
      EXPECT_TRUE(near(g.Xi_2(j), fd([j](auto& p, double h) { p.Xi_2(j) += h; }, 1e-3))) << j;
    }
    for (int i = 0; i < kNumTheta0; ++i) {
      EXPECT_TRUE(near(g.th0(i), fd([i](auto& p, double h) { p.th0(i) += h; }, 1e-3))) << i;
    }
  }
}

namespace {
template <typename S>
typename FlutterController<S>::Input input_at(int k) {
  typename FlutterController<S>::Input in;
  const double t = k * 1e-3;
  in.y = S(0.1 * std::exp(-0.5 * t) * std::cos(9.0 * t));
  in.beta = S(0.02 * std::sin(5.0 * t));
  in.beta_dot = S(0.1 * std::cos(5.0 * t));
  in.control_on = true;
  return in;
}
FlutterParams params20() {
  FlutterParams p;
  p.ab.U = 20.0;
  p.act.p1 = 140.0;
  p.act.p2 = 10000.0;
  return p;
}
}  // namespace

TEST(WingController, StepDoesNotAllocate) {
  FlutterController<double> cd(params20());
  FlutterController<float> cf(params20());
  Eigen::internal::set_is_malloc_allowed(false);
  bool ok = true;
  for (int k = 0; k < 200; ++k) {
    ok = ok && cd.step(input_at<double>(k)).status == fw::StepStatus::kOk;
    ok = ok && cf.step(input_at<float>(k)).status == fw::StepStatus::kOk;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(ok);
}

// float follows the double reference on the same input sequence.
TEST(WingController, FloatTracksDouble) {
  FlutterController<double> cd(params20());
  FlutterController<float> cf(params20());
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const auto od = cd.step(input_at<double>(k));
    const auto of = cf.step(input_at<float>(k));
    ASSERT_TRUE(od.status == fw::StepStatus::kOk && of.status == fw::StepStatus::kOk);
    worst = std::max(worst, std::fabs(od.beta_d - static_cast<double>(of.beta_d)));
    scale = std::max(scale, std::fabs(od.beta_d));
  }
  EXPECT_GT(scale, 1e-3);
  EXPECT_LT(worst, 1e-3 * scale) << "worst |beta_d float - double| = " << worst;
}

TEST(WingController, NonFiniteInputIsRejected) {
  FlutterController<double> c(params20());
  auto in = input_at<double>(0);
  in.y = std::nan("");
  EXPECT_FALSE(c.step(in).status == fw::StepStatus::kOk);
}

TEST(WingController, LyapunovPSolvesLyapunovEquation) {
  const Mat4<double> A0 = kfilter_a0(kfilter_gain_for_pole(-8.0));
  const Mat4<double> P = AdaptiveBackstepping<double>::lyapunov_p(A0);
  EXPECT_LT((P * A0 + A0.transpose() * P + Mat4<double>::Identity()).norm(), 1e-9);
  EXPECT_GT(P.llt().info() == Eigen::Success ? 1 : 0, 0);
}

// WingNode in fw::app::ControlLoop: output while the pitch sensor is fresh, flap neutral (the
// safe command) once it is missing for max_bad_periods, and an out-of-range pitch is a failed
// step (safe this period).
namespace {
struct FakePitch final : hal::PitchSensor {
  hal::Sample<std::int32_t> s{};
  hal::Sample<std::int32_t> read() override { return s; }
};
struct FakeFlap final : hal::FlapActuator {
  std::int32_t cmd = 12345;
  hal::Status command(std::int32_t a) override {
    cmd = a;
    return hal::Status::kOk;
  }
  hal::Sample<hal::FlapState> read() override {
    hal::Sample<hal::FlapState> s;
    s.status = hal::Status::kOk;
    return s;
  }
};
struct ZeroClock final : fw::timing::Clock {
  std::uint32_t now() override { return 0U; }
  std::uint32_t ticks_per_second() const override { return 1000000000U; }
};
}  // namespace

TEST(WingNode, SafeStateIsFlapNeutral) {
  FakePitch pitch;
  FakeFlap flap;
  ZeroClock clock;
  using Node = fw::app::WingNode<float>;
  Node node(pitch, flap, params20());
  fw::app::ControlLoop<Node> loop(node, clock);
  pitch.s.status = hal::Status::kOk;
  pitch.s.value = 100000;  // 0.1 rad
  auto rep = loop.run_once(0);
  EXPECT_FALSE(rep.safe);
  EXPECT_NE(flap.cmd, 0);  // the controller acts on 0.1 rad
  pitch.s.status = hal::Status::kStale;
  for (std::uint32_t k = 1; k <= 3; ++k) rep = loop.run_once(k);
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, fw::app::SafeReason::kSensorStale);
  EXPECT_EQ(flap.cmd, 0);
  pitch.s.status = hal::Status::kOk;
  pitch.s.value = 2000000;  // 2 rad: out of range -> failed step -> safe
  rep = loop.run_once(4);
  EXPECT_EQ(rep.reason, fw::app::SafeReason::kStepFailed);
  EXPECT_EQ(flap.cmd, 0);
  pitch.s.value = 50000;
  rep = loop.run_once(5);
  EXPECT_FALSE(rep.safe);
}

// ScaledKFilterBank::step(from, to): advancing into a second buffer (as the double-buffered
// AdaptiveBackstepping does) writes every field of `to` and gives the same bits as the in-place
// step, whatever `to` held before.
template <typename S>
void filter_step_into_second_buffer_equals_in_place() {
  using Bank = ScaledKFilterBank<S>;
  double c[kNumFilters];
  for (int i = 0; i < kNumFilters; ++i) c[i] = std::ldexp(1.0, (i % 7) - 3);  // 1/8 .. 8
  Bank bank;
  bank.configure(typename Bank::Design{}, c);
  typename Bank::State in_place{}, buf[2]{};
  int cur = 0;
  for (int k = 0; k < 300; ++k) {
    const S y = S(0.3 * std::sin(0.05 * k)), u = S(40.0 * std::cos(0.03 * k));
    bank.step(in_place, y, u);
    typename Bank::State& to = buf[cur ^ 1];
    for (S& v : to.F) v = std::numeric_limits<S>::quiet_NaN();  // stale contents must not leak
    for (S& v : to.h_prev) v = std::numeric_limits<S>::quiet_NaN();
    to.y_prev = std::numeric_limits<S>::quiet_NaN();
    to.primed = false;
    bank.step(buf[cur], to, y, u);
    cur ^= 1;
    ASSERT_EQ(std::memcmp(in_place.F, buf[cur].F, sizeof in_place.F), 0) << k;
    ASSERT_EQ(std::memcmp(in_place.h_prev, buf[cur].h_prev, sizeof in_place.h_prev), 0) << k;
    ASSERT_EQ(std::memcmp(&in_place.y_prev, &buf[cur].y_prev, sizeof(S)), 0) << k;
    ASSERT_EQ(in_place.primed, buf[cur].primed) << k;
  }
}
TEST(WingKFilters, StepIntoSecondBufferEqualsInPlace) {
  filter_step_into_second_buffer_equals_in_place<double>();
  filter_step_into_second_buffer_equals_in_place<float>();
}

// The double-buffered backstepping: undo_step() right after an accepted step returns the
// state to the bytes it had before the step, and only once.
TEST(WingBackstepping, UndoStepReturnsToTheStateBeforeTheStep) {
  AdaptiveBackstepping<double> a;
  typename AdaptiveBackstepping<double>::Input in;
  for (int k = 0; k < 40; ++k) {
    in.y = 0.05 * std::sin(0.04 * k);
    in.u_beta = 10.0 * std::cos(0.02 * k);
    ASSERT_EQ(a.step(in).status, fw::StepStatus::kOk);
  }
  const AdaptiveBackstepping<double>::State before = a.state();
  ASSERT_EQ(a.step(in).status, fw::StepStatus::kOk);
  ASSERT_NE(std::memcmp(&before, &a.state(), sizeof before), 0);
  EXPECT_TRUE(a.undo_step());
  EXPECT_EQ(std::memcmp(&before, &a.state(), sizeof before), 0);
  EXPECT_FALSE(a.undo_step()) << "a second undo must change nothing";
  EXPECT_EQ(std::memcmp(&before, &a.state(), sizeof before), 0);
  a.set_state(before);
  EXPECT_FALSE(a.undo_step()) << "no undo after set_state";
}

// ScaledGain / PowGain apply a power-of-two-scaled constant as one multiply in float/double:
// bit-identical to the mantissa-and-shift form the fixed-point build uses.
TEST(WingScaledGain, OneMultiplyEqualsMantissaAndShiftInFloat) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ex(-20.0, 8.0), xs(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double c = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, ex(rng) / 4.0);
    const auto g = ScaledGain<float>::make(c);
    const float x = static_cast<float>(xs(rng) * 1e3);
    const float ref = g.scaled ? (x * g.mant) * g.unscale : x * g.mant;
    const float one = g.apply(x);
    ASSERT_EQ(std::memcmp(&ref, &one, sizeof ref), 0) << c << " " << x;
    for (unsigned k = 1; k <= 5; ++k) {
      const auto p = PowGain<float>::make(c, k);
      const float y = static_cast<float>(xs(rng) * 0.5);
      float r = 0.0f;
      if (p.large) {
        const float v = p.g * y;
        r = v;
        for (unsigned j = 1; j < k; ++j) r = r * v;
        if (p.negative) r = -r;
      } else {
        r = p.small.mant * y;
        for (unsigned j = 1; j < k; ++j) r = r * y;
        if (p.small.scaled) r = r * p.small.unscale;
      }
      const float got = p.apply(y);
      ASSERT_EQ(std::memcmp(&r, &got, sizeof r), 0) << c << " k=" << k << " y=" << y;
    }
  }
}

// In fixed point a gain |c| < 1/2 from make_one_product is applied as round(x c_Q0.32 / 2^32),
// c_Q0.32 = round(c 2^32): equal to that integer formula for any x in the format, and within
// 1/2 LSB + |x| 2^-33 (the constant's rounding) of the exact x c. A gain |c| >= 1/2 is the one
// product x mant; make() keeps the two products (x mant) 2^-m.
TEST(WingScaledGain, FixedAppliesSmallGainsAsOneQ32Product) {
  using Fx = fw::WingFixed;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ex(-20.0, 8.0);
  double worst_excess = -1.0;
  long small = 0;
  for (int i = 0; i < 20000; ++i) {
    const double c = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, ex(rng) / 4.0);
    const auto g = ScaledGain<Fx>::make_one_product(c, i % 4 == 0 ? 16 : 14);
    ASSERT_FALSE(ScaledGain<Fx>::make(c, 14).q32) << "make() keeps the two products";
    const auto xr = static_cast<std::int32_t>(static_cast<std::int64_t>(rng() >> 33) - (std::int64_t{1} << 30));
    const Fx x = Fx::from_raw(i % 3 == 0 ? xr : xr / 4096);
    const Fx got = g.apply(x);
    if (!g.scaled) {
      ASSERT_EQ(got.raw(), (x * g.mant).raw()) << c;
      continue;
    }
    ++small;
    const std::int64_t k = std::llround(c * 4294967296.0);
    ASSERT_TRUE(g.q32);
    ASSERT_EQ(g.c, k) << c;
    ASSERT_EQ(got.raw(), (static_cast<std::int64_t>(x.raw()) * k + (std::int64_t{1} << 31)) >> 32) << c << " " << x.raw();
    const double exact_lsb = static_cast<double>(x.raw()) * c;  // x c in LSB
    const double bound = 0.5 + std::fabs(static_cast<double>(x.raw())) * std::pow(2.0, -33) + 1e-6;
    worst_excess = std::max(worst_excess, std::fabs(got.raw() - exact_lsb) - bound);
  }
  std::printf("[scaled-gain] %ld small gains: max error - bound %.3g LSB (<= 0)\n", small, worst_excess);
  EXPECT_GT(small, 5000);
  EXPECT_LE(worst_excess, 0.0);
}
