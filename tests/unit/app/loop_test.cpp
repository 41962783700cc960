// fw::app::ControlLoop on a scripted node: the ride-through hold (only the command of the last
// good period, expiring after max_bad_periods - 1 periods), the intermittent-fault counter
// (leaky bucket with a latched trip), a device/bus fault without ride-through, and the
// overrun and actuator-fault branches. docs/architecture.md "The loop: safe-state semantics"
// states the rules these tests check.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fw/app/loop.hpp"

namespace {

using fw::app::SafeReason;

/// A clock advanced by hand (the node's step adds its cost to it).
struct ManualClock final : fw::timing::Clock {
  std::uint32_t t = 0;
  std::uint32_t now() override { return t; }
  std::uint32_t ticks_per_second() const override { return 1000000000U; }  // 1 tick = 1 ns
};

/// Node whose sensor status, value, step result, step cost and actuator status are set per
/// period by the test. Command = the measured value (so a command names its period).
struct ScriptNode {
  struct Measurement {
    int x = 0;
  };
  struct Command {
    int u = 0;
  };
  explicit ScriptNode(ManualClock& c) : clock(c) {}
  hal::Status read(Measurement& m) {
    m.x = value;
    return status;
  }
  bool step(const Measurement& m, Command& c) {
    clock.t += step_cost_ns;
    ++steps;
    if (!step_ok) return false;
    c.u = m.x;
    return true;
  }
  Command safe_command() const { return Command{}; }
  hal::Status write(const Command& c) {
    writes.push_back(c.u);
    return write_status;
  }
  void on_recover(const Measurement&) { ++recovers; }
  int last_written() const { return writes.empty() ? -999 : writes.back(); }

  ManualClock& clock;
  hal::Status status = hal::Status::kOk;
  int value = 0;
  bool step_ok = true;
  std::uint32_t step_cost_ns = 1000;
  hal::Status write_status = hal::Status::kOk;
  std::vector<int> writes;
  int steps = 0;
  int recovers = 0;
};

struct Rig {
  ManualClock clock;
  ScriptNode node{clock};
  fw::app::ControlLoop<ScriptNode> loop{node, clock};
  std::uint32_t k = 0;
  /// One period with sensor status s and value v.
  fw::app::LoopReport run(hal::Status s, int v) {
    node.status = s;
    node.value = v;
    return loop.run_once(k++);
  }
  fw::app::LoopReport good(int v) { return run(hal::Status::kOk, v); }
  fw::app::LoopReport bad(hal::Status s = hal::Status::kStale) { return run(s, -1); }
};

}  // namespace

// A short gap rides on the command of the last good period, for at most N - 1 = 2 periods.
TEST(ControlLoop, HoldIsTheLastGoodCommandAndExpires) {
  Rig r;
  ASSERT_FALSE(r.good(11).safe);
  EXPECT_EQ(r.node.last_written(), 11);
  auto rep = r.bad();
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.last_written(), 11);
  rep = r.bad(hal::Status::kInvalid);
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.last_written(), 11);
  rep = r.bad();
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, SafeReason::kSensorStale);
  EXPECT_EQ(r.node.last_written(), 0);
  // Recovery at the first good period; the next gap holds the new command, not 11.
  rep = r.good(12);
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.recovers, 1);
  rep = r.bad();
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.last_written(), 12);
}

// A period whose step failed is safe, and it ends the hold: a bad period right after it has
// no good command to ride on (not the command from before the failure).
TEST(ControlLoop, NoHoldAcrossAFailedStep) {
  Rig r;
  r.good(21);
  r.node.step_ok = false;
  auto rep = r.good(22);
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, SafeReason::kStepFailed);
  EXPECT_EQ(r.node.last_written(), 0);
  r.node.step_ok = true;
  rep = r.bad();
  EXPECT_TRUE(rep.safe) << "rode through on the command of period 0 across a failed step";
  EXPECT_EQ(r.node.last_written(), 0);
}

// Overrun branch: a read+step over the budget writes the safe command and reports kOverrun;
// the command that step computed is never held.
TEST(ControlLoop, OverrunIsSafeAndItsCommandIsNeverHeld) {
  Rig r;
  r.good(31);
  r.node.step_cost_ns = 600000;  // > step_budget_ns = 500 us
  auto rep = r.good(32);
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, SafeReason::kOverrun);
  ASSERT_EQ(r.node.writes.size(), 2U);
  EXPECT_EQ(r.node.last_written(), 0);  // the safe command, not 32
  EXPECT_EQ(r.loop.stats(fw::app::kPhaseStep).overruns(), 1U);
  r.node.step_cost_ns = 1000;
  rep = r.bad();
  EXPECT_TRUE(rep.safe) << "rode through on the overrun period's command";
  EXPECT_NE(r.node.last_written(), 32);
  EXPECT_EQ(r.node.last_written(), 0);
  // In time again: recovery (on_recover) and normal output.
  rep = r.good(33);
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.last_written(), 33);
  EXPECT_EQ(r.node.recovers, 1);
}

// Lockstep simulation does not enforce the budget: the same slow step is not an overrun.
TEST(ControlLoop, BudgetNotEnforcedWhenDisabled) {
  ManualClock clock;
  ScriptNode node(clock);
  fw::app::LoopConfig cfg;
  cfg.enforce_budget = false;
  fw::app::ControlLoop<ScriptNode> loop(node, clock, cfg);
  node.step_cost_ns = 900000;
  node.value = 5;
  const auto rep = loop.run_once(0);
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(node.last_written(), 5);
  EXPECT_EQ(loop.stats(fw::app::kPhaseStep).overruns(), 1U);  // counted, not acted on
}

// Actuator-fault branch: a failed write is a safe period; the loop writes the safe command
// after it (so every actuator that still listens gets it), and the command is never held.
TEST(ControlLoop, ActuatorFaultWritesSafeCommandAndIsNeverHeld) {
  Rig r;
  r.good(41);
  r.node.write_status = hal::Status::kFault;
  auto rep = r.good(42);
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, SafeReason::kActuatorFault);
  EXPECT_EQ(rep.actuator, hal::Status::kFault);
  EXPECT_EQ(r.node.last_written(), 0) << "the period ended on the failed command, not the safe one";
  r.node.write_status = hal::Status::kOk;
  rep = r.bad();
  EXPECT_TRUE(rep.safe) << "rode through on the command whose write failed";
  EXPECT_EQ(r.node.last_written(), 0);
}

// A sensor bad two periods in three trips the safe state (leaky counter) and the loop stays
// safe while the pattern goes on, also in its good periods.
TEST(ControlLoop, IntermittentSensorTripsAndStaysSafe) {
  Rig r;
  r.good(1);
  int first_safe = -1;
  for (int i = 0; i < 60; ++i) {
    const auto rep = (i % 3 == 2) ? r.good(100 + i) : r.bad();
    if (rep.safe && first_safe < 0) first_safe = i;
    if (first_safe >= 0) {
      EXPECT_TRUE(rep.safe) << "left the safe state at pattern period " << i;
    }
  }
  ASSERT_GE(first_safe, 0) << "bad 2 periods in 3 never tripped the safe state";
  EXPECT_EQ(first_safe, 10);  // the 11th period of the pattern
}

// A device or bus fault (hal::Status::kFault: interface down, no tick from the bus) is no
// missed sample: no ride-through, safe in the same period.
TEST(ControlLoop, DeviceFaultIsSafeAtOnce) {
  Rig r;
  r.good(51);
  const auto rep = r.bad(hal::Status::kFault);
  EXPECT_TRUE(rep.safe) << "rode through a device/bus fault";
  EXPECT_EQ(rep.reason, SafeReason::kSensorStale);
  EXPECT_EQ(r.node.last_written(), 0);
}

// After the trip the loop stays safe until the counter is back at 0 (fault_trip / fault_down
// = 12 good periods from the ceiling), then recovers once (on_recover) with normal output.
TEST(ControlLoop, TripReleasesWhenTheCounterHasDrained) {
  Rig r;
  r.good(1);
  fw::app::LoopReport rep;
  for (int i = 0; i < 29; ++i) rep = (i % 3 == 2) ? r.good(100 + i) : r.bad(hal::Status::kInvalid);  // ends on a bad one
  ASSERT_TRUE(rep.latched);
  EXPECT_EQ(rep.reason, SafeReason::kSensorInvalid);
  const int recovers = r.node.recovers;
  const std::uint32_t level = rep.fault_level;
  EXPECT_EQ(level, 12U);
  int good_until_release = 0;
  for (int i = 0; i < 20; ++i) {
    rep = r.good(200 + i);
    ++good_until_release;
    if (!rep.safe) break;
    EXPECT_EQ(rep.reason, SafeReason::kSensorInvalid);  // the reason that tripped it
    EXPECT_EQ(r.node.last_written(), 0);
  }
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(good_until_release, 12);
  EXPECT_EQ(rep.fault_level, 0U);
  EXPECT_EQ(r.node.recovers, recovers + 1);
  EXPECT_EQ(r.node.last_written(), 200 + good_until_release - 1);
}

// Tolerated: fewer than one bad period in three (one, or a gap of two followed by four good
// ones) never trips, and every bad period rides on the command of the good period before it.
TEST(ControlLoop, SparseFaultsNeverTrip) {
  for (const char* pattern : {"BGG", "BBGGGG", "BGGGGGGG"}) {
    Rig r;
    r.good(1);
    const std::string p(pattern);
    int last_good = 1;
    std::uint32_t max_level = 0;
    for (int i = 0; i < 600; ++i) {
      const bool bad = p[static_cast<std::size_t>(i) % p.size()] == 'B';
      const auto rep = bad ? r.bad() : r.good(1000 + i);
      ASSERT_FALSE(rep.safe) << pattern << " period " << i;
      if (!bad) last_good = 1000 + i;
      EXPECT_EQ(r.node.last_written(), last_good) << pattern << " period " << i;
      EXPECT_EQ(rep.held, bad);
      if (rep.fault_level > max_level) max_level = rep.fault_level;
    }
    EXPECT_LE(max_level, 4U) << pattern;
  }
}

// One bad period in two trips too (the counter gains 1 per two periods): after 21 periods.
TEST(ControlLoop, AlternatingFaultsTrip) {
  Rig r;
  r.good(1);
  int first_safe = -1;
  for (int i = 0; i < 40 && first_safe < 0; ++i) {
    const auto rep = (i % 2 == 0) ? r.bad() : r.good(10 + i);
    if (rep.safe) first_safe = i;
  }
  EXPECT_EQ(first_safe, 20);
}

// A sustained outage is the consecutive rule's: it adds only its first N - 1 periods to the
// counter, so a long loss followed by valid data recovers at the first good period.
TEST(ControlLoop, LongOutageRecoversAtFirstGoodPeriod) {
  Rig r;
  r.good(1);
  fw::app::LoopReport rep;
  for (int i = 0; i < 200; ++i) rep = r.bad();
  EXPECT_TRUE(rep.safe);
  EXPECT_FALSE(rep.latched);
  EXPECT_EQ(rep.fault_level, 4U);
  rep = r.good(7);
  EXPECT_FALSE(rep.safe);
  EXPECT_EQ(r.node.last_written(), 7);
  EXPECT_EQ(r.node.recovers, 1);
}

// Before the first valid measurement every period is safe (kStartup), nothing is held, and
// the counter does not move.
TEST(ControlLoop, StartupIsSafeAndCountsNothing) {
  Rig r;
  for (int i = 0; i < 5; ++i) {
    const auto rep = r.bad(hal::Status::kNoData);
    EXPECT_TRUE(rep.safe);
    EXPECT_EQ(rep.reason, SafeReason::kStartup);
    EXPECT_EQ(rep.fault_level, 0U);
  }
  EXPECT_EQ(r.node.steps, 0);
  EXPECT_FALSE(r.good(3).safe);
  EXPECT_EQ(r.node.recovers, 0);  // the first valid period is a start, not a recovery
}
