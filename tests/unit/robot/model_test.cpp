// Two-link model (2.45)-(2.52): Property 2 (2.3), the regressors (2.8)/(2.28) and the
// kinematics, checked numerically (the signs of (2.47) were inferred). Dual test.
#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/two_link_model.hpp"
#include "fw/control/robot/velocity_field.hpp"
#include "fwtest/fwtest.hpp"
#include "robot_test_util.hpp"

namespace {
using fw::Mat2;
using fw::Vec2;
using fw::robot::Theta;
using D2 = Vec2<double>;

D2 rand2(robot_test::Lcg& r, double lo, double hi) { return D2(r.uniform(lo, hi), r.uniform(lo, hi)); }
Theta<double> rand_theta(robot_test::Lcg& r) {
  Theta<double> t;
  for (int i = 0; i < 5; ++i) t(i) = r.uniform(0.05, 3.0);
  return t;
}
}  // namespace

// (2.3): Ṁ − 2Vm is skew-symmetric, and mass_matrix_dot is the time derivative of M.
TEST(RobotModel, SkewSymmetryProperty2_3) {
  robot_test::Lcg r(1);
  for (int n = 0; n < 200; ++n) {
    const Theta<double> th = rand_theta(r);
    const D2 q = rand2(r, -3.0, 3.0), qd = rand2(r, -5.0, 5.0);
    const Mat2<double> s = fw::robot::mass_matrix_dot(th, q, qd) - 2.0 * fw::robot::coriolis(th, q, qd);
    EXPECT_LT(robot_test::max_abs(Mat2<double>(s + s.transpose())), 1e-12);
    const double h = 1e-6;
    const Mat2<double> fd =
        (fw::robot::mass_matrix(th, D2(q + h * qd)) - fw::robot::mass_matrix(th, D2(q - h * qd))) / (2.0 * h);
    EXPECT_LT(robot_test::max_abs(Mat2<double>(fd - fw::robot::mass_matrix_dot(th, q, qd))), 1e-7);
  }
  // A wrong sign in Vm (the thesis text lost them) breaks the property: the check can fail.
  const Theta<double> th = robot_test::theta_true();
  const D2 q(0.3, 0.9), qd(1.0, -2.0);
  Mat2<double> vm = fw::robot::coriolis(th, q, qd);
  vm(1, 0) = -vm(1, 0);
  const Mat2<double> s = fw::robot::mass_matrix_dot(th, q, qd) - 2.0 * vm;
  EXPECT_GT(robot_test::max_abs(Mat2<double>(s + s.transpose())), 1e-3);
}

// Y(q, q̇; a, b, c) θ = M a + Vm b + Fd c for random states and parameters.
TEST(RobotModel, RegressorIsLinearParameterisation) {
  robot_test::Lcg r(2);
  for (int n = 0; n < 200; ++n) {
    const Theta<double> th = rand_theta(r);
    const D2 q = rand2(r, -3.0, 3.0), qd = rand2(r, -5.0, 5.0);
    const D2 a = rand2(r, -5.0, 5.0), b = rand2(r, -5.0, 5.0), c = rand2(r, -5.0, 5.0);
    const D2 lhs = fw::robot::regressor(q, qd, a, b, c) * th;
    const D2 rhs = fw::robot::mass_matrix(th, q) * a + fw::robot::coriolis(th, q, qd) * b + fw::robot::friction(th) * c;
    EXPECT_LT(robot_test::max_abs(D2(lhs - rhs)), 1e-12);
  }
}

// (2.8): Y1 θ = M (∂ϑ/∂q) q̇ + Vm ϑ + Fd q̇, with ∂ϑ/∂q q̇ = d/dt ϑ(q(t)) by finite differences.
TEST(RobotModel, Y1ThetaEqualsModelExpression) {
  robot_test::Lcg r(3);
  const fw::robot::ArmGeometry<double> g;
  const fw::robot::ContourFieldParams<double> fp;
  int checked = 0;
  for (int n = 0; n < 300; ++n) {
    const Theta<double> th = rand_theta(r);
    const D2 q(r.uniform(-1.0, 1.0), r.uniform(0.5, 2.6)), qd = rand2(r, -2.0, 2.0);
    fw::robot::JointField<double> jf, jp, jm;
    if (fw::robot::contour_field_joint(g, fp, q, 1e-3, jf) != fw::robot::Status::kOk) continue;
    const double h = 1e-7;
    if (fw::robot::contour_field_joint(g, fp, D2(q + h * qd), 1e-3, jp) != fw::robot::Status::kOk) continue;
    if (fw::robot::contour_field_joint(g, fp, D2(q - h * qd), 1e-3, jm) != fw::robot::Status::kOk) continue;
    if (jp.f * jm.f <= 0.0) continue;  // ∂ϑ/∂q jumps across the contour (kink of c(x))
    const D2 vdot = (jp.v - jm.v) / (2.0 * h);
    const D2 y1 = fw::robot::regressor(q, qd, D2(jf.dv_dq * qd), jf.v, qd) * th;
    const D2 model = fw::robot::mass_matrix(th, q) * vdot + fw::robot::coriolis(th, q, qd) * jf.v +
                     fw::robot::friction(th) * qd;
    EXPECT_LT(robot_test::max_abs(D2(y1 - model)), 1e-5 * (1.0 + robot_test::max_abs(model)));
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

// (2.28) in the task-space form: J⁻ᵀ Y(q,q̇;a,b,c) θ = Mx H ẋ + Cx ∇φ − Fx ẋ with
// Mx = J⁻ᵀ M J⁻¹, Cx = J⁻ᵀ (Vm − M J⁻¹ J̇) J⁻¹, Fx = J⁻ᵀ Fd J⁻¹; and Ṁx − 2Cx is skew.
TEST(RobotModel, Y2ThetaEqualsTaskSpaceModelAndSkew) {
  using Nf = fw::robot::AdaptiveNavigation<double>;
  const Nf::Params p;
  robot_test::Lcg r(4);
  int checked = 0;
  for (int n = 0; n < 400; ++n) {
    const Theta<double> th = rand_theta(r);
    const D2 q(r.uniform(0.0, 1.4), r.uniform(-2.8, -0.6)), qd = rand2(r, -2.0, 2.0);
    Nf::Terms t;
    if (Nf::terms(p, q, qd, t) != fw::robot::Status::kOk) continue;
    const Mat2<double> jit = t.jinv.transpose();
    const Mat2<double> m = fw::robot::mass_matrix(th, q);
    const Mat2<double> mx = jit * m * t.jinv;
    const Mat2<double> jd = fw::robot::jacobian_dot(p.geometry, q, qd);
    const Mat2<double> cx = jit * (fw::robot::coriolis(th, q, qd) - m * t.jinv * jd) * t.jinv;
    const Mat2<double> fx = jit * fw::robot::friction(th) * t.jinv;
    const D2 lhs = jit * t.yq * th;
    const D2 rhs = mx * t.hess * t.xd + cx * t.grad - fx * t.xd;
    EXPECT_LT(robot_test::max_abs(D2(lhs - rhs)), 1e-9 * (1.0 + robot_test::max_abs(rhs)));
    // Ṁx along the motion by central differences.
    const double h = 1e-6;
    auto mx_at = [&](const D2& qq) {
      Mat2<double> ji = Mat2<double>::Identity();
      fw::inverse2(fw::robot::jacobian(p.geometry, qq), ji, 0.0);
      return Mat2<double>(ji.transpose() * fw::robot::mass_matrix(th, qq) * ji);
    };
    const Mat2<double> mxd = (mx_at(D2(q + h * qd)) - mx_at(D2(q - h * qd))) / (2.0 * h);
    const Mat2<double> s = mxd - 2.0 * cx;
    EXPECT_LT(robot_test::max_abs(Mat2<double>(s + s.transpose())), 1e-5 * (1.0 + robot_test::max_abs(mxd)));
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// J = ∂x/∂q (2.52), ∂J/∂q_k and J̇ against central differences; det J = l1 l2 sin q2.
TEST(RobotModel, KinematicsAgainstFiniteDifferences) {
  const fw::robot::ArmGeometry<double> g;
  robot_test::Lcg r(5);
  const double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const D2 q = rand2(r, -3.0, 3.0), qd = rand2(r, -2.0, 2.0);
    const Mat2<double> j = fw::robot::jacobian(g, q);
    for (int k = 0; k < 2; ++k) {
      D2 e = D2::Zero();
      e(k) = h;
      const D2 col = (fw::robot::forward_kinematics(g, D2(q + e)) - fw::robot::forward_kinematics(g, D2(q - e))) / (2.0 * h);
      EXPECT_LT(robot_test::max_abs(D2(col - j.col(k))), 1e-8);
      const Mat2<double> dj = (fw::robot::jacobian(g, D2(q + e)) - fw::robot::jacobian(g, D2(q - e))) / (2.0 * h);
      EXPECT_LT(robot_test::max_abs(Mat2<double>(dj - fw::robot::jacobian_partial(g, q, k))), 1e-8);
    }
    const Mat2<double> jdot = (fw::robot::jacobian(g, D2(q + h * qd)) - fw::robot::jacobian(g, D2(q - h * qd))) / (2.0 * h);
    EXPECT_LT(robot_test::max_abs(Mat2<double>(jdot - fw::robot::jacobian_dot(g, q, qd))), 1e-8);
    EXPECT_NEAR(j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0), fw::robot::jacobian_det(g, q), 1e-12);
  }
}
