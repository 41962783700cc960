// The step contract shared by the three controller cores (fw/core/step_status.hpp):
//  - the control period is a configuration parameter, Params::dt (the wing's Params::ab.dt),
//    set once at construction; step(const Input&) takes no period;
//  - the same kind of refusal gives the same fw::StepStatus in every core (a configured dt
//    that is not > 0 or not finite -> kBadPeriod, a non-finite input -> kBadInput, a finite
//    input whose result overflows -> kNonFinite), and a refused step returns zero commands;
//  - a refused step leaves the core's state byte for byte as it was, and the next good step
//    is exactly the step of a twin that never saw the refused input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/control/uuv/robust_tracking.hpp"
#include "fw/control/uuv/trajectory.hpp"
#include "fw/control/wing/adaptive_backstepping.hpp"
#include "fw/control/wing/flutter_controller.hpp"
#include "fw/core/fixed_formats.hpp"
#include "fw/core/step_status.hpp"

namespace {

using fw::StepStatus;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kDt = 1e-3;

/// Bitwise equality of plain values and arrays (NaN-safe; no padding in between).
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// ---- the three cores behind one interface: input of period k, a poisoned copy, the state --
using Vfc = fw::robot::AdaptiveVelocityField<double>;
using Nf = fw::robot::AdaptiveNavigation<double>;
using Wing = fw::wing::FlutterController<double>;
using Uuv = fw::uuv::RobustTracking<double>;

Vfc::Input vfc_input(int k) {
  Vfc::Input in;
  in.q << 0.1 + 1e-4 * k, 60.0 * kDeg;
  in.qd << 0.2, -0.1;
  return in;
}
Nf::Input nf_input(int k) {
  Nf::Input in;
  in.q << 58.84 * kDeg + 1e-5 * k, -140.72 * kDeg;
  in.qd << 0.01, 0.0;
  return in;
}
Wing::Input wing_input(int k) {
  Wing::Input in;
  in.y = 0.05 * std::sin(2.0 * 3.14159265358979323846 * 5.0 * k * kDt);
  in.beta = 0.02 * std::cos(2.0 * 3.14159265358979323846 * 3.0 * k * kDt);
  return in;
}
Uuv::Input uuv_input(int k) {
  Uuv::Input in;
  in.p << 0.02 + 1e-5 * k, -0.01, 0.03;
  in.v << 0.1, 0.01, -0.02;
  in.w << 0.05, -0.1, 0.2;
  in.q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);
  in.ref = fw::uuv::SoftStartSine<double>{}.at(k * kDt);
  return in;
}
Uuv::Params uuv_filtered() {
  Uuv::Params p;  // prefilters on: the core then has a state beyond the step count
  p.tau_v = 0.01;
  p.tau_w = 0.01;
  p.tau_p = 0.05;
  return p;
}

/// The states field by field (bitwise), so that padding bytes do not count.
bool same_state(const Vfc::State& a, const Vfc::State& b) {
  return same_bits(a.theta, b.theta) && same_bits(a.theta_dot_prev, b.theta_dot_prev) && a.primed == b.primed;
}
bool same_state(const Nf::State& a, const Nf::State& b) {
  return same_bits(a.theta, b.theta) && same_bits(a.theta_dot_prev, b.theta_dot_prev) && a.primed == b.primed;
}
bool same_state(const fw::wing::AdaptiveBackstepping<double>::State& a,
                const fw::wing::AdaptiveBackstepping<double>::State& b) {
  return same_bits(a.filt.F, b.filt.F) && same_bits(a.filt.h_prev, b.filt.h_prev) &&
         same_bits(a.filt.y_prev, b.filt.y_prev) && a.filt.primed == b.filt.primed && same_bits(a.thb0, b.thb0) &&
         same_bits(a.thb1, b.thb1) && same_bits(a.thb0_dot, b.thb0_dot) && same_bits(a.thb1_dot, b.thb1_dot) &&
         a.adapt_primed == b.adapt_primed;
}
bool same_state(const Wing::State& a, const Wing::State& b) {
  return same_state(a.ab, b.ab) && same_bits(a.act.bc, b.act.bc) && same_bits(a.act.bcd, b.act.bcd) &&
         a.was_on == b.was_on && a.saturated == b.saturated;
}
bool same_state(const Uuv::State& a, const Uuv::State& b) {
  return a.steps == b.steps && a.filt_init == b.filt_init && same_bits(a.vf, b.vf) && same_bits(a.wf, b.wf) &&
         same_bits(a.pf, b.pf);
}

/// Zero commands (the safe output of every core).
bool zero_commands(const Vfc::Output& o) { return o.tau.isZero(0.0); }
bool zero_commands(const Nf::Output& o) { return o.tau.isZero(0.0); }
bool zero_commands(const Wing::Output& o) { return o.flap_cmd == 0.0; }
bool zero_commands(const Uuv::Output& o) { return o.u1 == 0.0 && o.u2.isZero(0.0); }

/// Runs `good` periods, one refused step with `bad` (expects `why`), then `after` good
/// periods; a twin runs the same periods without the refused one. The refused step must leave
/// the state byte-identical and return zero commands; every later output must equal the
/// twin's.
template <class Core, class Good, class Bad, class Equal>
void refusal_commits_nothing(Core a, Core twin, Good good, Bad bad, StepStatus why, Equal equal) {
  int k = 0;
  for (; k < 50; ++k) {
    ASSERT_EQ(a.step(good(k)).status, StepStatus::kOk) << k;
    ASSERT_EQ(twin.step(good(k)).status, StepStatus::kOk) << k;
  }
  const auto before = a.state();
  const auto o = a.step(bad(k));
  EXPECT_EQ(o.status, why) << fw::to_string(o.status);
  EXPECT_TRUE(zero_commands(o));
  EXPECT_TRUE(same_state(before, a.state())) << "a refused step changed the state: " << fw::to_string(why);
  for (int j = 0; j < 50; ++j, ++k) {
    const auto oa = a.step(good(k));
    const auto ot = twin.step(good(k));
    ASSERT_EQ(oa.status, StepStatus::kOk) << "no recovery at " << k;
    ASSERT_TRUE(equal(oa, ot)) << "differs from the twin at " << k;
  }
}

/// A core configured with a period that is not > 0 or not finite (`bad`: `good` with only the
/// period changed). Fresh, it refuses its first step with kBadPeriod, zero commands, and keeps
/// the state a correctly configured core starts from. Mid-run: `a` (good) runs 50 periods, the
/// bad core is given a's state and refuses three periods (kBadPeriod, zero commands, state
/// unchanged); a correctly configured twin given the bad core's state then steps exactly as
/// `a` does, period for period.
template <class Core, class In, class Equal>
void bad_period_commits_nothing(const typename Core::Params& good, const typename Core::Params& bad, In input,
                                Equal equal) {
  {
    Core fresh(bad);
    const auto o = fresh.step(input(0));
    EXPECT_EQ(o.status, StepStatus::kBadPeriod) << fw::to_string(o.status);
    EXPECT_TRUE(zero_commands(o));
    EXPECT_TRUE(same_state(fresh.state(), Core(good).state())) << "a refused first step changed the state";
  }
  Core a(good);
  int k = 0;
  for (; k < 50; ++k) ASSERT_EQ(a.step(input(k)).status, StepStatus::kOk) << k;
  Core b(bad);
  b.set_state(a.state());
  const auto before = b.state();
  for (int j = 0; j < 3; ++j) {
    const auto o = b.step(input(k + j));
    EXPECT_EQ(o.status, StepStatus::kBadPeriod) << fw::to_string(o.status);
    EXPECT_TRUE(zero_commands(o));
    EXPECT_TRUE(same_state(before, b.state())) << "a refused step changed the state";
  }
  Core twin(good);
  twin.set_state(b.state());
  for (int j = 0; j < 50; ++j, ++k) {
    const auto oa = a.step(input(k));
    const auto ot = twin.step(input(k));
    ASSERT_EQ(oa.status, StepStatus::kOk) << k;
    ASSERT_EQ(ot.status, StepStatus::kOk) << k;
    ASSERT_TRUE(equal(oa, ot)) << "differs from the correctly configured core at " << k;
  }
}

/// The periods every core refuses: zero, negative, NaN, infinite.
constexpr double kBadPeriods[] = {0.0, -1e-3, kNaN, std::numeric_limits<double>::infinity()};

bool eq(const Vfc::Output& a, const Vfc::Output& b) { return a.tau == b.tau && a.theta_hat == b.theta_hat; }
bool eq(const Nf::Output& a, const Nf::Output& b) { return a.tau == b.tau && a.theta_hat == b.theta_hat; }
bool eq(const Wing::Output& a, const Wing::Output& b) { return a.flap_cmd == b.flap_cmd && a.ab.u_beta == b.ab.u_beta; }
bool eq(const Uuv::Output& a, const Uuv::Output& b) { return a.u1 == b.u1 && a.u2 == b.u2; }

template <class In>
In nan_first(In in);
template <>
Vfc::Input nan_first(Vfc::Input in) {
  in.q(0) = kNaN;
  return in;
}
template <>
Nf::Input nan_first(Nf::Input in) {
  in.qd(1) = kNaN;
  return in;
}
template <>
Wing::Input nan_first(Wing::Input in) {
  in.y = kNaN;
  return in;
}
template <>
Uuv::Input nan_first(Uuv::Input in) {
  in.v(2) = kNaN;
  return in;
}

/// A finite input whose result is not finite.
Vfc::Input huge(Vfc::Input in) {
  in.qd << 1e300, 1e300;
  return in;
}
Nf::Input huge(Nf::Input in) {
  in.qd << 1e300, 1e300;
  return in;
}
Wing::Input huge(Wing::Input in) {
  in.y = 1e300;
  return in;
}
Uuv::Input huge(Uuv::Input in) {
  in.v << 1e300, 1e300, 1e300;
  return in;
}

}  // namespace

// ---- the same refusal, the same status ---------------------------------------------------

TEST(StepContract, NonFiniteInputIsBadInputInEveryCore) {
  auto vf = [](int k) { return nan_first(vfc_input(k)); };
  auto nf = [](int k) { return nan_first(nf_input(k)); };
  auto wi = [](int k) { return nan_first(wing_input(k)); };
  auto uu = [](int k) { return nan_first(uuv_input(k)); };
  auto vg = [](const auto& a, const auto& b) { return eq(a, b); };
  refusal_commits_nothing(Vfc{}, Vfc{}, vfc_input, vf, StepStatus::kBadInput, vg);
  refusal_commits_nothing(Nf{}, Nf{}, nf_input, nf, StepStatus::kBadInput, vg);
  refusal_commits_nothing(Wing{}, Wing{}, wing_input, wi, StepStatus::kBadInput, vg);
  refusal_commits_nothing(Uuv{}, Uuv{}, uuv_input, uu, StepStatus::kBadInput, vg);
  refusal_commits_nothing(Uuv{uuv_filtered()}, Uuv{uuv_filtered()}, uuv_input, uu, StepStatus::kBadInput, vg);
  // the flap measurement (the wing's second input) too
  auto wb = [](int k) {
    Wing::Input in = wing_input(k);
    in.beta_dot = std::numeric_limits<double>::infinity();
    return in;
  };
  refusal_commits_nothing(Wing{}, Wing{}, wing_input, wb, StepStatus::kBadInput, vg);
}

TEST(StepContract, ConfiguredPeriodNotPositiveOrNotFiniteIsBadPeriodInEveryCore) {
  auto vg = [](const auto& a, const auto& b) { return eq(a, b); };
  for (const double dt : kBadPeriods) {
    SCOPED_TRACE(dt);
    {
      Vfc::Params bad;
      bad.dt = dt;
      bad_period_commits_nothing<Vfc>(Vfc::Params{}, bad, vfc_input, vg);
    }
    {
      Nf::Params bad;
      bad.dt = dt;
      bad_period_commits_nothing<Nf>(Nf::Params{}, bad, nf_input, vg);
    }
    {
      Wing::Params bad;
      bad.ab.dt = dt;
      bad_period_commits_nothing<Wing>(Wing::Params{}, bad, wing_input, vg);
    }
    {
      Uuv::Params bad;
      bad.dt = dt;
      bad_period_commits_nothing<Uuv>(Uuv::Params{}, bad, uuv_input, vg);
      Uuv::Params bad_filtered = uuv_filtered();
      bad_filtered.dt = dt;
      bad_period_commits_nothing<Uuv>(uuv_filtered(), bad_filtered, uuv_input, vg);
    }
  }
}

// The period is checked in the core's scalar: a positive period below the resolution of a
// fixed-point format is 0 there, and refused as such.
TEST(StepContract, PeriodBelowTheFixedPointResolutionIsBadPeriod) {
  constexpr double kTiny = 1e-9;  // far below half an LSB of every format (fw/core/fixed_formats.hpp)
  {
    using S = fw::RobotFixed;
    fw::robot::AdaptiveVelocityField<S>::Params p;
    p.dt = S(kTiny);
    ASSERT_EQ(static_cast<double>(p.dt), 0.0);
    fw::robot::AdaptiveVelocityField<S> c(p);
    fw::robot::AdaptiveVelocityField<S>::Input in;
    in.q << S(0.1), S(1.0);
    EXPECT_EQ(c.step(in).status, StepStatus::kBadPeriod);
  }
  {
    using S = fw::WingFixed;
    fw::wing::FlutterParams p;
    p.ab.dt = kTiny;
    fw::wing::FlutterController<S> c(p);
    EXPECT_EQ(c.step(fw::wing::FlutterController<S>::Input{}).status, StepStatus::kBadPeriod);
  }
  {
    using S = fw::UuvFixed;
    fw::uuv::RobustTracking<S>::Params p;
    p.dt = S(kTiny);
    fw::uuv::RobustTracking<S> c(p);
    fw::uuv::RobustTracking<S>::Input in;
    in.q = fw::Quat<S>::from(S(1), S(0), S(0), S(0));
    EXPECT_EQ(c.step(in).status, StepStatus::kBadPeriod);
  }
}

TEST(StepContract, NonFiniteResultIsNonFiniteInEveryCore) {
  auto vf = [](int k) { return huge(vfc_input(k)); };
  auto nf = [](int k) { return huge(nf_input(k)); };
  auto wi = [](int k) { return huge(wing_input(k)); };
  auto uu = [](int k) { return huge(uuv_input(k)); };
  auto vg = [](const auto& a, const auto& b) { return eq(a, b); };
  refusal_commits_nothing(Vfc{}, Vfc{}, vfc_input, vf, StepStatus::kNonFinite, vg);
  refusal_commits_nothing(Nf{}, Nf{}, nf_input, nf, StepStatus::kNonFinite, vg);
  refusal_commits_nothing(Wing{}, Wing{}, wing_input, wi, StepStatus::kNonFinite, vg);
  refusal_commits_nothing(Uuv{}, Uuv{}, uuv_input, uu, StepStatus::kNonFinite, vg);
  refusal_commits_nothing(Uuv{uuv_filtered()}, Uuv{uuv_filtered()}, uuv_input, uu, StepStatus::kNonFinite, vg);
}

// ---- the system-specific reasons -----------------------------------------------------------

TEST(StepContract, SystemSpecificReasons) {
  auto vg = [](const auto& a, const auto& b) { return eq(a, b); };
  // robot: a stretched arm (q2 = 0) has a singular Jacobian
  auto stretched = [](int k) {
    Vfc::Input in = vfc_input(k);
    in.q(1) = 0.0;
    return in;
  };
  refusal_commits_nothing(Vfc{}, Vfc{}, vfc_input, stretched, StepStatus::kSingularJacobian, vg);
  // UUV: a zero quaternion cannot be normalised; with the prefilters on, the filter state
  // must not take the refused sample
  auto zero_q = [](int k) {
    Uuv::Input in = uuv_input(k);
    in.q = fw::Quat<double>::from(0, 0, 0, 0);
    return in;
  };
  refusal_commits_nothing(Uuv{}, Uuv{}, uuv_input, zero_q, StepStatus::kBadAttitude, vg);
  refusal_commits_nothing(Uuv{uuv_filtered()}, Uuv{uuv_filtered()}, uuv_input, zero_q, StepStatus::kBadAttitude, vg);
}

// The UUV prefilters start on the first accepted sample: a refused first step must not start
// them (the state stays the default one).
TEST(StepContract, UuvRefusedFirstStepLeavesThePrefiltersUnstarted) {
  Uuv c{uuv_filtered()};
  Uuv::Input in = uuv_input(0);
  in.q = fw::Quat<double>::from(0, 0, 0, 0);
  EXPECT_EQ(c.step(in).status, StepStatus::kBadAttitude);
  EXPECT_TRUE(same_state(c.state(), Uuv::State{}));
}

// The wing's actuator extension failing (a non-finite actuator state, set from outside) must
// not leave the backstepping advanced: the whole step is refused and nothing is committed.
TEST(StepContract, WingActuatorFailureCommitsNoBacksteppingState) {
  Wing c;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(c.step(wing_input(k)).status, StepStatus::kOk);
  Wing::State s = c.state();
  s.act.bc = kNaN;
  c.set_state(s);
  const Wing::State before = c.state();
  const Wing::Output o = c.step(wing_input(20));
  EXPECT_EQ(o.status, StepStatus::kNonFinite);
  EXPECT_EQ(o.flap_cmd, 0.0);
  EXPECT_TRUE(same_state(before.ab, c.state().ab)) << "the backstepping advanced on a refused step";
  EXPECT_TRUE(same_state(before, c.state()));
  // recover() (WingNode::on_recover) restarts the actuator extension from the measured flap
  c.recover();
  EXPECT_EQ(c.step(wing_input(21)).status, StepStatus::kOk);
}

TEST(StepContract, EveryStatusHasItsOwnName) {
  std::set<std::string> names;
  for (int v = 0; v <= static_cast<int>(StepStatus::kImplausible); ++v) {
    const std::string n = fw::to_string(static_cast<StepStatus>(v));
    EXPECT_NE(n, "?") << v;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(StepStatus::kImplausible) + 1);
  // the robot's Status is the common type (the trace's status column keeps its values)
  static_assert(std::is_same_v<fw::robot::Status, fw::StepStatus>);
  static_assert(static_cast<int>(StepStatus::kOutsideFreeSpace) == 4);
  static_assert(static_cast<int>(StepStatus::kNonFinite) == 5);
}
