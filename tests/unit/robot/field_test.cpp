// Circular-contour velocity field (2.49)-(2.50), (A.2)-(A.3): derivatives against central
// finite differences, the field's geometry, and its failure statuses. Dual test.
#include "fw/control/robot/velocity_field.hpp"
#include "fwtest/fwtest.hpp"
#include "robot_test_util.hpp"

namespace {
using fw::Mat2;
using fw::Vec2;
using D2 = Vec2<double>;
using fw::robot::Status;
}  // namespace

// ∂ϑx/∂x against central differences at random task-space points off the contour.
TEST(ContourField, TaskJacobianAgainstFiniteDifferences) {
  const fw::robot::ContourFieldParams<double> p;
  robot_test::Lcg r(11);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    const D2 x(r.uniform(0.25, 0.85), r.uniform(-0.25, 0.35));
    fw::robot::TaskField<double> tf, tp, tm;
    if (fw::robot::contour_field_task(p, x, tf) != Status::kOk) continue;
    const double h = 1e-7;
    Mat2<double> fd;
    bool same_side = true;
    for (int k = 0; k < 2; ++k) {
      D2 e = D2::Zero();
      e(k) = h;
      fw::robot::contour_field_task(p, D2(x + e), tp);
      fw::robot::contour_field_task(p, D2(x - e), tm);
      if (tp.f * tm.f <= 0.0) same_side = false;
      fd.col(k) = (tp.v - tm.v) / (2.0 * h);
    }
    if (!same_side) continue;
    EXPECT_LT(robot_test::max_abs(Mat2<double>(fd - tf.dv_dx)), 1e-5 * (1.0 + robot_test::max_abs(fd)));
    ++checked;
  }
  EXPECT_GT(checked, 400);
}

// ∂ϑ/∂q = J⁻¹(∂ϑx/∂x J − [∂J/∂q_k ϑ]) against central differences of ϑ(q) = J⁻¹ϑx(x(q)).
TEST(ContourField, JointJacobianAgainstFiniteDifferences) {
  const fw::robot::ArmGeometry<double> g;
  const fw::robot::ContourFieldParams<double> p;
  robot_test::Lcg r(12);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    const D2 q(r.uniform(-1.2, 1.2), r.uniform(0.3, 2.8));
    fw::robot::JointField<double> jf, jp, jm;
    if (fw::robot::contour_field_joint(g, p, q, 1e-3, jf) != Status::kOk) continue;
    const double h = 1e-7;
    Mat2<double> fd;
    bool ok = true;
    for (int k = 0; k < 2; ++k) {
      D2 e = D2::Zero();
      e(k) = h;
      ok = ok && fw::robot::contour_field_joint(g, p, D2(q + e), 1e-3, jp) == Status::kOk;
      ok = ok && fw::robot::contour_field_joint(g, p, D2(q - e), 1e-3, jm) == Status::kOk;
      if (jp.f * jm.f <= 0.0) ok = false;
      fd.col(k) = (jp.v - jm.v) / (2.0 * h);
    }
    if (!ok) continue;
    EXPECT_LT(robot_test::max_abs(Mat2<double>(fd - jf.dv_dq)), 1e-5 * (1.0 + robot_test::max_abs(fd)));
    EXPECT_LT(robot_test::max_abs(D2(fw::robot::jacobian(g, q) * jf.v - jf.vx)), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 400);
}

// On the contour the field is tangential with speed c0 (counter-clockwise); off it, the
// normal component points towards the contour.
TEST(ContourField, GeometryOnAndOffContour) {
  const fw::robot::ContourFieldParams<double> p;
  for (int n = 0; n < 16; ++n) {
    const double a = 0.3927 * n;
    const D2 u(fw::cos(a), fw::sin(a));
    fw::robot::TaskField<double> tf;
    ASSERT_TRUE(fw::robot::contour_field_task(p, D2(D2(p.xc1, p.xc2) + p.r0 * u), tf) == Status::kOk);
    EXPECT_NEAR(tf.v.norm(), p.c0, 1e-12);
    EXPECT_NEAR(tf.v.dot(u), 0.0, 1e-12);
    EXPECT_GT(u(0) * tf.v(1) - u(1) * tf.v(0), 0.0);  // counter-clockwise
    fw::robot::contour_field_task(p, D2(D2(p.xc1, p.xc2) + 1.3 * p.r0 * u), tf);
    EXPECT_LT(tf.v.dot(u), 0.0);
    fw::robot::contour_field_task(p, D2(D2(p.xc1, p.xc2) + 0.7 * p.r0 * u), tf);
    EXPECT_GT(tf.v.dot(u), 0.0);
  }
}

// The field is undefined at the contour centre and ϑ(q) at a singular Jacobian: status.
TEST(ContourField, FailureStatuses) {
  const fw::robot::ArmGeometry<double> g;
  const fw::robot::ContourFieldParams<double> p;
  fw::robot::TaskField<double> tf;
  EXPECT_TRUE(fw::robot::contour_field_task(p, D2(p.xc1, p.xc2), tf) == Status::kFieldSingular);
  fw::robot::JointField<double> jf;
  EXPECT_TRUE(fw::robot::contour_field_joint(g, p, D2(0.1, 0.0), 1e-3, jf) == Status::kSingularJacobian);
  EXPECT_TRUE(fw::robot::contour_field_joint(g, p, D2(0.1, 3.14159265358979), 1e-3, jf) == Status::kSingularJacobian);
}

namespace {
// ∂ϑx/∂x as the plain matrix expression (I and R as matrices). The entry-wise
// form in contour_field_task must reproduce it exactly.
template <typename S>
Mat2<S> dv_dx_matrix_form(const fw::robot::ContourFieldParams<S>& p, const Vec2<S>& x) {
  Vec2<S> e;
  e(0) = x(0) - p.xc1;
  e(1) = x(1) - p.xc2;
  const S n2 = fw::squared_norm(e);  // as contour_field_task
  const S n = fw::sqrt(n2);
  const S f = n2 - p.r0 * p.r0;
  const S af = fw::abs(f);
  const S sf = fw::sign(f);
  const S g = S(2) * n;
  const S kx = p.k0 / (af * g + p.eps);
  const S cx = p.c0 * fw::robot::math::exp(-p.mu * af) / g;
  Vec2<S> re;
  re(0) = -e(1);
  re(1) = e(0);
  Mat2<S> r;
  r << S(0), S(-1), S(1), S(0);
  const Vec2<S> grad_f = e * S(2);
  const Vec2<S> grad_af = grad_f * sf;
  const Vec2<S> grad_g = e * (S(2) / n);
  const Vec2<S> grad_k = (grad_af * g + grad_g * af) * (-kx * kx / p.k0);
  const Vec2<S> grad_c = (grad_af * (-p.mu) - grad_g / g) * cx;
  return e * (grad_k * f + grad_f * kx).transpose() * S(-2) - Mat2<S>::Identity() * (S(2) * kx * f) +
         re * grad_c.transpose() * S(2) + r * (S(2) * cx);
}
template <typename S>
int dv_dx_mismatches(int& checked) {
  const fw::robot::ContourFieldParams<S> p;
  robot_test::Lcg r(23);
  int bad = 0;
  for (int n = 0; n < 400; ++n) {
    Vec2<S> x;
    x(0) = S(r.uniform(0.25, 0.85));
    x(1) = S(r.uniform(-0.25, 0.35));
    fw::robot::TaskField<S> tf;
    if (fw::robot::contour_field_task(p, x, tf) != Status::kOk) continue;
    const Mat2<S> m = dv_dx_matrix_form(p, x);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) bad += (m(i, j) == tf.dv_dx(i, j)) ? 0 : 1;
    ++checked;
  }
  return bad;
}
}  // namespace

// The entry-wise −2Kf I + 2c R in ∂ϑx/∂x equals the matrix expression to the last
// bit in double and in the robot's fixed point (same operations in the same order).
TEST(ContourField, EntrywiseDvDxEqualsMatrixForm) {
  int checked = 0;
  EXPECT_EQ(dv_dx_mismatches<double>(checked), 0);
  EXPECT_EQ(dv_dx_mismatches<fw::RobotFixed>(checked), 0);
  EXPECT_GT(checked, 700);
  // the comparison can fail: a different contour radius changes every entry
  fw::robot::ContourFieldParams<double> p;
  const D2 x(0.7, 0.1);
  fw::robot::TaskField<double> tf;
  ASSERT_TRUE(fw::robot::contour_field_task(p, x, tf) == Status::kOk);
  p.r0 = 0.21;
  EXPECT_NE(dv_dx_matrix_form(p, x)(0, 0), tf.dv_dx(0, 0));
}
