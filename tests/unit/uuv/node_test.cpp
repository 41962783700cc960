// UuvNode<S> under fw::app::ControlLoop: integer nav sample -> command in HAL units, the
// safe state (thrust and torques off) on a stale sensor, and the period-stamped reference.
#include <gtest/gtest.h>

#include <cmath>

#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/timing/host_clock.hpp"
#include "inproc_fakes.hpp"
#include "sim/uuv/plant.hpp"

namespace {
hal::UuvSensorMsg sample_msg() {
  sim::uuv::PlantState x;
  x.q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);
  x.p = fw::Vec3<double>(0.01, 0.02, -0.01);
  sim::uuv::Plant plant(sim::uuv::PlantParams{}, x);
  return plant.sense();
}
}  // namespace

TEST(UuvNode, StepsAndGoesSafeOnStaleSensor) {
  sim::uuv::InprocNav nav;
  sim::uuv::InprocThrusters thr;
  fw::app::UuvNode<double> node(nav, thr, fw::app::UuvNode<double>::Params{}, 1e-3);
  fw::timing::NullClock clock;
  fw::app::ControlLoop<fw::app::UuvNode<double>> loop(node, clock);
  const hal::UuvSensorMsg m = sample_msg();
  nav.set(m);
  auto rep = loop.run_once(0);
  EXPECT_FALSE(rep.safe);
  const auto& o = node.last_output();
  ASSERT_TRUE(o.status == fw::StepStatus::kOk);
  EXPECT_EQ(thr.msg().cmd.thrust_dN, static_cast<std::int32_t>(std::lround(o.u1 * 10.0)));
  EXPECT_EQ(thr.msg().cmd.torque_cNm[2], static_cast<std::int32_t>(std::lround(o.u2(2) * 100.0)));
  EXPECT_NE(thr.msg().cmd.thrust_dN, 0);
  // No new sample for 3 periods (max_bad_periods): hold, then thrust and torques off.
  loop.run_once(1);
  loop.run_once(2);
  rep = loop.run_once(3);
  EXPECT_TRUE(rep.safe);
  EXPECT_EQ(rep.reason, fw::app::SafeReason::kSensorStale);
  EXPECT_EQ(thr.msg().cmd.thrust_dN, 0);
  EXPECT_EQ(thr.msg().cmd.torque_cNm[0], 0);
  EXPECT_EQ(thr.msg().cmd.torque_cNm[1], 0);
  EXPECT_EQ(thr.msg().cmd.torque_cNm[2], 0);
  // Invalid nav (validity bit missing) -> invalid, and the reference time kept counting.
  hal::UuvSensorMsg bad = m;
  bad.valid = hal::kUuvNavPosition;
  for (int k = 0; k < 3; ++k) {
    nav.set(bad);
    rep = loop.run_once(static_cast<std::uint32_t>(4 + k));
  }
  EXPECT_EQ(rep.reason, fw::app::SafeReason::kSensorInvalid);
  nav.set(m);
  rep = loop.run_once(7);
  EXPECT_FALSE(rep.safe);
}

TEST(UuvNode, FloatNodeMatchesDoubleNode) {
  sim::uuv::InprocNav nd, nf;
  sim::uuv::InprocThrusters td, tf;
  fw::app::UuvNode<double> a(nd, td, fw::app::UuvNode<double>::Params{}, 1e-3);
  fw::app::UuvNode<float> b(nf, tf, fw::app::UuvNode<float>::Params{}, 1e-3);
  const hal::UuvSensorMsg m = sample_msg();
  nd.set(m);
  nf.set(m);
  fw::app::UuvNode<double>::Measurement ma;
  fw::app::UuvNode<float>::Measurement mb;
  ASSERT_EQ(a.read(ma), hal::Status::kOk);
  ASSERT_EQ(b.read(mb), hal::Status::kOk);
  hal::ThrustCommand ca, cb;
  ASSERT_TRUE(a.step(ma, ca));
  ASSERT_TRUE(b.step(mb, cb));
  EXPECT_NEAR(ca.thrust_dN, cb.thrust_dN, 2);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ca.torque_cNm[i], cb.torque_cNm[i], 2 + std::abs(ca.torque_cNm[i]) / 1000);
}
