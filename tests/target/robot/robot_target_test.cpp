// The float controllers inside QEMU (mps2-an386, Cortex-M4F): 200 closed-loop steps of each
// controller on the embedded arm model (embedded_loop.hpp), compared with
//  (a) the same float loop computed on the host (robot_reference.hpp, generated and kept
//      current by the host test robot_target_reference_test), tolerance 1e-4 relative:
//      only libm (newlib vs glibc sinf/expf/logf) and instruction selection differ;
//  (b) the double controller run on the target in the same test (float vs double on the
//      host differ by < 1.2e-7 rad in q and < 5e-6 in θ̂, 1e-8 N·m torque: tolerances
//      below are ~10x that).
#include "embedded_loop.hpp"
#include "fwtest/fwtest.hpp"
#include "robot_reference.hpp"

namespace {
double fabs_(double x) { return x < 0.0 ? -x : x; }
double tol(double ref, double rel, double abs_) { return rel * fabs_(ref) + abs_; }

void check_against(const robot_target::Result& r, const robot_target::Reference& ref) {
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(r.q[i], ref.q[i], tol(ref.q[i], 1e-4, 1e-6));
    EXPECT_NEAR(r.qd[i], ref.qd[i], tol(ref.qd[i], 1e-4, 1e-5));
    EXPECT_NEAR(r.tau[i], ref.tau[i], tol(ref.tau[i], 1e-4, 1e-4));
  }
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(r.theta[i], ref.theta[i], tol(ref.theta[i], 1e-4, 1e-6));
  EXPECT_EQ(r.failures, 0);
}

void check_float_vs_double(const robot_target::Result& f, const robot_target::Result& d) {
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(f.q[i], d.q[i], 2e-6);
    EXPECT_NEAR(f.tau[i], d.tau[i], 1e-3);
  }
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(f.theta[i], d.theta[i], 1e-4);
  EXPECT_EQ(d.failures, 0);
}
}  // namespace

TEST(RobotTarget, VfcFloatClosedLoopMatchesHost) {
  const robot_target::Result f = robot_target::vfc_float();
  check_against(f, robot_target::kVfcFloat);
  check_float_vs_double(f, robot_target::vfc_double());
}

TEST(RobotTarget, NfFloatClosedLoopMatchesHost) {
  const robot_target::Result f = robot_target::nf_float();
  check_against(f, robot_target::kNfFloat);
  check_float_vs_double(f, robot_target::nf_double());
}
