// The scaled formulation of the UUV law (RobustTracking::step_scaled, the fixed-point
// implementation, docs/fixed/uuv.md) is the thesis law (step_reference, the double/float
// implementation) re-expressed in internal units: proven here in double over whole
// closed-loop runs (every period's plant state and reference, fed to both), and the
// comparison is shown to resolve a 1e-7 change of one gain (so it can fail).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fw/core/counting_scalar.hpp"
#include "uuv_test_support.hpp"

namespace {

using uuvtest::Ctl;

struct Dev {
  double worst = 0.0;  ///< max over periods and signals of |scaled - ref| / max(|ref|, floor)
  const char* what = "";
  long period = -1;
  long compared = 0;
};

/// Normwise relative difference with a floor (the signal's own peak over the run times 1e-9
/// would be circular; a fixed floor per signal in its physical unit is used instead).
double rel(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double floor) {
  return (a - b).norm() / std::max(b.norm(), floor);
}
double rel(double a, double b, double floor) { return std::fabs(a - b) / std::max(std::fabs(b), floor); }

void note(Dev& d, double e, const char* what, long k) {
  if (e > d.worst || !std::isfinite(e)) {
    d.worst = std::isfinite(e) ? e : 1e300;
    d.what = what;
    d.period = k;
  }
}

/// coarse: the scaled law in its Coarse units on every state (step_scaled_coarse).
Dev compare_run(const sim::uuv::TrackConfig& cfg, const Ctl::Params& p, const Ctl::Params& p_scaled,
                bool coarse = false) {
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::run_track(cfg, "", &rows);
  Ctl ref(p);
  Ctl sc(p_scaled);
  Dev d;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Ctl::Input in = uuvtest::input_of(rows[k].x, rows[k].t);
    const Ctl::Output a = ref.step_reference(in);
    const Ctl::Output b = coarse ? sc.step_scaled_coarse(in) : sc.step_scaled(in);
    if (a.status != b.status || a.sat_u1 != b.sat_u1 || a.sat_u2 != b.sat_u2) {
      note(d, 1e300, "ok/sat flags", static_cast<long>(k));
      continue;
    }
    const long kk = static_cast<long>(k);
    // Floors: the HAL LSB for the commands (0.1 N, 0.01 N m: u1 is a difference of ~1e3 N
    // terms), 1e-6 .. 1e-9 of the unit for the rest (r and ep are ~1e-9 at times).
    note(d, rel(b.u1_raw, a.u1_raw, 0.1), "u1_raw", kk);  // floor: one thrust LSB
    note(d, rel(b.u2_raw, a.u2_raw, 0.01), "u2_raw", kk);  // one torque LSB
    note(d, rel(b.u2, a.u2, 0.01), "u2", kk);
    note(d, rel(b.ubar1, a.ubar1, 1e-6), "ubar1", kk);
    note(d, rel(b.ubar1_dot, a.ubar1_dot, 1e-3), "ubar1_dot", kk);
    note(d, rel(b.z, a.z, 1e-6), "z", kk);
    note(d, rel(b.r, a.r, 1e-9), "r", kk);
    note(d, rel(b.ep, a.ep, 1e-9), "ep", kk);
    note(d, rel(b.rho1, a.rho1, 1e-6), "rho1", kk);
    note(d, rel(b.rho2, a.rho2, 1e-6), "rho2", kk);
    note(d, rel(b.g2, a.g2, 1e-6), "g2", kk);
    note(d, rel(b.V, a.V, 1e-9), "V", kk);
    ++d.compared;
  }
  return d;
}

sim::uuv::TrackConfig thesis() {
  sim::uuv::TrackConfig c;
  c.scalar = "double";
  return c;
}

// The offset start (0.5, -0.3, 0.2) m: the large transient, thrust saturated.
sim::uuv::TrackConfig offset_start(double duration_s) {
  auto c = thesis();
  c.p0[0] = 0.5;
  c.p0[1] = -0.3;
  c.p0[2] = 0.2;
  c.duration_s = duration_s;
  return c;
}

/// The fixed-point ScaledInput of a double Input: each field rounded once from its double.
bool fixed_scaled_input(const Ctl::Input& in, fw::uuv::RobustTracking<fw::UuvFixed>::ScaledInput& s) {
  using F = fw::UuvFixed;
  fw::Quat<double> q = in.q;
  if (!q.normalize()) return false;
  const Ctl::ScaledInput sd = Ctl::to_scaled(in, q);
  for (int i = 0; i < 3; ++i) {
    s.p_h(i) = F(sd.p_h(i));
    s.v_h(i) = F(sd.v_h(i));
    s.w(i) = F(sd.w(i));
    s.q_h.v(i) = F(sd.q_h.v(i));
    s.ref_h.pd(i) = F(sd.ref_h.pd(i));
    s.ref_h.pd1(i) = F(sd.ref_h.pd1(i));
    s.ref_h.pd2(i) = F(sd.ref_h.pd2(i));
    s.ref_h.pd3(i) = F(sd.ref_h.pd3(i));
  }
  s.q_h.w = F(sd.q_h.w);
  return true;
}

/// The u_bar1 chain of `in` with the rotation chain's inputs (q, p, reference) of type TK and
/// v with both directions (d/dt seeded from the state's rates, d/du1 in v(0) alone, as the
/// step seeds them).
template <typename S, bool kCoarse, typename TK>
typename fw::uuv::RobustTracking<S>::template Terms<fw::Dual<S, 2>> chain_with(
    const typename fw::uuv::RobustTracking<S>::Params& P, const typename fw::uuv::RobustTracking<S>::ScaledInput& s) {
  using C = fw::uuv::RobustTracking<S>;
  using D = fw::Dual<S, 2>;
  const fw::Quat<S> qd = fw::quat_rate(s.q_h, s.w);
  fw::Quat<TK> q;
  q.w = TK::variable(s.q_h.w, qd.w, 0);
  fw::Vec3<TK> p, r0, r1, r2;
  fw::Vec3<D> v;
  for (int i = 0; i < 3; ++i) {
    q.v(i) = TK::variable(s.q_h.v(i), qd.v(i), 0);
    p(i) = TK::variable(s.p_h(i), s.v_h(i), 0);
    v(i) = D::variable(s.v_h(i), s.ref_h.pd2(i), 0);
    r0(i) = TK::variable(s.ref_h.pd(i), s.ref_h.pd1(i), 0);
    r1(i) = TK::variable(s.ref_h.pd1(i), s.ref_h.pd2(i), 0);
    r2(i) = TK::variable(s.ref_h.pd2(i), s.ref_h.pd3(i), 0);
  }
  v(0).d[1] = S(C::Scale::kSig) / P.m[0];
  return C::template ubar1_terms_scaled<D, kCoarse, TK>(P, q, p, v, r0, r1, r2);
}

/// Parts (values and both derivative parts of ep, ev, r, u_bar1) that differ between two
/// evaluations: raw words in fixed point, values in double.
template <typename S>
long count_differences(const typename fw::uuv::RobustTracking<S>::template Terms<fw::Dual<S, 2>>& a,
                       const typename fw::uuv::RobustTracking<S>::template Terms<fw::Dual<S, 2>>& b) {
  auto same = [](const S& x, const S& y) {
    if constexpr (fw::kIsFixed<S>) {
      return x.raw() == y.raw();
    } else {
      return x == y;
    }
  };
  long n = 0;
  auto compare = [&](const fw::Vec3<fw::Dual<S, 2>>& x, const fw::Vec3<fw::Dual<S, 2>>& y) {
    for (int i = 0; i < 3; ++i) {
      n += same(x(i).a, y(i).a) ? 0 : 1;
      for (int j = 0; j < 2; ++j) n += same(x(i).d[j], y(i).d[j]) ? 0 : 1;
    }
  };
  compare(a.ep, b.ep);
  compare(a.ev, b.ev);
  compare(a.r, b.r);
  compare(a.ubar1, b.ubar1);
  return n;
}

}  // namespace

// The rotation chain (R', ep, R' p_d', R' p_d'') evaluated on time-only Duals, as the step
// does, gives the same u_bar1 chain as on two-direction Duals: in fixed point the same words
// and the same saturation count (which selects the coarse units), in both units, on every
// state of the offset start (fine and coarse magnitudes); in double the same values.
TEST(UuvScaledLaw, TimeOnlyRotationChainIsBitIdentical) {
  using F = fw::UuvFixed;
  using FCtl = fw::uuv::RobustTracking<F>;
  using DT = fw::Dual<F, 1>;
  using D2 = fw::Dual<F, 2>;
  auto c = offset_start(3.0);
  c.rate_hz = 400.0;
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::run_track(c, "", &rows);
  const FCtl::Params pf = sim::uuv::controller_params<F>(c);
  const Ctl::Params pd = sim::uuv::controller_params<double>(c);
  long diffs = 0, sat_diffs = 0, saturating = 0, nonzero_u = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Ctl::Input in = uuvtest::input_of(rows[k].x, rows[k].t);
    FCtl::ScaledInput s;
    ASSERT_TRUE(fixed_scaled_input(in, s)) << "period " << k;
    for (const bool coarse : {false, true}) {
      const std::uint32_t c0 = fw::fixed_saturation_count();
      const auto a = coarse ? chain_with<F, true, D2>(pf, s) : chain_with<F, false, D2>(pf, s);
      const std::uint32_t c1 = fw::fixed_saturation_count();
      const auto b = coarse ? chain_with<F, true, DT>(pf, s) : chain_with<F, false, DT>(pf, s);
      const std::uint32_t c2 = fw::fixed_saturation_count();
      diffs += count_differences<F>(a, b);
      sat_diffs += (c1 - c0) == (c2 - c1) ? 0 : 1;
      saturating += c1 != c0 ? 1 : 0;
      nonzero_u += a.ubar1(0).d[1].raw() != 0 ? 1 : 0;
    }
    fw::Quat<double> q = in.q;
    ASSERT_TRUE(q.normalize());
    const Ctl::ScaledInput sd = Ctl::to_scaled(in, q);
    diffs += count_differences<double>(chain_with<double, false, fw::Dual<double, 2>>(pd, sd),
                                       chain_with<double, false, fw::Dual<double, 1>>(pd, sd));
  }
  std::printf("[uuv-scaled] time-only rotation chain: %zu states x 2 units, %ld evaluations saturated, %ld "
              "differing parts, %ld differing saturation counts\n",
              rows.size(), saturating, diffs, sat_diffs);
  EXPECT_EQ(diffs, 0);
  EXPECT_EQ(sat_diffs, 0);
  EXPECT_GT(saturating, 0) << "no state reaches the format's limits: the saturation count is not exercised";
  EXPECT_GT(nonzero_u, static_cast<long>(rows.size())) << "the d/du1 direction is not exercised";
}

// The thesis run (120 s, 120 000 periods) and the offset start (large transient, thrust
// saturated): both formulations on every period's state agree to < 1e-9 relative.
TEST(UuvScaledLaw, EqualsReferenceInDoubleOverThesisRun) {
  const auto c = thesis();
  const auto p = sim::uuv::controller_params<double>(c);
  const Dev d = compare_run(c, p, p);
  std::printf("[uuv-scaled] thesis run: %ld periods, worst relative difference %.3g (%s, period %ld)\n",
              d.compared, d.worst, d.what, d.period);
  EXPECT_GT(d.compared, 119000);
  EXPECT_LT(d.worst, 1e-9) << d.what << " at period " << d.period;
}

TEST(UuvScaledLaw, EqualsReferenceInDoubleOffsetStartAndOtherRate) {
  auto c = offset_start(10.0);
  const auto p = sim::uuv::controller_params<double>(c);
  const Dev d = compare_run(c, p, p);
  std::printf("[uuv-scaled] offset start, 10 s: worst relative difference %.3g (%s, period %ld)\n", d.worst,
              d.what, d.period);
  EXPECT_LT(d.worst, 1e-9) << d.what << " at period " << d.period;
  // Another loop rate: the sampled-data caps come in through Params (g1_max, g2_max).
  auto c2 = thesis();
  c2.rate_hz = 2000.0;
  c2.duration_s = 10.0;
  const auto p2 = sim::uuv::controller_params<double>(c2);
  const Dev d2 = compare_run(c2, p2, p2);
  std::printf("[uuv-scaled] 2 kHz, 10 s: worst relative difference %.3g (%s, period %ld)\n", d2.worst, d2.what,
              d2.period);
  EXPECT_LT(d2.worst, 1e-9) << d2.what << " at period " << d2.period;
  // The shipped CAN configuration: 400 Hz, g1_max = 0 (rate rule), g2_max = 1000.
  auto c3 = thesis();
  c3.rate_hz = 400.0;
  c3.g2_max = 1000.0;
  c3.duration_s = 20.0;
  const auto p3 = sim::uuv::controller_params<double>(c3);
  const Dev d3 = compare_run(c3, p3, p3);
  std::printf("[uuv-scaled] 400 Hz, g2_max 1000, 20 s: worst relative difference %.3g (%s, period %ld)\n", d3.worst,
              d3.what, d3.period);
  EXPECT_LT(d3.worst, 1e-9) << d3.what << " at period " << d3.period;
}

// The Coarse units (the fixed-point law's for a step that saturates in Scale's units: the
// approach from a large initial error) are the same law: in double, forced on every period,
// they equal the reference over the offset start (where they are used) and the thesis run
// and the shipped 400 Hz configuration (where they are not, checked all the same).
TEST(UuvScaledLaw, CoarseUnitsEqualReferenceInDouble) {
  auto c = offset_start(10.0);
  const auto p = sim::uuv::controller_params<double>(c);
  const Dev d = compare_run(c, p, p, true);
  std::printf("[uuv-scaled] coarse units, offset start, 10 s: worst relative difference %.3g (%s, period %ld)\n",
              d.worst, d.what, d.period);
  EXPECT_GT(d.compared, 9900);
  EXPECT_LT(d.worst, 1e-9) << d.what << " at period " << d.period;
  auto c2 = thesis();
  c2.duration_s = 20.0;
  const auto p2 = sim::uuv::controller_params<double>(c2);
  const Dev d2 = compare_run(c2, p2, p2, true);
  std::printf("[uuv-scaled] coarse units, thesis run, 20 s: worst relative difference %.3g (%s, period %ld)\n",
              d2.worst, d2.what, d2.period);
  EXPECT_LT(d2.worst, 1e-9) << d2.what << " at period " << d2.period;
  auto c3 = offset_start(10.0);
  c3.rate_hz = 400.0;
  c3.g2_max = 1000.0;
  const auto p3 = sim::uuv::controller_params<double>(c3);
  const Dev d3 = compare_run(c3, p3, p3, true);
  std::printf("[uuv-scaled] coarse units, offset start 400 Hz, g2_max 1000, 10 s: worst relative difference %.3g "
              "(%s, period %ld)\n",
              d3.worst, d3.what, d3.period);
  EXPECT_LT(d3.worst, 1e-9) << d3.what << " at period " << d3.period;
  // The gate resolves a change in the coarse units too.
  auto pk = p;
  pk.kz *= 1.0 + 1e-7;
  EXPECT_GT(compare_run(c, p, pk, true).worst, 1e-8);
}

// In fixed point the approach from the offset start (400 Hz, shipped gains) follows the law:
// fed every period of the double closed-loop run (the scaled inputs rounded to Q18.13), the
// applied torques of the fixed-point law are the double law's to within 60 kN m (the steady
// chatter level of the input rounding), including the first 0.6 s, where u_bar1 (2e6 rad/s)
// and u_bar1_dot (7e7 rad/s^2) exceed Q18.13 in Scale's units and the steps run in Coarse's.
// (Clamping z at 4096 rad/s there instead gave torques of the wrong sign: 4e5 N m off.)
TEST(UuvScaledLaw, FixedPointFollowsTheLawInTheOffsetApproach) {
  using F = fw::UuvFixed;
  using FCtl = fw::uuv::RobustTracking<F>;
  auto c = offset_start(3.0);
  c.rate_hz = 400.0;
  c.g2_max = 1000.0;
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::run_track(c, "", &rows);
  Ctl dbl(sim::uuv::controller_params<double>(c));
  FCtl fix(sim::uuv::controller_params<F>(c));
  double worst = 0.0, worst_approach = 0.0;
  long worst_k = -1, coarse_steps = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Ctl::Input in = uuvtest::input_of(rows[k].x, rows[k].t);
    FCtl::ScaledInput s;
    ASSERT_TRUE(fixed_scaled_input(in, s)) << "period " << k;
    const Ctl::Output a = dbl.step_reference(in);
    const std::uint32_t r0 = fw::fixed_saturation_count();
    (void)fix.step_scaled_units<false>(s, s.q_h.w * s.q_h.w + s.q_h.v.squaredNorm());
    if (fw::fixed_saturation_count() != r0) ++coarse_steps;
    const FCtl::Output b = fix.step(s);
    ASSERT_EQ(b.status, fw::StepStatus::kOk) << "period " << k;
    double e = 0.0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::fabs(static_cast<double>(b.u2(i)) - a.u2(i)));
    if (e > worst) {
      worst = e;
      worst_k = static_cast<long>(k);
    }
    if (rows[k].t < 0.6) worst_approach = std::max(worst_approach, e);
  }
  std::printf("[uuv-scaled] fixed point, offset approach 400 Hz, 3 s: %ld of %zu periods in Coarse's units; max "
              "|u2 fixed - u2 double| %.4g N m (period %ld), first 0.6 s %.4g N m\n",
              coarse_steps, rows.size(), worst, worst_k, worst_approach);
  EXPECT_GT(coarse_steps, 100) << "the run does not exercise the coarse units";
  EXPECT_LT(worst, 6e4);
  EXPECT_LT(worst_approach, 6e4);
}

// The comparison can fail: a 1e-7 relative change of kz or delta1 in the scaled controller is
// seen far above the 1e-9 gate.
TEST(UuvScaledLaw, ComparisonResolvesAGainChange) {
  auto c = thesis();
  c.duration_s = 2.0;
  const auto p = sim::uuv::controller_params<double>(c);
  auto pk = p;
  pk.kz *= 1.0 + 1e-7;
  EXPECT_GT(compare_run(c, p, pk).worst, 1e-8);
  auto pd = p;
  pd.delta1 *= 1.0 + 1e-7;
  EXPECT_GT(compare_run(c, p, pd).worst, 1e-8);
}

// The robust gain of the z-loop (4.30) in fixed point follows the law below its cap, as in
// double: fed the same inputs (every period of a double closed-loop run of the practical
// configuration, whose gain stays far below g2_max), the fixed-point scaled law's g2 is the
// double law's to within the format's resolution. (With the cap test's constant
// g2_max/(kRho kZ) formed in one step, 2^-16 rounded to 0 in Q18.13 and g2 sat at g2_max =
// 1000 N m s in every period, whatever rho2 and eps2 were.)
TEST(UuvScaledLaw, FixedPointRobustGainFollowsTheLawBelowItsCap) {
  using F = fw::UuvFixed;
  auto c = sim::uuv::practical_config();
  c.duration_s = 20.0;
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::run_track(c, "", &rows);
  fw::uuv::RobustTracking<double> dbl(sim::uuv::controller_params<double>(c));
  fw::uuv::RobustTracking<F> fix(sim::uuv::controller_params<F>(c));
  long n = 0, below = 0, far = 0;
  double worst = 0.0, g2_fix_max = 0.0, g2_dbl_max = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto in = uuvtest::input_of(rows[k].x, rows[k].t);
    fw::uuv::RobustTracking<F>::Input fi;
    for (int i = 0; i < 3; ++i) {
      fi.p(i) = F(in.p(i));
      fi.v(i) = F(in.v(i));
      fi.w(i) = F(in.w(i));
      fi.q.v(i) = F(in.q.v(i));
    }
    fi.q.w = F(in.q.w);
    fi.ref = fw::uuv::SoftStartSine<F>{}.at(F(rows[k].t));
    const auto a = dbl.step(in);
    const auto b = fix.step(fi);
    ASSERT_TRUE(a.status == fw::StepStatus::kOk && b.status == fw::StepStatus::kOk) << "period " << k;
    ++n;
    g2_dbl_max = std::max(g2_dbl_max, a.g2);
    g2_fix_max = std::max(g2_fix_max, static_cast<double>(b.g2));
    if (a.g2 >= 0.5 * c.g2_max) continue;
    ++below;
    const double e = std::fabs(static_cast<double>(b.g2) - a.g2);
    worst = std::max(worst, e);
    if (e > 0.01 * c.g2_max) ++far;
  }
  std::printf("[uuv-scaled] fixed-point g2, practical run %ld periods (%ld below half the cap): max g2 double %.4g, "
              "fixed %.4g N m s; worst |g2 fixed - g2 double| below the cap %.4g N m s; %ld periods off by > 1 %% "
              "of g2_max\n",
              n, below, g2_dbl_max, g2_fix_max, worst, far);
  EXPECT_GT(below, n / 2) << "the run does not exercise the gain below its cap";
  EXPECT_EQ(far, 0) << "the fixed-point gain does not follow the law below its cap";
  EXPECT_LT(worst, 0.01 * c.g2_max);
}

// step() is the reference law for double and float and the scaled law for fixed point.
TEST(UuvScaledLaw, DispatchPerScalar) {
  EXPECT_FALSE(fw::uuv::RobustTracking<double>::kScaledByDefault);
  EXPECT_FALSE(fw::uuv::RobustTracking<float>::kScaledByDefault);
  EXPECT_TRUE(fw::uuv::RobustTracking<fw::UuvFixed>::kScaledByDefault);
}

// fw::Counted<double> (the replay's flop counter) counts the path double runs.
TEST(UuvScaledLaw, CountedScalarRunsTheReferenceLaw) {
  EXPECT_FALSE(fw::uuv::RobustTracking<fw::Counted<double>>::kScaledByDefault);
}

// The scaled entry point (what the fixed-point node calls with the navigation words in the
// law's units) is the same law: in double, step(to_scaled(in)) equals step_reference(in)
// over the offset start's transient to the gate of the whole-run proofs.
TEST(UuvScaledLaw, ScaledInputEntryEqualsReferenceInDouble) {
  const sim::uuv::TrackConfig c = offset_start(2.0);
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::run_track(c, "", &rows);
  Ctl ref{Ctl::Params{}};
  Ctl sc{Ctl::Params{}};
  Dev d;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Ctl::Input in = uuvtest::input_of(rows[k].x, rows[k].t);
    fw::Quat<double> q = in.q;
    ASSERT_TRUE(q.normalize());
    // |q_h| = 1.03 kQ: the scaled law divides by |q_h|^2, so the norm does not matter.
    Ctl::ScaledInput s = Ctl::to_scaled(in, q);
    s.q_h.w *= 1.03;
    s.q_h.v *= 1.03;
    const Ctl::Output a = ref.step_reference(in);
    const Ctl::Output b = sc.step(s);
    ASSERT_EQ(b.status, fw::StepStatus::kOk);
    const long kk = static_cast<long>(k);
    note(d, rel(b.u1_raw, a.u1_raw, 0.1), "u1_raw", kk);
    note(d, rel(b.u2_raw, a.u2_raw, 0.01), "u2_raw", kk);
    note(d, rel(b.ubar1_dot, a.ubar1_dot, 1e-3), "ubar1_dot", kk);
    note(d, rel(b.r, a.r, 1e-9), "r", kk);
  }
  std::printf("[uuv-scaled-input] worst relative difference %.3g (%s, period %ld)\n", d.worst, d.what, d.period);
  EXPECT_LT(d.worst, 1e-9);
}

// The scaled entry point keeps the step contract: a quaternion that is not kQ-scaled (|q_h|
// outside [kQ/2, 2 kQ]) is kBadAttitude, a non-finite input kBadInput, a refused step leaves
// the state (step count, prefilters) as it was; fixed point.
TEST(UuvScaledLaw, ScaledInputRefusals) {
  using FCtl = fw::uuv::RobustTracking<fw::UuvFixed>;
  using F = fw::UuvFixed;
  FCtl::Params p;
  p.tau_v = F(0.3);
  FCtl c(p);
  FCtl::ScaledInput s;  // identity attitude, kQ-scaled, at rest at p_d(0) = 0
  ASSERT_EQ(c.step(s).status, fw::StepStatus::kOk);
  const FCtl::State before = c.state();
  FCtl::ScaledInput bad = s;
  bad.q_h = fw::Quat<F>::identity();  // |q_h| = 1, not kQ
  EXPECT_EQ(c.step(bad).status, fw::StepStatus::kBadAttitude);
  bad = s;
  bad.v_h(1) = F::rail();
  EXPECT_EQ(c.step(bad).status, fw::StepStatus::kBadInput);
  EXPECT_EQ(c.state().steps, before.steps);
  EXPECT_EQ(c.state().vf[1], before.vf[1]);
  EXPECT_EQ(c.step(s).status, fw::StepStatus::kOk);
  EXPECT_EQ(c.state().steps, before.steps + 1U);
}
