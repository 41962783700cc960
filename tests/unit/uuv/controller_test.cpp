// RobustTracking<S>: safe output on bad input, saturation and flags, V (4.34), float vs
// double agreement, trivially copyable State, and step() with Eigen's allocator switched off.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>

#include "uuv_test_support.hpp"

using uuvtest::Ctl;
using V3 = fw::Vec3<double>;

namespace {
Ctl::Input sample_input() {
  sim::uuv::PlantState x;
  x.q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);
  x.q.normalize();
  x.p = V3(0.02, -0.01, 0.03);
  x.v = V3(0.1, 0.01, -0.02);
  x.w = V3(0.05, -0.1, 0.2);
  return uuvtest::input_of(x, 20.0);
}
}  // namespace

static_assert(std::is_trivially_copyable_v<Ctl::State>, "State must be trivially copyable");
static_assert(std::is_trivially_copyable_v<fw::uuv::RobustTracking<float>::State>, "");

TEST(UuvController, ThesisDefaults) {
  const Ctl::Params p;
  EXPECT_EQ(p.kr, 600.0);
  EXPECT_EQ(p.kz, 600.0);
  EXPECT_EQ(p.mu, 700.0);
  EXPECT_EQ(p.delta1, 0.1);
  EXPECT_EQ(p.eps, 0.001);
  EXPECT_EQ(p.eps1, 0.01);
  EXPECT_EQ(p.eps2, 0.01);
  EXPECT_EQ(p.th1_hat[0], 35.0);   // 50 % of h1 = 70
  EXPECT_EQ(p.th2_hat[8], 40.0);   // 50 % of J3 = 80
}

TEST(UuvController, NonFiniteInputGivesSafeOutput) {
  for (int which = 0; which < 6; ++which) {
    Ctl ctl;
    Ctl::Input in = sample_input();
    const double bad = which % 2 == 0 ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
    switch (which) {
      case 0: in.p(1) = bad; break;
      case 1: in.v(0) = bad; break;
      case 2: in.w(2) = bad; break;
      case 3: in.q.w = bad; break;
      case 4: in.ref.pd3(0) = bad; break;
      default: in.q = fw::Quat<double>::from(0, 0, 0, 0); break;  // degenerate attitude
    }
    const Ctl::Output o = ctl.step(in);
    EXPECT_EQ(o.status, which == 5 ? fw::StepStatus::kBadAttitude : fw::StepStatus::kBadInput) << which;
    EXPECT_EQ(o.u1, 0.0);
    EXPECT_EQ(o.u2.norm(), 0.0);
    EXPECT_EQ(ctl.state().steps, 0U);
  }
}

TEST(UuvController, SaturatesToLimitsAndFlags) {
  Ctl::Params p;
  p.u1_max = 50.0;
  for (double& u : p.u2_max) u = 10.0;
  Ctl ctl(p);
  Ctl::Input in = sample_input();
  in.p += V3(1.0, -2.0, 0.5);  // large error
  const Ctl::Output o = ctl.step(in);
  ASSERT_TRUE(o.status == fw::StepStatus::kOk);
  EXPECT_LE(std::fabs(o.u1), 50.0);
  EXPECT_LE(o.u2.cwiseAbs().maxCoeff(), 10.0);
  EXPECT_TRUE(o.sat_u1);
  EXPECT_TRUE(o.sat_u2);
  EXPECT_GT(std::fabs(o.u1_raw), 50.0);
}

TEST(UuvController, LyapunovFunction_4_34) {
  Ctl ctl;
  const Ctl::Output o = ctl.step(sample_input());
  ASSERT_TRUE(o.status == fw::StepStatus::kOk);
  const Ctl::Params& p = ctl.params();
  const double jz = p.j[0] * o.z(0) * o.z(0) + p.j[1] * o.z(1) * o.z(1) + p.j[2] * o.z(2) * o.z(2);
  EXPECT_NEAR(o.V, 0.5 * (o.r.squaredNorm() + jz + o.ep.squaredNorm()), 1e-9 * o.V);
  // z = w - Bz u_bar1: z1 is the roll rate.
  EXPECT_EQ(o.z(0), sample_input().w(0));
}

// float (Cortex-M4F) and double agree on a representative state to float precision of the
// largest terms (u_bar1 amplifies r by kr/delta1 = 6000).
TEST(UuvController, FloatMatchesDouble) {
  Ctl cd;
  fw::uuv::RobustTracking<float> cf;
  const Ctl::Input in = sample_input();
  fw::uuv::RobustTracking<float>::Input fi;
  fi.p = in.p.cast<float>();
  fi.v = in.v.cast<float>();
  fi.w = in.w.cast<float>();
  fi.q = fw::Quat<float>::from(static_cast<float>(in.q.w), static_cast<float>(in.q.v(0)), static_cast<float>(in.q.v(1)),
                               static_cast<float>(in.q.v(2)));
  fi.ref = fw::uuv::SoftStartSine<float>{}.at(20.0f);
  const auto od = cd.step(in);
  const auto of = cf.step(fi);
  ASSERT_TRUE(od.status == fw::StepStatus::kOk && of.status == fw::StepStatus::kOk);
  EXPECT_NEAR(of.u1, od.u1, 1e-3 * (1.0 + std::fabs(od.u1)));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(of.ubar1(i), od.ubar1(i), 1e-3 * (1.0 + od.ubar1.norm()));
    EXPECT_NEAR(of.u2(i), od.u2(i), 1e-3 * (1.0 + od.u2.norm()));
  }
}

TEST(UuvController, StepDoesNotAllocate) {
  Ctl ctl;
  fw::uuv::RobustTracking<float> cf;
  const Ctl::Input in = sample_input();
  fw::uuv::RobustTracking<float>::Input fi;
  fi.p = in.p.cast<float>();
  fi.v = in.v.cast<float>();
  fi.w = in.w.cast<float>();
  fi.ref = fw::uuv::SoftStartSine<float>{}.at(3.0f);
  Eigen::internal::set_is_malloc_allowed(false);
  const Ctl::Output o = ctl.step(in);
  const auto of = cf.step(fi);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(o.status == fw::StepStatus::kOk);
  EXPECT_TRUE(of.status == fw::StepStatus::kOk);
}
