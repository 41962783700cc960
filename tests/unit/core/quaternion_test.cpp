#include <Eigen/Geometry>
#include <Eigen/LU>

#include "fw/core/quaternion.hpp"
#include "fwtest/fwtest.hpp"

namespace {
fw::Quat<double> sample_q() {
  auto q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);  // thesis (4.47)
  q.normalize();
  return q;
}
double max_abs(const fw::Mat3<double>& m) { return m.cwiseAbs().maxCoeff(); }
}  // namespace

TEST(Quaternion, RotationIsOrthonormalAndTransposeMatches) {
  const auto q = sample_q();
  const fw::Mat3<double> r = fw::rotation(q);
  EXPECT_LT(max_abs(r * r.transpose() - fw::Mat3<double>::Identity()), 1e-14);
  EXPECT_LT(max_abs(fw::rotation_transpose(q) - r.transpose()), 1e-15);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
}

TEST(Quaternion, SkewIsCrossProduct) {
  fw::Vec3<double> a, b;
  a << 0.3, -1.2, 2.0;
  b << -0.5, 0.4, 0.9;
  EXPECT_LT((fw::skew(a) * b - a.cross(b)).cwiseAbs().maxCoeff(), 1e-15);
}

// (4.1) with (4.2): along q_dot = quat_rate(q, w), R_dot = R S(w) (4.6). Central
// difference of R along the kinematics.
TEST(Quaternion, KinematicsGiveRdotEqualsRSkewW) {
  const auto q = sample_q();
  fw::Vec3<double> w;
  w << 0.4, -0.3, 0.7;
  const double h = 1e-6;
  const auto d = fw::quat_rate(q, w);
  auto shifted = [&](double s) {
    fw::Quat<double> p;
    p.w = q.w + s * d.w;
    p.v = q.v + s * d.v;
    return fw::rotation(p);
  };
  const fw::Mat3<double> rdot = (shifted(h) - shifted(-h)) / (2.0 * h);
  EXPECT_LT(max_abs(rdot - fw::rotation(q) * fw::skew(w)), 1e-8);
}

// The unit norm is an invariant of (4.1): d/dt |q|^2 = 0.
TEST(Quaternion, KinematicsPreserveNorm) {
  const auto q = sample_q();
  fw::Vec3<double> w;
  w << 1.0, 2.0, -3.0;
  const auto d = fw::quat_rate(q, w);
  EXPECT_NEAR(q.w * d.w + q.v.dot(d.v), 0.0, 1e-15);
}

TEST(Quaternion, NormalizeRejectsDegenerate) {
  auto q = fw::Quat<float>::from(0.0f, 0.0f, 0.0f, 0.0f);
  EXPECT_FALSE(q.normalize());
  EXPECT_EQ(q.w, 1.0f);
}
