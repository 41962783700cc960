// The fixed-point K-filter update (ScaledKFilterBank<fw::WingFixed>): every state entry's
// update is summed exactly in int64 and rounded once (fw::FixedAcc), where the coefficient
// bound exact_accumulation_bound() proves that the sum cannot overflow. Tested here:
//  - the bound holds for the controller of every wing scenario (else step() falls back to the
//    saturating operators and the M3 step budget no longer holds);
//  - one update equals its definition in 128-bit integers (exact sum, one rounding, clamped
//    to the rails), for states and inputs anywhere in the format;
//  - the rounding error the updates accumulate over each scenario's full length, against the
//    same recursion in exact arithmetic, driven by the scenario's double closed loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "fw/control/wing/flutter_controller.hpp"
#include "fw/core/fixed_formats.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

using namespace fw::wing;
using Fx = fw::WingFixed;

namespace {

/// The fixed-point bank with the design, column scales and U of `ctl`'s bank.
ScaledKFilterBank<Fx> fixed_bank_like(const ScaledKFilterBank<double>& d, double U) {
  double c[kNumFilters];
  for (int col = 0; col < kNumFilters; ++col) c[col] = d.column_scale(col);
  ScaledKFilterBank<Fx> f;
  f.configure(d.design(), c, U);
  return f;
}

/// A fixed bank's state error against the same recursion in exact arithmetic: the update
/// Fs(r) <- Fs(r) + (e . Fs) / e_scale + (in_prev H_{k-1} + in_now H_k) / in_scale with the
/// bank's own stored (quantised) coefficients and its own quantised inputs H, in long double
/// (every term below 2^52 LSB: exact). So the error is the rounding of the update alone, not
/// the quantisation of the coefficients.
struct Accuracy {
  double max_lsb = 0.0;  ///< max |F fixed - F exact| over entries and periods [LSB]
  long periods = 0;
};

Accuracy run_accuracy(const std::string& scenario) {
  using Bank = ScaledKFilterBank<Fx>;
  const sim::wing::ScenarioConfig c = sim::wing::make_config(scenario);
  sim::wing::WingPlant plant(c.plant);
  FlutterController<double> ctl(c.ctl);
  const Bank bf = fixed_bank_like(ctl.backstepping().filters(), c.U);
  EXPECT_TRUE(bf.exact_accumulation());
  Bank::UpdateRow rows[kNumFilters][4];
  for (int col = 0; col < kNumFilters; ++col)
    for (int r = 0; r < 4; ++r) rows[col][r] = bf.update_row(col, r);
  Bank::State sf;
  long double x[Bank::kStates] = {};     // exact recursion, raw units
  long double h_prev[kNumFilters] = {};  // its inputs H_{k-1} (column 0: y)
  bool primed = false;
  const double U2 = c.U * c.U;
  const long n = std::lround(c.duration / c.dt);
  Accuracy a;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * c.dt;
    const hal::WingSensorMsg m = plant.sense();
    FlutterController<double>::Input in;
    in.y = m.pitch_urad * 1e-6;
    in.beta = m.flap_angle_urad * 1e-6;
    in.beta_dot = m.flap_rate_10urad_s * 1e-5;
    in.control_on = t >= c.control_on_time - 1e-9;
    const auto o = ctl.step(in);
    const Fx yf(in.y), uf(U2 * in.beta);
    Fx hv[Bank::kSparse];
    bf.sparse_inputs(yf, uf, hv);
    long double h_now[kNumFilters];
    h_now[0] = yf.raw();
    for (int j = 0; j < Bank::kSparse; ++j) h_now[1 + j] = hv[j].raw();
    if (primed) {
      long double nx[Bank::kStates];
      for (int col = 0; col < kNumFilters; ++col)
        for (int r = 0; r < 4; ++r) {
          const Bank::UpdateRow& u = rows[col][r];
          long double ef = 0;
          for (int q = 0; q < 4; ++q) ef += static_cast<long double>(u.e[q].raw()) * x[4 * col + q];
          const long double inp = static_cast<long double>(u.in_prev.raw()) * h_prev[col] +
                                  static_cast<long double>(u.in_now.raw()) * h_now[col];
          nx[4 * col + r] = x[4 * col + r] + ef / (65536.0L * u.e_scale) +
                            inp / (65536.0L * u.in_scale);
        }
      for (int i = 0; i < Bank::kStates; ++i) x[i] = nx[i];
    }
    primed = true;
    for (int col = 0; col < kNumFilters; ++col) h_prev[col] = h_now[col];
    bf.step(sf, yf, uf);
    for (int i = 0; i < Bank::kStates; ++i)
      a.max_lsb = std::max(a.max_lsb, static_cast<double>(std::fabs(static_cast<long double>(sf.F[i].raw()) - x[i])));
    ++a.periods;
    hal::WingActuatorMsg cmd;
    cmd.flap_cmd_urad = static_cast<std::int32_t>(std::lround(o.flap_cmd * 1e6));
    plant.actuate(cmd);
    plant.advance(c.dt);
  }
  return a;
}

}  // namespace

TEST(WingKFiltersFixed, ExactAccumulationProvenForEveryScenario) {
  for (const char* s : {"wing-u20", "wing-u15-lco"}) {
    const sim::wing::ScenarioConfig c = sim::wing::make_config(s);
    const FlutterController<Fx> ctl(c.ctl);
    const auto& bank = ctl.backstepping().filters();
    const std::int64_t bound = bank.exact_accumulation_bound();
    std::printf("[kfilter-fixed] %s: largest sum of |coefficient raw| per update %lld (limit 2^32 = %lld)\n", s,
                static_cast<long long>(bound), static_cast<long long>(std::int64_t{1} << 32));
    EXPECT_TRUE(bank.exact_accumulation()) << s;
    EXPECT_LT(bound, std::int64_t{1} << 32) << s;
    EXPECT_GT(bound, 0) << s;  // the coefficients were read
  }
}

// The filters are slow (poles near 1 at 1 kHz), so each update's rounding accumulates over
// hundreds of periods. Measured (host, full scenarios): max 402 LSB (wing-u20) and 410 LSB
// (wing-u15-lco) with the exact update; 704 and 718 LSB with a rounded, saturating operation
// per product and sum (seven roundings per update instead of one).
TEST(WingKFiltersFixed, AccumulatedRoundingBelowThatOfOneRoundingPerOperation) {
  for (const char* s : {"wing-u20", "wing-u15-lco"}) {
    const Accuracy a = run_accuracy(s);
    std::printf("[kfilter-fixed] %s: %ld periods, max |F fixed - F exact recursion| %.2f LSB\n", s, a.periods,
                a.max_lsb);
    EXPECT_GT(a.periods, 1000);
    EXPECT_LT(a.max_lsb, 550.0) << s;
  }
}

// One update against its definition in 128-bit integers: the exact sum of every term, rounded
// once to nearest (ties up), then clamped to the rails (and counted), for states anywhere in
// the format, rails included.
TEST(WingKFiltersFixed, OneUpdateIsTheExactSumRoundedOnce) {
  using Bank = ScaledKFilterBank<Fx>;
  const sim::wing::ScenarioConfig c = sim::wing::make_config("wing-u20");
  const FlutterController<Fx> ctl(c.ctl);
  const Bank& bank = ctl.backstepping().filters();
  ASSERT_TRUE(bank.exact_accumulation());
  std::mt19937_64 rng(17);
  constexpr std::int32_t kRail = std::numeric_limits<std::int32_t>::max();
  long clamped = 0, compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // trial % 4: 0 small states, 1 up to the design bound, 2 anywhere, 3 at the rails
    const int kind = trial % 4;
    const auto draw = [&](int bits) {
      const auto v = static_cast<std::int64_t>(rng() >> (64 - bits)) - (std::int64_t{1} << (bits - 1));
      return std::clamp<std::int64_t>(v, -kRail, kRail);
    };
    Bank::State s;
    for (Fx& v : s.F) {
      const std::int64_t r = kind == 0 ? draw(20) : kind == 1 ? draw(31) / 2 : kind == 2 ? draw(32) : (rng() & 1 ? kRail : -kRail);
      v = Fx::from_raw(r);
    }
    for (Fx& v : s.h_prev) v = Fx::from_raw(draw(kind >= 2 ? 32 : 18));
    s.y_prev = Fx::from_raw(draw(kind >= 2 ? 32 : 16));
    s.primed = true;
    const Fx y = Fx::from_raw(draw(kind >= 2 ? 32 : 16)), u = Fx::from_raw(draw(kind >= 2 ? 32 : 24));
    Fx hv[Bank::kSparse];
    bank.sparse_inputs(y, u, hv);
    const Bank::State before = s;
    const std::uint32_t sat0 = fw::fixed_saturation_count();
    bank.step(s, y, u);
    const std::uint32_t sat_step = fw::fixed_saturation_count() - sat0;
    long clamped_here = 0;
    for (int col = 0; col < kNumFilters; ++col)
      for (int r = 0; r < 4; ++r) {
        const Bank::UpdateRow w = bank.update_row(col, r);
        const __int128 hp = col == 0 ? before.y_prev.raw() : before.h_prev[col - 1].raw();
        const __int128 hk = col == 0 ? y.raw() : hv[col - 1].raw();
        __int128 sum = static_cast<__int128>(w.in_prev.raw()) * hp + static_cast<__int128>(w.in_now.raw()) * hk;
        if (col != 0) sum *= 16;  // the single-entry inputs are stored at unit scale
        for (int q = 0; q < 4; ++q) sum += static_cast<__int128>(w.e[q].raw()) * before.F[4 * col + q].raw();
        __int128 res = before.F[4 * col + r].raw() + ((sum + (static_cast<__int128>(1) << 19)) >> 20);
        if (res > kRail || res < -kRail) ++clamped_here;
        res = std::clamp<__int128>(res, -kRail, kRail);
        ASSERT_EQ(static_cast<std::int64_t>(res), s.F[4 * col + r].raw())
            << "trial " << trial << " col " << col << " row " << r;
        ++compared;
      }
    // the sparse inputs' own saturations (inputs at the rails) are counted too
    EXPECT_GE(static_cast<long>(sat_step), clamped_here) << trial;
    clamped += clamped_here;
  }
  std::printf("[kfilter-fixed] %ld entries equal the 128-bit reference, %ld of them clamped at a rail\n", compared,
              clamped);
  EXPECT_GT(clamped, 100);  // the rails were exercised
}
