// Adaptive VFC (2.9)-(2.10) and adaptive NF (2.31)-(2.32) controllers: the laws as written,
// the trapezoidal update (bit-identical to fw::Trapezoid), no heap in step(), statuses
// instead of NaN, and the Params/State contract. Host GoogleTest.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>

#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/core/integrators.hpp"
#include "robot_test_util.hpp"

namespace {
using D2 = fw::Vec2<double>;
using Vfc = fw::robot::AdaptiveVelocityField<double>;
using Nf = fw::robot::AdaptiveNavigation<double>;
using fw::robot::Status;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
}  // namespace

static_assert(std::is_trivially_copyable_v<Vfc::State>, "VFC state must be trivially copyable");
static_assert(std::is_trivially_copyable_v<Nf::State>, "NF state must be trivially copyable");
static_assert(std::is_trivially_copyable_v<fw::robot::AdaptiveVelocityField<float>::State>, "");
static_assert(std::is_trivially_copyable_v<fw::robot::AdaptiveNavigation<float>::State>, "");
// Params are literal types with the thesis defaults (usable in constant expressions).
constexpr Vfc::Params kVfcDefaults{};
constexpr Nf::Params kNfDefaults{};
static_assert(kVfcDefaults.k1 == 25.0 && kVfcDefaults.k2 == 15.0, "K = diag(25, 15)");
static_assert(kVfcDefaults.gamma[0] == 3.0 && kVfcDefaults.gamma[1] == 1.0 && kVfcDefaults.gamma[2] == 5.0, "Γ1");
static_assert(kNfDefaults.k == 45.0 && kNfDefaults.world.kappa == 14.0, "k = 45, κ = 14");
static_assert(kNfDefaults.gamma[0] == 0.02 && kNfDefaults.gamma[1] == 0.01 && kNfDefaults.gamma[2] == 0.01, "Γ2");
static_assert(kNfDefaults.lyap_gamma * kNfDefaults.k > 0.5, "(2.39): k > 1/(2γ)");

// (2.9) and (2.10) recomputed from the pieces, including the trapezoid on the second step.
TEST(AdaptiveVfc, LawMatchesEquations) {
  Vfc c;
  const Vfc::Params& p = c.params();
  const D2 q(0.1, 1.2), qd(0.3, -0.4);
  fw::robot::Theta<double> th;
  for (int i = 0; i < 5; ++i) th(i) = p.theta0[i];
  fw::robot::Theta<double> prev_rate = fw::robot::Theta<double>::Zero();
  const double dt = 1e-3;
  for (int k = 0; k < 2; ++k) {
    fw::robot::JointField<double> jf;
    ASSERT_EQ(fw::robot::contour_field_joint(p.geometry, p.field, q, p.min_abs_det, jf), Status::kOk);
    const D2 eta = qd - jf.v;
    const fw::robot::Regressor<double> y = fw::robot::regressor(q, qd, D2(jf.dv_dq * qd), jf.v, qd);
    fw::robot::Theta<double> rate = -(y.transpose() * eta);
    for (int i = 0; i < 5; ++i) rate(i) *= p.gamma[i];
    th += k == 0 ? fw::robot::Theta<double>(rate * dt) : fw::robot::Theta<double>((rate + prev_rate) * (dt / 2));
    prev_rate = rate;
    const double gn = 4.0 * q.squaredNorm() * p.rho;
    D2 tau = y * th;
    tau(0) -= (p.k1 + gn) * eta(0);
    tau(1) -= (p.k2 + gn) * eta(1);
    const Vfc::Output o = c.step({q, qd});
    ASSERT_EQ(o.status, Status::kOk);
    EXPECT_LT((o.tau - tau).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((o.theta_hat - th).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((o.eta - eta).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// (2.31), (2.32) in the task-space form: τ = Jᵀ(−k ηs − Ys θ̂), θ̂̇ = Γ2 Ysᵀ ηs.
TEST(AdaptiveNf, LawMatchesEquations) {
  Nf c;
  const Nf::Params& p = c.params();
  const D2 q(58.84 * kDeg, -140.72 * kDeg), qd(0.2, -0.1);
  Nf::Terms t;
  ASSERT_EQ(Nf::terms(p, q, qd, t), Status::kOk);
  const fw::robot::Regressor<double> ys = t.jinv.transpose() * t.yq;
  fw::robot::Theta<double> th;
  for (int i = 0; i < 5; ++i) th(i) = p.theta0[i];
  fw::robot::Theta<double> rate = ys.transpose() * t.eta;
  for (int i = 0; i < 5; ++i) rate(i) *= p.gamma[i];
  th += rate * 1e-3;
  const D2 tau = t.j.transpose() * (-p.k * t.eta - ys * th);
  const Nf::Output o = c.step({q, qd});
  ASSERT_EQ(o.status, Status::kOk);
  EXPECT_LT((o.tau - tau).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((o.theta_hat - th).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((o.eta - (t.j * qd + t.grad)).cwiseAbs().maxCoeff(), 1e-15);
}

// The update law's integration is exactly fw::Trapezoid's rule (bit-identical, float).
TEST(AdaptiveVfc, TrapezoidBitIdenticalToCore) {
  fw::Trapezoid<float, 5> ref;
  fw::Vec<float, 5> x0;
  x0 << 0.5f, -0.5f, 0.5f, 5.0f, 5.0f;
  ref.reset(x0);
  float x[5], prev[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 5; ++i) x[i] = x0(i);
  bool primed = false;
  robot_test::Lcg r(7);
  for (int k = 0; k < 1000; ++k) {
    fw::Vec<float, 5> xd;
    for (int i = 0; i < 5; ++i) xd(i) = static_cast<float>(r.uniform(-3.0, 3.0));
    ref.step(xd, 1e-3f);
    fw::robot::detail::trapezoid_update(x, prev, primed, xd, 1e-3f);
    for (int i = 0; i < 5; ++i) ASSERT_EQ(x[i], ref.value()(i));
  }
}

// step() of both controllers, float and double, runs with Eigen's allocation switched off.
template <typename S>
void run_without_malloc() {
  fw::robot::AdaptiveVelocityField<S> v;
  fw::robot::AdaptiveNavigation<S> n;
  typename fw::robot::AdaptiveVelocityField<S>::Input vi;
  vi.q << S(0.0), S(1.0471976);
  vi.qd << S(0.1), S(-0.2);
  typename fw::robot::AdaptiveNavigation<S>::Input ni;
  ni.q << S(1.0269591), S(-2.4560274);
  ni.qd << S(0.1), S(0.1);
  Eigen::internal::set_is_malloc_allowed(false);
  S sum = S(0);
  for (int k = 0; k < 100; ++k) {
    sum += v.step(vi).tau.sum();
    sum += n.step(ni).tau.sum();
    sum += v.lyapunov(vi.q, vi.qd, robot_test::theta_true().cast<S>());
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(std::isfinite(static_cast<double>(sum)));
}
TEST(RobotControllers, StepDoesNotAllocate) {
  run_without_malloc<double>();
  run_without_malloc<float>();
}

// Singular Jacobian (q2 = 0: stretched arm) -> status, zero torque, estimates untouched, no NaN.
TEST(RobotControllers, SingularJacobianIsAStatus) {
  Vfc v;
  Nf n;
  const fw::robot::Theta<double> v0 = v.theta_hat(), n0 = n.theta_hat();
  const D2 q(0.2, 0.0), qd(0.1, 0.1);
  const Vfc::Output vo = v.step({q, qd});
  EXPECT_EQ(vo.status, Status::kSingularJacobian);
  EXPECT_EQ(vo.tau.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((v.theta_hat() - v0).cwiseAbs().maxCoeff(), 0.0);
  const Nf::Output no = n.step({q, qd});
  EXPECT_EQ(no.status, Status::kSingularJacobian);
  EXPECT_EQ(no.tau.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((n.theta_hat() - n0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(fw::all_finite(no.tau) && fw::all_finite(vo.tau));
}

// NaN / Inf input -> kBadInput; a configured Params::dt <= 0 -> kBadPeriod; NF outside the
// free space -> kOutsideFreeSpace; VFC at the contour centre -> kFieldSingular. Zero torque
// every time.
TEST(RobotControllers, BadInputsAreStatuses) {
  Vfc v;
  Nf n;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(v.step({D2(nan, 0.1), D2(0, 0)}).status, Status::kBadInput);
  EXPECT_EQ(v.step({D2(0.1, 1.0), D2(inf, 0)}).status, Status::kBadInput);
  {
    Vfc::Params p0;
    p0.dt = 0.0;
    Vfc v0(p0);
    const Vfc::Output o0 = v0.step({D2(0.1, 1.0), D2(0, 0)});
    EXPECT_EQ(o0.status, Status::kBadPeriod);
    EXPECT_EQ(o0.tau.cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_EQ(n.step({D2(0.1, nan), D2(0, 0)}).status, Status::kBadInput);
  // q = (0, 30°): x = (0.810, 0.146) is outside the workspace disc (0.5064, 0.0275), r0 = 0.28.
  const Nf::Output o = n.step({D2(0.0, 30 * kDeg), D2(0, 0)});
  EXPECT_EQ(o.status, Status::kOutsideFreeSpace);
  EXPECT_EQ(o.tau.cwiseAbs().maxCoeff(), 0.0);
  // Inverse kinematics of the contour centre (elbow q2 > 0).
  const fw::robot::ArmGeometry<double> g;
  const fw::robot::ContourFieldParams<double> f;
  const double r2 = f.xc1 * f.xc1 + f.xc2 * f.xc2;
  const double q2 = std::acos((r2 - g.l1 * g.l1 - g.l2 * g.l2) / (2 * g.l1 * g.l2));
  const double q1 = std::atan2(f.xc2, f.xc1) - std::atan2(g.l2 * std::sin(q2), g.l1 + g.l2 * std::cos(q2));
  const Vfc::Output vo = v.step({D2(q1, q2), D2(0, 0)});
  EXPECT_EQ(vo.status, Status::kFieldSingular);
  EXPECT_EQ(vo.tau.cwiseAbs().maxCoeff(), 0.0);
}

namespace {
/// Fills the stack below the caller with NaN, so a member a step leaves unassigned reads NaN.
__attribute__((noinline)) void poison_stack() {
  volatile double fill[512];  // written through the volatile, so the stores are kept
  for (volatile double& d : fill) d = std::numeric_limits<double>::quiet_NaN();
}
bool all_zero(const D2& v) { return v(0) == 0.0 && v(1) == 0.0; }
}  // namespace

// The steps build their accepted outputs without a zero fill, so every member must be assigned:
// each is checked against its own evaluation (after a NaN-filled stack); a refusal's members
// are the documented ones (zero torque, η, ϑ, ∇φ and f; the committed θ̂; x, φ and the
// clearance where they were computed).
TEST(RobotControllers, EveryOutputMemberIsAssigned) {
  const D2 q(0.1, 1.1), qd(0.2, -0.3);
  Vfc v;
  poison_stack();
  const Vfc::Output vo = v.step({q, qd});
  ASSERT_EQ(vo.status, Status::kOk);
  fw::robot::JointField<double> jf;
  ASSERT_EQ(fw::robot::contour_field_joint(v.params().geometry, v.params().field, q, v.params().min_abs_det, jf),
            Status::kOk);
  EXPECT_EQ(vo.x, jf.x);
  EXPECT_EQ(vo.field, jf.v);
  EXPECT_EQ(vo.eta, D2(qd - jf.v));
  EXPECT_EQ(vo.contour, jf.f);
  EXPECT_EQ(vo.theta_hat, v.theta_hat());
  EXPECT_TRUE(fw::all_finite(vo.tau));
  EXPECT_GT(vo.tau.cwiseAbs().maxCoeff(), 0.0);

  Nf n;
  const D2 qn(58.84 * kDeg, -140.72 * kDeg);
  poison_stack();
  const Nf::Output no = n.step({qn, qd});
  ASSERT_EQ(no.status, Status::kOk);
  Nf::Terms t;
  ASSERT_EQ(Nf::terms(n.params(), qn, qd, t), Status::kOk);
  EXPECT_EQ(no.x, t.x);
  EXPECT_EQ(no.grad, t.grad);
  EXPECT_EQ(no.eta, t.eta);
  EXPECT_EQ(no.phi, t.phi);
  EXPECT_EQ(no.clearance, t.clearance);
  EXPECT_EQ(no.theta_hat, n.theta_hat());
  EXPECT_EQ(no.tau, D2(t.j.transpose() * no.tau_task));
  EXPECT_TRUE(fw::all_finite(no.tau_task));

  // Refusals: field singular (VFC at the contour centre), outside the free space (NF), bad input.
  const fw::robot::ArmGeometry<double> g;
  const fw::robot::ContourFieldParams<double> f;
  const double r2 = f.xc1 * f.xc1 + f.xc2 * f.xc2;
  const double q2 = std::acos((r2 - g.l1 * g.l1 - g.l2 * g.l2) / (2 * g.l1 * g.l2));
  const double q1 = std::atan2(f.xc2, f.xc1) - std::atan2(g.l2 * std::sin(q2), g.l1 + g.l2 * std::cos(q2));
  const D2 qc(q1, q2);
  poison_stack();
  const Vfc::Output vr = v.step({qc, qd});
  EXPECT_EQ(vr.status, Status::kFieldSingular);
  EXPECT_TRUE(all_zero(vr.tau) && all_zero(vr.eta) && all_zero(vr.field));
  EXPECT_EQ(vr.contour, 0.0);
  EXPECT_EQ(vr.x, fw::robot::forward_kinematics(g, qc));
  EXPECT_EQ(vr.theta_hat, v.theta_hat());
  poison_stack();
  const Vfc::Output vb = v.step({D2(std::numeric_limits<double>::quiet_NaN(), 0.0), qd});
  EXPECT_EQ(vb.status, Status::kBadInput);
  EXPECT_TRUE(all_zero(vb.tau) && all_zero(vb.eta) && all_zero(vb.field) && all_zero(vb.x));
  EXPECT_EQ(vb.theta_hat, v.theta_hat());

  const D2 qo(0.0, 30 * kDeg);  // outside the workspace disc
  poison_stack();
  const Nf::Output nr = n.step({qo, qd});
  EXPECT_EQ(nr.status, Status::kOutsideFreeSpace);
  EXPECT_TRUE(all_zero(nr.tau) && all_zero(nr.tau_task) && all_zero(nr.eta) && all_zero(nr.grad));
  EXPECT_EQ(nr.x, fw::robot::forward_kinematics(n.params().geometry, qo));
  EXPECT_EQ(nr.phi, 1.0);
  EXPECT_LT(nr.clearance, 0.0);
  EXPECT_EQ(nr.theta_hat, n.theta_hat());
  poison_stack();
  const Nf::Output nb = n.step({qn, D2(std::numeric_limits<double>::infinity(), 0.0)});
  EXPECT_EQ(nb.status, Status::kBadInput);
  EXPECT_TRUE(all_zero(nb.tau) && all_zero(nb.tau_task) && all_zero(nb.eta) && all_zero(nb.grad) && all_zero(nb.x));
  EXPECT_EQ(nb.phi, 1.0);
  EXPECT_EQ(nb.clearance, 0.0);
}

// V1 (2.21) and V2 (2.36) as exposed equal their definitions.
TEST(RobotControllers, LyapunovFunctionsMatchDefinitions) {
  const fw::robot::Theta<double> th = robot_test::theta_true();
  Vfc v;
  const D2 q(0.1, 1.1), qd(0.2, 0.3);
  fw::robot::JointField<double> jf;
  fw::robot::contour_field_joint(v.params().geometry, v.params().field, q, 1e-3, jf);
  const D2 eta = qd - jf.v;
  double v1 = 0.5 * eta.dot(fw::robot::mass_matrix(th, q) * eta);
  for (int i = 0; i < 5; ++i) v1 += 0.5 * std::pow(th(i) - v.params().theta0[i], 2) / v.params().gamma[i];
  EXPECT_NEAR(v.lyapunov(q, qd, th), v1, 1e-12);

  Nf n;
  const D2 qn(58.84 * kDeg, -140.72 * kDeg);
  Nf::Terms t;
  Nf::terms(n.params(), qn, qd, t);
  const fw::Mat2<double> mx = t.jinv.transpose() * fw::robot::mass_matrix(th, qn) * t.jinv;
  double inner = 0.5 * t.eta.dot(mx * t.eta);
  for (int i = 0; i < 5; ++i) inner += 0.5 * std::pow(th(i) - n.params().theta0[i], 2) / n.params().gamma[i];
  EXPECT_NEAR(n.lyapunov(qn, qd, th), t.phi + n.params().lyap_gamma * inner, 1e-12);
}

// Params::adapt = false: θ̂ stays bit-exactly at theta0 over many steps, and the torque is the
// law (2.9) / (2.31) with θ̂ = theta0; with adapt = true the same inputs move θ̂.
TEST(RobotControllers, FrozenAdaptationKeepsInitialEstimates) {
  Vfc::Params pv;
  pv.adapt = false;
  Vfc frozen(pv), adaptive;
  Nf::Params pn;
  pn.adapt = false;
  Nf nfrozen(pn), nadaptive;
  const D2 q(0.1, -1.0), qd(0.3, -0.4);
  const D2 qn(58.84 * kDeg, -140.72 * kDeg), qdn(0.2, 0.1);
  for (int k = 0; k < 50; ++k) {
    const Vfc::Output o = frozen.step({q, qd});
    const Vfc::Output a = adaptive.step({q, qd});
    const Nf::Output on = nfrozen.step({qn, qdn});
    const Nf::Output an = nadaptive.step({qn, qdn});
    ASSERT_EQ(o.status, Status::kOk);
    ASSERT_EQ(on.status, Status::kOk);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(o.theta_hat(i), pv.theta0[i]);
      EXPECT_EQ(on.theta_hat(i), pn.theta0[i]);
    }
    if (k == 49) {
      EXPECT_GT((a.theta_hat - o.theta_hat).norm(), 1e-4);
      EXPECT_GT((an.theta_hat - on.theta_hat).norm(), 1e-6);
    }
  }
  // Torque with the frozen estimate = the law at θ̂ = theta0 (a fresh adaptive controller's
  // first step from zero rate differs by dt Γ Yᵀη only; recompute directly instead).
  fw::robot::JointField<double> jf;
  ASSERT_EQ(fw::robot::contour_field_joint(pv.geometry, pv.field, q, pv.min_abs_det, jf), Status::kOk);
  const D2 eta = qd - jf.v;
  const fw::robot::Regressor<double> y = fw::robot::regressor(q, qd, D2(jf.dv_dq * qd), jf.v, qd);
  fw::robot::Theta<double> th0;
  for (int i = 0; i < 5; ++i) th0(i) = pv.theta0[i];
  D2 tau = y * th0;
  const double gn = pv.rho * 4.0 * q.squaredNorm();
  tau(0) -= (pv.k1 + gn) * eta(0);
  tau(1) -= (pv.k2 + gn) * eta(1);
  const Vfc::Output o = frozen.step({q, qd});
  EXPECT_NEAR(o.tau(0), tau(0), 1e-12 * (1.0 + std::fabs(tau(0))));
  EXPECT_NEAR(o.tau(1), tau(1), 1e-12 * (1.0 + std::fabs(tau(1))));
}

// The two V of the norm-squared term in (2.9): V = qᵀq gives 4‖q‖²; V = ½xᵀx (Appendix A)
// gives ‖∂V/∂q‖² with ∂V/∂q = J(q)ᵀx, checked against central differences of ½‖x(q)‖².
TEST(AdaptiveVfc, GradientTermOfBothV) {
  Vfc::Params p;
  const Vfc cq(p);
  p.gradient = fw::robot::GradientTerm::kTaskHalfNorm;
  const Vfc cx(p);
  const fw::robot::ArmGeometry<double> g = p.geometry;
  auto half_x2 = [&](const D2& q) {
    const D2 x(g.l1 * std::cos(q(0)) + g.l2 * std::cos(q(0) + q(1)), g.l1 * std::sin(q(0)) + g.l2 * std::sin(q(0) + q(1)));
    return 0.5 * x.squaredNorm();
  };
  for (int n = 0; n < 20; ++n) {
    const D2 q(0.3 * std::sin(0.7 * n), -0.4 - 0.1 * n);
    fw::robot::JointField<double> jf;
    if (fw::robot::contour_field_joint(p.geometry, p.field, q, p.min_abs_det, jf) != Status::kOk) continue;
    EXPECT_DOUBLE_EQ(cq.gradient_norm_sq(jf, q), 4.0 * q.squaredNorm());
    const double h = 1e-6;
    D2 grad;
    for (int i = 0; i < 2; ++i) {
      D2 a = q, b = q;
      a(i) += h;
      b(i) -= h;
      grad(i) = (half_x2(a) - half_x2(b)) / (2.0 * h);
    }
    EXPECT_NEAR(cx.gradient_norm_sq(jf, q), grad.squaredNorm(), 1e-8);
  }
}
