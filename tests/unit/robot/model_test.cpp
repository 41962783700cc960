// Two-link model (2.45)-(2.52): Property 2 (2.3), the regressors (2.8)/(2.28) and the
// kinematics, checked numerically (the signs of (2.47) were inferred). Dual test.
#include <cmath>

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

namespace {
// The kinematics and model terms as they were before ArmTrig: sin/cos evaluated
// inside every function. Kept verbatim as the reference the cached form must reproduce.
namespace direct {
using fw::robot::ArmGeometry;
Mat2<double> mass_matrix(const Theta<double>& th, const D2& q) {
  const double c2 = std::cos(q(1));
  Mat2<double> m;
  m << th(0) + 2.0 * th(1) * c2, th(2) + th(1) * c2, th(2) + th(1) * c2, th(2);
  return m;
}
Mat2<double> coriolis(const Theta<double>& th, const D2& q, const D2& qd) {
  const double ps = th(1) * std::sin(q(1));
  Mat2<double> v;
  v << -ps * qd(1), -ps * (qd(0) + qd(1)), ps * qd(0), 0.0;
  return v;
}
fw::robot::Regressor<double> regressor(const D2& q, const D2& qd, const D2& a, const D2& b, const D2& c) {
  const double c2 = std::cos(q(1));
  const double s2 = std::sin(q(1));
  fw::robot::Regressor<double> y = fw::robot::Regressor<double>::Zero();
  y(0, 0) = a(0);
  y(0, 1) = 2.0 * c2 * a(0) + c2 * a(1);
  y(0, 2) = a(1);
  y(1, 1) = c2 * a(0);
  y(1, 2) = a(0) + a(1);
  y(0, 1) += -s2 * qd(1) * b(0) - s2 * (qd(0) + qd(1)) * b(1);
  y(1, 1) += s2 * qd(0) * b(0);
  y(0, 3) = c(0);
  y(1, 4) = c(1);
  return y;
}
D2 forward_kinematics(const ArmGeometry<double>& g, const D2& q) {
  const double q12 = q(0) + q(1);
  return D2(g.l1 * std::cos(q(0)) + g.l2 * std::cos(q12), g.l1 * std::sin(q(0)) + g.l2 * std::sin(q12));
}
Mat2<double> jacobian(const ArmGeometry<double>& g, const D2& q) {
  const double q12 = q(0) + q(1);
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s12 = std::sin(q12), c12 = std::cos(q12);
  Mat2<double> j;
  j << -g.l1 * s1 - g.l2 * s12, -g.l2 * s12, g.l1 * c1 + g.l2 * c12, g.l2 * c12;
  return j;
}
Mat2<double> jacobian_partial(const ArmGeometry<double>& g, const D2& q, int k) {
  const double q12 = q(0) + q(1);
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s12 = std::sin(q12), c12 = std::cos(q12);
  Mat2<double> d;
  if (k == 0) {
    d << -g.l1 * c1 - g.l2 * c12, -g.l2 * c12, -g.l1 * s1 - g.l2 * s12, -g.l2 * s12;
  } else {
    d << -g.l2 * c12, -g.l2 * c12, -g.l2 * s12, -g.l2 * s12;
  }
  return d;
}
}  // namespace direct

double g_max_trig_diff = 0.0;  ///< largest |cached - direct| seen by count_bit_differences
template <typename A, typename B>
int count_bit_differences(const A& a, const B& b) {
  int n = 0;
  for (int i = 0; i < a.rows(); ++i) {
    for (int j = 0; j < a.cols(); ++j) {
      n += (a(i, j) == b(i, j)) ? 0 : 1;
      g_max_trig_diff = std::fmax(g_max_trig_diff, std::fabs(a(i, j) - b(i, j)));
    }
  }
  return n;
}
}  // namespace

// The kinematics and model terms evaluated once from ArmTrig (sin/cos of q1, q2,
// q1 + q2 computed once per step) equal the direct evaluation to the last bit on the host
// (glibc), so the controllers' results in double are unchanged. On the target GCC fuses
// sin(x), cos(x) of one argument into newlib's sincos(), which may differ from sin/cos in the
// last bit: there the bound is 1e-14 (measured on mps2-an385: 2 of 16200 entries differ,
// by at most 5.5e-17; printed as [robot-trig]). A one-ulp perturbation is detected on both.
TEST(RobotModel, TrigCacheBitIdenticalToDirectEvaluation) {
  const fw::robot::ArmGeometry<double> g;
  robot_test::Lcg r(7);
  int diffs = 0;
  for (int n = 0; n < 300; ++n) {
    const Theta<double> th = rand_theta(r);
    const D2 q = rand2(r, -3.0, 3.0), qd = rand2(r, -5.0, 5.0);
    const D2 a = rand2(r, -5.0, 5.0), b = rand2(r, -5.0, 5.0), c = rand2(r, -5.0, 5.0);
    const fw::robot::ArmTrig<double> t = fw::robot::arm_trig(q);
    diffs += count_bit_differences(fw::robot::forward_kinematics(g, t), direct::forward_kinematics(g, q));
    diffs += count_bit_differences(fw::robot::jacobian(g, t), direct::jacobian(g, q));
    for (int k = 0; k < 2; ++k) {
      diffs += count_bit_differences(fw::robot::jacobian_partial(g, t, k), direct::jacobian_partial(g, q, k));
    }
    const Mat2<double> jdot_direct = direct::jacobian_partial(g, q, 0) * qd(0) + direct::jacobian_partial(g, q, 1) * qd(1);
    diffs += count_bit_differences(fw::robot::jacobian_dot(g, t, qd), jdot_direct);
    Mat2<double> jvp;
    jvp.col(0) = direct::jacobian_partial(g, q, 0) * a;
    jvp.col(1) = direct::jacobian_partial(g, q, 1) * a;
    diffs += count_bit_differences(fw::robot::jacobian_times_vector_partial(g, t, a), jvp);
    diffs += count_bit_differences(fw::robot::mass_matrix(th, t), direct::mass_matrix(th, q));
    diffs += count_bit_differences(fw::robot::coriolis(th, t, qd), direct::coriolis(th, q, qd));
    diffs += count_bit_differences(fw::robot::regressor(t, qd, a, b, c), direct::regressor(q, qd, a, b, c));
    // the q overloads go through arm_trig as well
    diffs += count_bit_differences(fw::robot::jacobian(g, q), direct::jacobian(g, q));
    diffs += count_bit_differences(fw::robot::regressor(q, qd, a, b, c), direct::regressor(q, qd, a, b, c));
  }
#ifdef FWTEST_TARGET
  fwtest::write("[robot-trig] cached vs direct: entries differing ");
  fwtest::write_int(diffs);
  fwtest::write(", max |diff| x 1e18 = ");
  fwtest::write_int(static_cast<long long>(g_max_trig_diff * 1e18));
  fwtest::write("\n");
  EXPECT_LE(g_max_trig_diff, 1e-14);
#else
  EXPECT_EQ(diffs, 0);
#endif
  // The comparison can fail: one ulp in a cached value is seen.
  const D2 q(0.4, 1.9);
  fw::robot::ArmTrig<double> t = fw::robot::arm_trig(q);
  t.c12 = std::nextafter(t.c12, 2.0);
  EXPECT_GT(count_bit_differences(fw::robot::jacobian(g, t), direct::jacobian(g, q)), 0);
}


// arm_trig in fixed point takes sin/cos of q1 + q2 from those of q1 and q2 (math::sin_cos_sum:
// the angle-sum identity, the two raw products of each summed exactly and rounded once). Bound
// against the double functions of the exact sum of the stored angles: 4 LSB (inputs about 1
// LSB each, weighted by |sin| + |cos| <= sqrt 2 per pair, and one rounding: at most 3.3).
// q1, q2 in [-3.3, 3.3] rad (beyond the joints' travel) and the multiples of pi/4, where
// sin/cos pass through 0 and +-1; the maximum is printed as [robot-trig-sum] on the target.
TEST(RobotModel, AngleSumTrigWithinBound) {
  robot_test::Lcg r(11);
  double worst = 0.0;
  using X = fw::RobotFixed;
  for (int n = 0; n < 4000; ++n) {
    double a = r.uniform(-3.3, 3.3), b = r.uniform(-3.3, 3.3);
    if (n < 81) {
      a = (n / 9 - 4) * 0.78539816339744831;
      b = (n % 9 - 4) * 0.78539816339744831;
    }
    const fw::Vec2<X> q{X(a), X(b)};
    const fw::robot::ArmTrig<X> t = fw::robot::arm_trig(q);
    const double sum = q(0).to_double() + q(1).to_double();
    worst = std::fmax(worst, std::fabs(t.s12.to_double() - std::sin(sum)) / X::lsb());
    worst = std::fmax(worst, std::fabs(t.c12.to_double() - std::cos(sum)) / X::lsb());
  }
#ifdef FWTEST_TARGET
  fwtest::write("[robot-trig-sum] fixed max |err| x 1000 LSB = ");
  fwtest::write_int(static_cast<long long>(worst * 1000.0));
  fwtest::write("\n");
#endif
  EXPECT_LE(worst, 4.0);
  EXPECT_GT(worst, 0.0);  // the roundings are seen: the comparison is not of a value with itself
}
