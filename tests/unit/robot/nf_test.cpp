// Sphere-world navigation function (2.54)-(2.55): the stable log-domain evaluation against
// the literal formula (double), ∇φ and H against central differences, the navigation-function
// properties, and float against the double reference over the free space. Dual test (the
// float accuracy is checked with the target's libm under QEMU as well).
#include <cmath>
#include <cstdio>

#include "fw/control/robot/navigation_function.hpp"
#include "fwtest/fwtest.hpp"
#include "robot_test_util.hpp"

namespace {
using fw::Mat2;
using fw::Vec2;
using D2 = Vec2<double>;
using fw::robot::Status;
using World = fw::robot::SphereWorld<double>;

/// The literal (2.54) in double: the reference.
double phi_literal(const World& w, const D2& x) {
  double beta = w.r0 * w.r0 - (x(0) - w.c01) * (x(0) - w.c01) - (x(1) - w.c02) * (x(1) - w.c02);
  for (int i = 0; i < World::kObstacles; ++i)
    beta *= (x(0) - w.cx[i]) * (x(0) - w.cx[i]) + (x(1) - w.cy[i]) * (x(1) - w.cy[i]) - w.r[i] * w.r[i];
  const double gd = (x(0) - w.goal1) * (x(0) - w.goal1) + (x(1) - w.goal2) * (x(1) - w.goal2);
  return gd / std::pow(std::pow(gd, w.kappa) + beta, 1.0 / w.kappa);
}

fw::robot::SphereWorld<float> to_float(const World& w) {
  fw::robot::SphereWorld<float> f;
  f.goal1 = static_cast<float>(w.goal1);
  f.goal2 = static_cast<float>(w.goal2);
  f.c01 = static_cast<float>(w.c01);
  f.c02 = static_cast<float>(w.c02);
  f.r0 = static_cast<float>(w.r0);
  for (int i = 0; i < World::kObstacles; ++i) {
    f.cx[i] = static_cast<float>(w.cx[i]);
    f.cy[i] = static_cast<float>(w.cy[i]);
    f.r[i] = static_cast<float>(w.r[i]);
  }
  f.kappa = static_cast<float>(w.kappa);
  return f;
}
World to_double(const fw::robot::SphereWorld<float>& f) {
  World w;
  w.goal1 = f.goal1;
  w.goal2 = f.goal2;
  w.c01 = f.c01;
  w.c02 = f.c02;
  w.r0 = f.r0;
  for (int i = 0; i < World::kObstacles; ++i) {
    w.cx[i] = f.cx[i];
    w.cy[i] = f.cy[i];
    w.r[i] = f.r[i];
  }
  w.kappa = f.kappa;
  return w;
}
}  // namespace

// φ (stable) equals the literal formula, ∇φ equals central differences of the literal φ and
// H equals central differences of ∇φ, at random points of the free space.
TEST(NavigationFunction, DerivativesAgainstFiniteDifferences) {
  const World w;
  robot_test::Lcg r(21);
  int checked = 0;
  for (int n = 0; n < 3000 && checked < 400; ++n) {
    const D2 x(r.uniform(w.c01 - w.r0, w.c01 + w.r0), r.uniform(w.c02 - w.r0, w.c02 + w.r0));
    fw::robot::NavValue<double> v;
    if (fw::robot::navigation_function(w, x, v) != Status::kOk || v.clearance < 2e-3) continue;
    EXPECT_NEAR(v.phi, phi_literal(w, x), 1e-12);
    const double h = 1e-6;
    D2 g;
    Mat2<double> hfd;
    for (int k = 0; k < 2; ++k) {
      D2 e = D2::Zero();
      e(k) = h;
      g(k) = (phi_literal(w, D2(x + e)) - phi_literal(w, D2(x - e))) / (2.0 * h);
      fw::robot::NavValue<double> vp, vm;
      fw::robot::navigation_function(w, D2(x + e), vp);
      fw::robot::navigation_function(w, D2(x - e), vm);
      hfd.col(k) = (vp.grad - vm.grad) / (2.0 * h);
    }
    EXPECT_LT(robot_test::max_abs(D2(g - v.grad)), 1e-6 * (1.0 + robot_test::max_abs(g)));
    EXPECT_LT(robot_test::max_abs(Mat2<double>(hfd - v.hess)), 1e-5 * (1.0 + robot_test::max_abs(hfd)));
    ++checked;
  }
  EXPECT_EQ(checked, 400);
}

// φ ∈ [0, 1) on the free space, φ = 0 only at x*, ∇φ = 0 at x*.
TEST(NavigationFunction, RangeAndUniqueZero) {
  const World w;
  fw::robot::NavValue<double> v;
  ASSERT_TRUE(fw::robot::navigation_function(w, D2(w.goal1, w.goal2), v) == Status::kOk);
  EXPECT_EQ(v.phi, 0.0);
  EXPECT_LT(robot_test::max_abs(v.grad), 1e-15);
  double phi_min = 1.0, phi_max = 0.0;
  int inside = 0;
  const int n = 120;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const D2 x(w.c01 - w.r0 + 2.0 * w.r0 * i / n, w.c02 - w.r0 + 2.0 * w.r0 * j / n);
      if (fw::robot::navigation_function(w, x, v) != Status::kOk) {
        EXPECT_EQ(v.phi, 1.0);
        continue;
      }
      ++inside;
      EXPECT_GE(v.phi, 0.0);
      EXPECT_LT(v.phi, 1.0);
      if ((x - D2(w.goal1, w.goal2)).norm() > 1e-3) phi_min = v.phi < phi_min ? v.phi : phi_min;
      phi_max = v.phi > phi_max ? v.phi : phi_max;
    }
  }
  EXPECT_GT(inside, 8000);
  EXPECT_GT(phi_min, 0.0);
  EXPECT_LT(phi_max, 1.0);
}

// φ → 1 on the boundaries. Along the outward normal of every obstacle and of the workspace
// circle, φ rises monotonically as the distance δ to the surface shrinks. For the obstacles
// far from x* the rise to ~1 happens at representable δ; for the two next to x* (γd^κ ~1e-30)
// it happens at δ far below double resolution, so the limit is checked through the stable
// scalars with ln β → −∞ (the same code path navigation_function uses).
TEST(NavigationFunction, TendsToOneOnBoundaries) {
  const World w;
  for (int i = 0; i <= World::kObstacles; ++i) {
    D2 c, dir;
    double rad, sgn;
    if (i == 0) {
      c = D2(w.c01, w.c02);
      rad = w.r0;
      dir = D2(-1.0, 0.2).normalized();  // far side from x*
      sgn = -1.0;                        // approach from inside the disc
    } else {
      c = D2(w.cx[i - 1], w.cy[i - 1]);
      rad = w.r[i - 1];
      dir = (D2(w.goal1, w.goal2) - c).normalized();  // the side facing the goal (hardest)
      sgn = 1.0;
    }
    double prev = -1.0;
    for (double delta = 1e-2; delta > 1e-12; delta *= 0.1) {
      fw::robot::NavValue<double> v;
      const D2 x = c + dir * (rad + sgn * delta);
      ASSERT_TRUE(fw::robot::navigation_function(w, x, v) == Status::kOk);
      EXPECT_GT(v.phi, prev);
      prev = v.phi;
    }
    if (i == 0 || i == 2 || i == 3) {
      EXPECT_GT(prev, 0.99);  // far from x*: reached numerically (δ = 1e-11 m)
    }
    // Limit through the scalars: γd of the surface point, ln β → −∞.
    const D2 xs = c + dir * rad;
    const double gd = (xs - D2(w.goal1, w.goal2)).squaredNorm();
    const fw::robot::NavScalars<double> s = fw::robot::nav_scalars(gd, -1e4, w.kappa);
    EXPECT_NEAR(s.phi, 1.0, 1e-12);
  }
}

// Float (the M4F scalar) against the double reference over the whole free space: φ to 2e-6
// absolute, ∇φ and H to 1e-4 / 2e-4 relative to (1 + max |·|), and full relative accuracy
// next to x*, where γd^κ is far below the float range.
TEST(NavigationFunction, FloatMatchesDoubleReference) {
  const fw::robot::SphereWorld<float> wf = to_float(World{});
  const World w = to_double(wf);  // the same (float-rounded) geometry, evaluated in double
  double e_phi = 0.0, e_grad = 0.0, e_hess = 0.0;
  int inside = 0;
  const int n = 80;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const D2 x(w.c01 - w.r0 + 2.0 * w.r0 * i / n, w.c02 - w.r0 + 2.0 * w.r0 * j / n);
      const Vec2<float> xf = x.cast<float>();
      fw::robot::NavValue<double> vd;
      fw::robot::NavValue<float> vf;
      // Evaluate the double reference at the float-rounded point (isolates arithmetic error).
      if (fw::robot::navigation_function(w, D2(xf.cast<double>()), vd) != Status::kOk || vd.clearance < 1e-3) continue;
      if (!(fw::robot::navigation_function(wf, xf, vf) == Status::kOk)) {
        EXPECT_TRUE(false) << "float NF failed inside the free space";
        continue;
      }
      ++inside;
      const double ep = std::fabs(static_cast<double>(vf.phi) - vd.phi);
      const double eg = robot_test::max_abs(D2(vf.grad.cast<double>() - vd.grad)) / (1.0 + robot_test::max_abs(vd.grad));
      const double eh =
          robot_test::max_abs(Mat2<double>(vf.hess.cast<double>() - vd.hess)) / (1.0 + robot_test::max_abs(vd.hess));
      e_phi = ep > e_phi ? ep : e_phi;
      e_grad = eg > e_grad ? eg : e_grad;
      e_hess = eh > e_hess ? eh : e_hess;
    }
  }
#ifndef FWTEST_TARGET
  std::printf("float vs double over %d free-space points: max|dphi| %.3g, grad rel %.3g, hess rel %.3g\n", inside,
              e_phi, e_grad, e_hess);
#endif
  EXPECT_GT(inside, 3000);
  EXPECT_LT(e_phi, 2e-6);
  EXPECT_LT(e_grad, 1e-4);
  EXPECT_LT(e_hess, 2e-4);
  // At 1 mm from x* (γd^κ ~1e-84, below float range) φ keeps full relative accuracy.
  const Vec2<float> xg(static_cast<float>(w.goal1) + 1e-3f, static_cast<float>(w.goal2));
  fw::robot::NavValue<float> vf;
  fw::robot::NavValue<double> vd;
  ASSERT_TRUE(fw::robot::navigation_function(wf, xg, vf) == Status::kOk);
  ASSERT_TRUE(fw::robot::navigation_function(w, D2(xg.cast<double>()), vd) == Status::kOk);
  EXPECT_NEAR(static_cast<double>(vf.phi), vd.phi, 1e-5 * vd.phi);
  EXPECT_NEAR(static_cast<double>(vf.grad(0)), vd.grad(0), 1e-5 * std::fabs(vd.grad(0)));
}

namespace {
// nav_scalars in the direct form, without the shared exp: detail::logistic(±L) and
// detail::softplus(L), each with its own exp. The reference the current form must equal.
template <typename S>
fw::robot::NavScalars<S> nav_scalars_three_exp(S gd, S ln_beta, S kappa) {
  fw::robot::NavScalars<S> r;
  S ln_t = ln_beta;
  if (gd > S(0)) {
    const S ln_gd = fw::robot::math::log(gd);
    const S l = kappa * ln_gd - ln_beta;
    r.w = fw::robot::detail::logistic(l);
    r.one_minus_w = fw::robot::detail::logistic(-l);
    ln_t = ln_beta + fw::robot::detail::softplus(l);
    r.omega = fw::robot::math::exp((kappa - S(1)) * ln_gd - ln_t);
  }
  r.d = fw::robot::math::exp(-ln_t / kappa);
  r.phi = gd * r.d;
  return r;
}
template <typename S>
int nav_scalar_mismatches(double gd_lo, double gd_hi, double lb_lo, double lb_hi) {
  int bad = 0;
  const int n = 60;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const S gd = S(gd_lo + (gd_hi - gd_lo) * i / n);
      const S lb = S(lb_lo + (lb_hi - lb_lo) * j / n);
      const fw::robot::NavScalars<S> a = fw::robot::nav_scalars(gd, lb, S(14));
      const fw::robot::NavScalars<S> b = nav_scalars_three_exp(gd, lb, S(14));
      bad += (a.w == b.w && a.one_minus_w == b.one_minus_w && a.omega == b.omega && a.d == b.d && a.phi == b.phi) ? 0 : 1;
    }
  }
  return bad;
}
}  // namespace

// The shared e = exp(−|L|) in nav_scalars gives exactly the three-exp results (double, float
// and the robot's fixed point), over γd in [0, 0.2] and ln β in [−40, −5] (L of both signs).
TEST(NavigationFunction, SharedExpNavScalarsBitIdentical) {
  EXPECT_EQ(nav_scalar_mismatches<double>(0.0, 0.2, -40.0, -5.0), 0);
  EXPECT_EQ(nav_scalar_mismatches<float>(0.0, 0.2, -40.0, -5.0), 0);
  EXPECT_EQ(nav_scalar_mismatches<fw::RobotFixed>(0.0, 0.2, -40.0, -5.0), 0);
  // the comparison can fail: a different κ is seen
  const fw::robot::NavScalars<double> a = fw::robot::nav_scalars(0.05, -20.0, 14.0);
  const fw::robot::NavScalars<double> b = nav_scalars_three_exp(0.05, -20.0, 13.0);
  EXPECT_NE(a.w, b.w);
}
