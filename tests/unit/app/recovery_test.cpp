// Recovery of every controller after a failed step (robot VFC, robot NF, wing, UUV).
//  - Controller level (wing): a step whose result is non-finite commits nothing, so the next
//    steps are those of a controller that never saw the bad input; a state made non-finite
//    from outside is cleared by recover() (what WingNode::on_recover calls).
//  - Node + loop level (all four): a failed step is a safe period; the next period with
//    valid data calls on_recover and resumes, and from then on the commands equal those of a
//    twin node that skipped that period and was restarted through on_recover by hand: a
//    failed step costs exactly one period, never the rest of the run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "fw/app/loop.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/timing/host_clock.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- wing controller ------------------------------------------------------------------
template <typename S>
typename fw::wing::AdaptiveBackstepping<S>::Input wing_input(int k) {
  typename fw::wing::AdaptiveBackstepping<S>::Input in;
  const double t = k * 1e-3;
  in.y = S(0.05 * std::sin(2.0 * kPi * 5.0 * t));
  in.u_beta = S(400.0 * 0.02 * std::cos(2.0 * kPi * 3.0 * t));
  return in;
}

template <typename S>
bool same_state(const typename fw::wing::AdaptiveBackstepping<S>::State& a,
                const typename fw::wing::AdaptiveBackstepping<S>::State& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <typename S>
void wing_failed_step_commits_nothing(S huge) {
  using AB = fw::wing::AdaptiveBackstepping<S>;
  AB a, twin;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(a.step(wing_input<S>(k)).status == fw::StepStatus::kOk);
    ASSERT_TRUE(twin.step(wing_input<S>(k)).status == fw::StepStatus::kOk);
  }
  const typename AB::State before = a.state();
  typename AB::Input bad = wing_input<S>(300);
  bad.y = huge;  // finite, but the filters and regressors overflow
  EXPECT_FALSE(a.step(bad).status == fw::StepStatus::kOk);
  EXPECT_TRUE(same_state<S>(a.state(), before)) << "a failed step changed the state";
  for (int k = 301; k < 600; ++k) {
    const auto oa = a.step(wing_input<S>(k));
    const auto ot = twin.step(wing_input<S>(k));
    ASSERT_TRUE(oa.status == fw::StepStatus::kOk) << "no recovery at period " << k;
    ASSERT_TRUE(ot.status == fw::StepStatus::kOk);
  }
  // The twin saw period 300; a skipped it: their states differ by that one update only.
  const double d0 = (a.theta_bar0() - twin.theta_bar0()).norm();
  EXPECT_LT(d0, 1e-2);
  EXPECT_TRUE(std::isfinite(d0));
}

}  // namespace

TEST(WingRecovery, FailedStepCommitsNothingDouble) { wing_failed_step_commits_nothing<double>(1e300); }
TEST(WingRecovery, FailedStepCommitsNothingFloat) { wing_failed_step_commits_nothing<float>(1e30f); }

// A non-finite estimate put into the state from outside (a corrupted state): on_recover's
// controller recover() restarts the estimates, and the controller works again.
TEST(WingRecovery, RecoverClearsANonFiniteEstimate) {
  fw::wing::FlutterController<double> c;
  typename fw::wing::FlutterController<double>::Input in;
  in.y = 0.02;
  ASSERT_TRUE(c.step(in).status == fw::StepStatus::kOk);
  auto s = c.state();
  s.ab.thb0[3] = std::numeric_limits<double>::quiet_NaN();
  c.set_state(s);
  EXPECT_FALSE(c.step(in).status == fw::StepStatus::kOk);
  c.recover();
  const auto o = c.step(in);
  EXPECT_TRUE(o.status == fw::StepStatus::kOk);
  EXPECT_TRUE(std::isfinite(o.flap_cmd));
  EXPECT_TRUE(c.backstepping().theta_bar0().allFinite());
}

// ---- node + loop: one failed step, then the same as a twin restarted by hand -------------
namespace {

struct FakeEncoder final : hal::Encoder {
  std::int32_t counts = 0;
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = counts;
    s.status = hal::Status::kOk;
    return s;
  }
};
struct FakeDac final : hal::MotorDac {
  std::int32_t torque = 0;
  hal::Status write(std::int32_t t) override {
    torque = t;
    return hal::Status::kOk;
  }
};

std::int32_t counts_of(double q) { return static_cast<std::int32_t>(std::lround(q / (2.0 * kPi / 4096.0))); }

template <class C>
std::vector<std::int32_t> cmd_of(const C& c);
template <>
std::vector<std::int32_t> cmd_of(const hal::RobotActuatorMsg& c) {
  return {c.torque_mNm[0], c.torque_mNm[1]};
}
template <>
std::vector<std::int32_t> cmd_of(const fw::app::WingNode<double>::Command& c) {
  return {c.flap_urad};
}
template <>
std::vector<std::int32_t> cmd_of(const hal::ThrustCommand& c) {
  return {c.thrust_dN, c.torque_cNm[0], c.torque_cNm[1], c.torque_cNm[2]};
}

/// Drives node A through the loop and twin B by hand over `n` periods; `bad(k)` says in which
/// period A's measurement makes its step fail. B skips that period and gets on_recover before
/// the next. Returns the number of periods after the failure whose commands differ. The
/// failed period's LoopReport must carry `why` (the node's fw::StepStatus).
template <class Node, class SetInputs, class CmdOf>
int run_twins(Node& a, Node& b, int n, int k_fail, SetInputs set_inputs, CmdOf cmd_a, bool* a_safe_at_fail,
              fw::StepStatus why) {
  fw::timing::NullClock clk;
  fw::app::ControlLoop<Node> loop(a, clk);
  int differ = 0;
  for (int k = 0; k < n; ++k) {
    set_inputs(k, k == k_fail);
    const fw::app::LoopReport rep = loop.run_once(static_cast<std::uint32_t>(k));
    typename Node::Measurement mb;
    EXPECT_EQ(b.read(mb), hal::Status::kOk);
    if (k == k_fail) {
      *a_safe_at_fail = rep.safe && rep.reason == fw::app::SafeReason::kStepFailed;
      EXPECT_EQ(rep.step_status, why) << fw::to_string(rep.step_status);
      EXPECT_EQ(a.step_status(), why);
      continue;  // B skips the period
    }
    if (k == k_fail + 1) b.on_recover(mb);
    typename Node::Command cb{};
    EXPECT_TRUE(b.step(mb, cb));
    if (k > k_fail) {
      EXPECT_FALSE(rep.safe) << "period " << k;
      EXPECT_EQ(rep.step_status, fw::StepStatus::kOk);
      if (!(cmd_a() == cmd_of(cb))) ++differ;
    }
  }
  return differ;
}

void robot_twins(fw::app::RobotMode mode, double q1_0, double q2_0, double w1, double w2) {
  FakeEncoder a1, a2, b1, b2;
  FakeDac ad1, ad2, bd1, bd2;
  fw::app::RobotNodeConfig<double> cfg;
  cfg.mode = mode;
  fw::app::RobotNode<double> a(a1, a2, ad1, ad2, cfg), b(b1, b2, bd1, bd2, cfg);
  auto set = [&](int k, bool fail) {
    const double t = k * 1e-3;
    const std::int32_t c1 = counts_of(q1_0 + w1 * t), c2 = counts_of(q2_0 + w2 * t);
    a1.counts = b1.counts = c1;
    a2.counts = b2.counts = c2;
    if (fail) a2.counts = 0;  // stretched arm: singular Jacobian -> the step fails
  };
  auto cmd_a = [&] { return std::vector<std::int32_t>{ad1.torque, ad2.torque}; };
  bool safe_at_fail = false;
  EXPECT_EQ(run_twins(a, b, 600, 300, set, cmd_a, &safe_at_fail, fw::StepStatus::kSingularJacobian), 0);
  EXPECT_TRUE(safe_at_fail);
  EXPECT_EQ(a.internals().status, fw::robot::Status::kOk);
  EXPECT_NE(ad1.torque, 0);
}

}  // namespace

TEST(NodeRecovery, RobotVfc) { robot_twins(fw::app::RobotMode::kVelocityField, 0.0, 1.0471976, 0.2, -0.1); }
// NF: held at the thesis start (inside the workspace, J regular), a slow drift.
TEST(NodeRecovery, RobotNf) { robot_twins(fw::app::RobotMode::kNavigation, 58.84 * kPi / 180.0, -140.72 * kPi / 180.0, 0.0, 0.0); }

namespace {
struct FakePitch final : hal::PitchSensor {
  std::int32_t urad = 0;
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = urad;
    s.status = hal::Status::kOk;
    return s;
  }
};
struct FakeFlap final : hal::FlapActuator {
  std::int32_t cmd = 0;
  std::int32_t angle = 0;
  hal::Status command(std::int32_t a) override {
    cmd = a;
    return hal::Status::kOk;
  }
  hal::Sample<hal::FlapState> read() override {
    hal::Sample<hal::FlapState> s;
    s.value.angle_urad = angle;
    s.status = hal::Status::kOk;
    return s;
  }
};
}  // namespace

TEST(NodeRecovery, Wing) {
  FakePitch pa, pb;
  FakeFlap fa, fb;
  using Node = fw::app::WingNode<double>;
  Node a(pa, fa, Node::Controller::Params{}), b(pb, fb, Node::Controller::Params{});
  auto set = [&](int k, bool fail) {
    const std::int32_t y = static_cast<std::int32_t>(std::lround(1e5 * std::sin(2.0 * kPi * 5.0 * k * 1e-3)));
    pa.urad = pb.urad = y;
    fa.angle = fb.angle = static_cast<std::int32_t>(std::lround(2e4 * std::cos(2.0 * kPi * 3.0 * k * 1e-3)));
    if (fail) pa.urad = 2000000;  // 2 rad: out of the node's range -> the step fails
  };
  auto cmd_a = [&] { return std::vector<std::int32_t>{fa.cmd}; };
  bool safe_at_fail = false;
  EXPECT_EQ(run_twins(a, b, 600, 300, set, cmd_a, &safe_at_fail, fw::StepStatus::kImplausible), 0);
  EXPECT_TRUE(safe_at_fail);
  EXPECT_NE(fa.cmd, 0);
}

namespace {
struct FakeNav final : hal::NavSensor {
  hal::NavState s{};
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> r;
    r.value = s;
    r.status = hal::Status::kOk;
    return r;
  }
};
struct FakeThrusters final : hal::Thrusters {
  hal::ThrustCommand c{};
  hal::Status write(const hal::ThrustCommand& x) override {
    c = x;
    return hal::Status::kOk;
  }
};
}  // namespace

TEST(NodeRecovery, Uuv) {
  FakeNav na, nb;
  FakeThrusters ta, tb;
  using Node = fw::app::UuvNode<double>;
  Node a(na, ta, Node::Params{}, 1e-3), b(nb, tb, Node::Params{}, 1e-3);
  auto set = [&](int k, bool fail) {
    hal::NavState s;
    s.p[0] = 1000 + 2 * k;  // 10 mm + 20 um per period
    s.p[1] = -500;
    s.v[0] = 2000;
    nb.s = s;
    if (fail) s.q[0] = 0;  // q = 0: not normalisable -> the step is refused
    na.s = s;
  };
  auto cmd_a = [&] { return cmd_of(ta.c); };
  bool safe_at_fail = false;
  EXPECT_EQ(run_twins(a, b, 600, 300, set, cmd_a, &safe_at_fail, fw::StepStatus::kBadAttitude), 0);
  EXPECT_TRUE(safe_at_fail);
  EXPECT_NE(ta.c.thrust_dN, 0);
}
