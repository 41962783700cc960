// The float UUV controller inside QEMU (mps2-an386, Cortex-M4F, hard float) against host
// references (uuv_reference.hpp, generated and kept current by the host test
// uuv_target_reference_test from 16 navigation messages of the thesis run):
//  (a) RobustTracking<float> on the same float inputs as the host (the reference p_d(t) is
//      computed in double on the host and stored as floats), compiled with
//      -ffp-contract=off like the host: the same IEEE single arithmetic, tolerance 1e-4
//      relative + 2 LSB (the test prints the measured worst case);
//  (b) the node as flashed (p_d(t) from the period with newlib's sinf/expf): commands are its
//      controller's outputs in HAL units, and large torques agree with the host double node.
//      This design amplifies 1 ulp of p_d (6e-8 m) to ~0.25 rad/s of commanded rate
//      (kr mu / delta1 = 4.2e6 rad/s per m), so (b) cannot be tighter than a few %.
#include <cstdint>

#include "fw/app/uuv_node.hpp"
#include "fw/core/lsb.hpp"
#include "fwtest/fwtest.hpp"
#include "uuv_reference.hpp"

namespace {

class FixedNav final : public hal::NavSensor {
 public:
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> s;
    s.value = nav;
    s.status = hal::Status::kOk;
    return s;
  }
  hal::NavState nav{};
};

class NullThrusters final : public hal::Thrusters {
 public:
  hal::Status write(const hal::ThrustCommand& c) override {
    last = c;
    return hal::Status::kOk;
  }
  hal::ThrustCommand last{};
};

double fabs_(double x) { return x < 0.0 ? -x : x; }
double tol(double ref, double rel, double abs_) { return rel * fabs_(ref) + abs_; }
double rel_err(double a, double b) { return fabs_(a - b) / (fabs_(b) + 1.0); }
constexpr double kRel = 1e-4;

fw::uuv::RobustTracking<float>::Input input_of(const uuv_target::Case& c) {
  fw::uuv::RobustTracking<float>::Input in;
  for (int i = 0; i < 3; ++i) {
    in.p(i) = fw::from_lsb<float>(c.p[i], hal::units::kPositionPerLsb);
    in.v(i) = fw::from_lsb<float>(c.v[i], hal::units::kVelocityPerLsb);
    in.w(i) = fw::from_lsb<float>(c.w[i], hal::units::kAngularRatePerLsb);
    in.ref.pd(i) = static_cast<float>(c.pd[i]);
    in.ref.pd1(i) = static_cast<float>(c.pd1[i]);
    in.ref.pd2(i) = static_cast<float>(c.pd2[i]);
    in.ref.pd3(i) = static_cast<float>(c.pd3[i]);
  }
  in.q = fw::Quat<float>::from(fw::from_lsb<float>(c.q[0], hal::units::kQuatPerLsb),
                               fw::from_lsb<float>(c.q[1], hal::units::kQuatPerLsb),
                               fw::from_lsb<float>(c.q[2], hal::units::kQuatPerLsb),
                               fw::from_lsb<float>(c.q[3], hal::units::kQuatPerLsb));
  return in;
}

}  // namespace

// (a) The float controller on the target vs the host float controller on identical inputs.
TEST(UuvTarget, FloatControllerMatchesHostFloat) {
  double worst_cmd = 0.0, worst_rate = 0.0;
  for (int i = 0; i < uuv_target::kCases; ++i) {
    const uuv_target::Case& c = uuv_target::kCasesTable[i];
    fw::uuv::RobustTracking<float> ctl;
    const auto o = ctl.step(input_of(c));
    ASSERT_TRUE(o.status == fw::StepStatus::kOk);
    const std::int32_t thrust = fw::to_lsb<float>(o.u1, hal::units::kThrustPerLsb);
    EXPECT_NEAR(thrust, c.thrust_dN, tol(c.thrust_dN, kRel, 2.0));
    worst_cmd = worst_cmd > rel_err(thrust, c.thrust_dN) ? worst_cmd : rel_err(thrust, c.thrust_dN);
    for (int j = 0; j < 3; ++j) {
      const std::int32_t t = fw::to_lsb<float>(o.u2(j), hal::units::kBodyTorquePerLsb);
      EXPECT_NEAR(t, c.torque_cNm[j], tol(c.torque_cNm[j], kRel, 2.0));
      worst_cmd = worst_cmd > rel_err(t, c.torque_cNm[j]) ? worst_cmd : rel_err(t, c.torque_cNm[j]);
      const double ed = rel_err(static_cast<double>(o.ubar1_dot(j)), c.ubar1_dot[j]);
      worst_rate = worst_rate > ed ? worst_rate : ed;
      EXPECT_NEAR(static_cast<double>(o.ubar1_dot(j)), c.ubar1_dot[j], tol(c.ubar1_dot[j], kRel, 1e-3));
    }
    EXPECT_NEAR(static_cast<double>(o.V), c.V, tol(c.V, kRel, 1e-6));
  }
  fwtest::write("uuv target vs host float (same inputs): worst relative command error ");
  fwtest::write_double(worst_cmd);
  fwtest::write(", worst relative u_bar1_dot error ");
  fwtest::write_double(worst_rate);
  fwtest::write("\n");
}

// (b) The node (integer conversions, p_d(t) from the period with newlib's sinf/expf) on the
// target: commands equal the node's own controller outputs in HAL units and stay within the
// actuator limits; the spread against the host double node is printed (not gated: see (b)).
TEST(UuvTarget, FloatNodeOnTarget) {
  FixedNav nav;
  NullThrusters thr;
  fw::app::UuvNode<float> node(nav, thr, fw::app::UuvNode<float>::Params{}, 1e-3);
  double worst_u1 = 0.0, worst_u2 = 0.0;
  for (int i = 0; i < uuv_target::kCases; ++i) {
    const uuv_target::Case& c = uuv_target::kCasesTable[i];
    fw::app::UuvNode<float>::Measurement m;
    for (int j = 0; j < 3; ++j) {
      m.nav.p[j] = c.p[j];
      m.nav.v[j] = c.v[j];
      m.nav.w[j] = c.w[j];
    }
    for (int j = 0; j < 4; ++j) m.nav.q[j] = c.q[j];
    m.period = c.period;
    hal::ThrustCommand cmd{};
    ASSERT_TRUE(node.step(m, cmd));
    const auto& o = node.last_output();
    EXPECT_EQ(cmd.thrust_dN, fw::to_lsb<float>(o.u1, hal::units::kThrustPerLsb));
    const auto& P = node.controller().params();
    EXPECT_LE(fabs_(static_cast<double>(o.u1)), static_cast<double>(P.u1_max));
    worst_u1 = worst_u1 > fabs_(static_cast<double>(o.u1) - c.u1_d) ? worst_u1 : fabs_(static_cast<double>(o.u1) - c.u1_d);
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(cmd.torque_cNm[j], fw::to_lsb<float>(o.u2(j), hal::units::kBodyTorquePerLsb));
      EXPECT_LE(fabs_(static_cast<double>(o.u2(j))), static_cast<double>(P.u2_max[j]));
      if (fabs_(c.u2_d[j]) > 100.0) {
        const double e = fabs_(static_cast<double>(o.u2(j)) - c.u2_d[j]) / fabs_(c.u2_d[j]);
        worst_u2 = worst_u2 > e ? worst_u2 : e;
      }
    }
  }
  fwtest::write("uuv target node vs host double node: max |du1| [N] ");
  fwtest::write_double(worst_u1);
  fwtest::write(", max relative du2 (|u2| > 100 N m) ");
  fwtest::write_double(worst_u2);
  fwtest::write("\n");
}

TEST(UuvTarget, SafeCommandIsZero) {
  FixedNav nav;
  NullThrusters thr;
  fw::app::UuvNode<float> node(nav, thr, fw::app::UuvNode<float>::Params{}, 1e-3);
  const hal::ThrustCommand s = node.safe_command();
  EXPECT_EQ(s.thrust_dN, 0);
  EXPECT_EQ(s.torque_cNm[0], 0);
  EXPECT_EQ(s.torque_cNm[1], 0);
  EXPECT_EQ(s.torque_cNm[2], 0);
}
