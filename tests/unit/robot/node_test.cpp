// RobotNode on fake HAL devices, run by fw::app::ControlLoop: unit conversions, the velocity
// estimate from counts, torque limits, and the safe state on sensor loss / controller failure.
#include <gtest/gtest.h>

#include <cmath>

#include "fw/app/loop.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/timing/host_clock.hpp"

namespace {

struct FakeEncoder final : hal::Encoder {
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = counts;
    s.status = status;
    return s;
  }
  std::int32_t counts = 0;
  hal::Status status = hal::Status::kOk;
};

struct FakeDac final : hal::MotorDac {
  hal::Status write(std::int32_t t) override {
    torque = t;
    ++writes;
    return hal::Status::kOk;
  }
  std::int32_t torque = 0;
  int writes = 0;
};

constexpr double kCount = 2.0 * 3.14159265358979323846 / 4096.0;

std::int32_t counts_of(double q) { return static_cast<std::int32_t>(std::lround(q / kCount)); }

struct Rig {
  explicit Rig(fw::app::RobotMode mode) {
    cfg.mode = mode;
  }
  FakeEncoder e1, e2;
  FakeDac d1, d2;
  fw::app::RobotNodeConfig<double> cfg;
};

}  // namespace

TEST(RobotNode, UnitConversions) {
  fw::app::RobotNode<double>::Measurement m;
  m.counts[0] = 1024;
  m.counts[1] = -2048;
  const fw::Vec2<double> q = fw::app::RobotNode<double>::to_rad(m);
  EXPECT_NEAR(q(0), 3.14159265358979323846 / 2, 1e-15);
  EXPECT_NEAR(q(1), -3.14159265358979323846, 1e-15);
  EXPECT_EQ(fw::app::RobotNode<double>::to_mNm(1.2345), 1235);  // 1234.5 rounds away from zero
  EXPECT_EQ(fw::app::RobotNode<double>::to_mNm(-0.0004), 0);
  EXPECT_EQ(fw::app::RobotNode<float>::to_mNm(-19.9996f), -20000);
}

// The node's q̇ is the filtered backward difference of the encoder counts: a constant-rate
// count ramp gives that rate after the filter settles.
TEST(RobotNode, VelocityEstimateFromCounts) {
  Rig r(fw::app::RobotMode::kVelocityField);
  fw::app::RobotNode<double> node(r.e1, r.e2, r.d1, r.d2, r.cfg);
  fw::timing::NullClock clk;
  fw::app::ControlLoop<fw::app::RobotNode<double>> loop(node, clk);
  const double w1 = 0.4, w2 = -0.25;  // rad/s
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    r.e1.counts = counts_of(0.0 + w1 * t);
    r.e2.counts = counts_of(1.0471976 + w2 * t);
    loop.run_once(static_cast<std::uint32_t>(k));
  }
  // Quantisation: 1 count/ms = 1.53 rad/s raw; the 40 Hz filter averages it to within ~0.1.
  EXPECT_NEAR(node.internals().qd(0), w1, 0.1);
  EXPECT_NEAR(node.internals().qd(1), w2, 0.1);
  EXPECT_EQ(loop.safe_periods(), 0U);
}

// Torques are limited to tau_max before they reach the DACs.
TEST(RobotNode, TorqueLimits) {
  Rig r(fw::app::RobotMode::kVelocityField);
  r.cfg.tau_max[0] = 2.0;
  r.cfg.tau_max[1] = 1.0;
  fw::app::RobotNode<double> node(r.e1, r.e2, r.d1, r.d2, r.cfg);
  fw::timing::NullClock clk;
  fw::app::ControlLoop<fw::app::RobotNode<double>> loop(node, clk);
  bool limited = false;
  for (int k = 0; k < 50; ++k) {
    // A fast ramp (big velocity error) demands large torques.
    r.e1.counts = counts_of(0.0 + 0.05 * k);
    r.e2.counts = counts_of(1.0471976 - 0.05 * k);
    loop.run_once(static_cast<std::uint32_t>(k));
    EXPECT_LE(std::abs(r.d1.torque), 2000);
    EXPECT_LE(std::abs(r.d2.torque), 1000);
    limited = limited || node.internals().limited;
  }
  EXPECT_TRUE(limited);
}

// Sensor loss for max_bad_periods -> zero torque; a controller failure (singular Jacobian)
// -> zero torque that period; recovery resumes control.
TEST(RobotNode, SafeStateOnSensorLossAndControllerFailure) {
  Rig r(fw::app::RobotMode::kNavigation);
  fw::app::RobotNode<double> node(r.e1, r.e2, r.d1, r.d2, r.cfg);
  fw::timing::NullClock clk;
  fw::app::ControlLoop<fw::app::RobotNode<double>> loop(node, clk);
  const double deg = 3.14159265358979323846 / 180.0;
  r.e1.counts = counts_of(58.84 * deg);
  r.e2.counts = counts_of(-140.72 * deg);
  std::uint32_t k = 0;
  for (; k < 10; ++k) loop.run_once(k);
  EXPECT_FALSE(loop.last().safe);
  EXPECT_NE(r.d1.torque, 0);
  r.e1.status = hal::Status::kStale;
  for (int i = 0; i < 3; ++i) loop.run_once(k++);
  EXPECT_TRUE(loop.last().safe);
  EXPECT_EQ(loop.last().reason, fw::app::SafeReason::kSensorStale);
  EXPECT_EQ(r.d1.torque, 0);
  EXPECT_EQ(r.d2.torque, 0);
  r.e1.status = hal::Status::kOk;
  loop.run_once(k++);
  EXPECT_FALSE(loop.last().safe);
  // Stretched arm: J singular -> step fails -> safe this period, zero torque, never NaN.
  r.e2.counts = 0;
  loop.run_once(k++);
  EXPECT_TRUE(loop.last().safe);
  EXPECT_EQ(loop.last().reason, fw::app::SafeReason::kStepFailed);
  EXPECT_EQ(node.internals().status, fw::robot::Status::kSingularJacobian);
  EXPECT_EQ(r.d1.torque, 0);
  EXPECT_EQ(r.d2.torque, 0);
}
