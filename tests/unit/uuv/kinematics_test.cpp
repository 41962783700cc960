// UUV-specific rotation/quaternion identities (core's quaternion_test proves R_dot = R S(w)
// and |q| invariance for fw::quat_rate): the plant's RK4 keeps R orthonormal over a long
// tumbling run, p_dot = R v in the plant, and the input map of (4.16)-(4.17).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "fw/core/quaternion.hpp"
#include "sim/uuv/plant.hpp"

using sim::uuv::Plant;
using sim::uuv::PlantParams;
using sim::uuv::PlantState;
using V3 = fw::Vec3<double>;

TEST(UuvKinematics, PlantKeepsRotationOrthonormal) {
  PlantParams p;
  PlantState x;
  x.q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);
  x.w = V3(3.0, -5.0, 8.0);
  x.v = V3(0.5, 0.2, -0.1);
  for (int k = 0; k < 10000; ++k) x = Plant::integrate(p, x, 50.0, V3(10.0, -20.0, 5.0), 1e-3, 2);
  const fw::Mat3<double> r = fw::rotation(x.q);
  EXPECT_LT((r.transpose() * r - fw::Mat3<double>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(x.q.squared_norm(), 1.0, 1e-14);
}

TEST(UuvKinematics, PlantPositionRateIsRv) {
  PlantParams p;
  PlantState x;
  x.q = fw::Quat<double>::from(0.9486, 0.1826, 0.1826, 0.1826);
  x.q.normalize();
  x.v = V3(0.3, -0.2, 0.1);
  x.w = V3(0.1, 0.4, -0.2);
  const auto d = Plant::deriv(p, x.pack(), 0.0, V3::Zero());
  EXPECT_LT((d.segment<3>(0) - fw::rotation(x.q) * x.v).norm(), 1e-15);
  // R(q) with q = (cos a/2, sin a/2 z): a body x-velocity points along (cos a, sin a, 0).
  const double a = 0.6;
  const auto qz = fw::Quat<double>::from(std::cos(a / 2), 0.0, 0.0, std::sin(a / 2));
  const V3 pv = fw::rotation(qz) * V3(1.0, 0.0, 0.0);
  EXPECT_NEAR(pv(0), std::cos(a), 1e-15);
  EXPECT_NEAR(pv(1), std::sin(a), 1e-15);
}

// (4.16)-(4.17): B1 u1 + S(w) delta = B1 u1 - S(delta) w = Bd [u1 w2 w3]'.
TEST(UuvKinematics, InputMapBdelta) {
  const double d1 = 0.1, u1 = 7.0;
  const V3 w(0.3, -1.1, 2.4);
  const V3 delta(d1, 0.0, 0.0);
  fw::Mat3<double> bd;
  bd << 1, 0, 0, 0, 0, d1, 0, -d1, 0;
  const V3 lhs = V3(u1, 0.0, 0.0) + fw::skew(w) * delta;
  EXPECT_LT((lhs - (V3(u1, 0, 0) - fw::skew(delta) * w)).norm(), 1e-15);
  EXPECT_LT((lhs - bd * V3(u1, w(1), w(2))).norm(), 1e-15);
}
