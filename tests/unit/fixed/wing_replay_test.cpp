// Wing controller in fixed point, host: open-loop replay. The double closed loop
// (plant + WingNode<double>) is run for each scenario; every period the very same sensor words
// go into a WingNode<fw::WingFixed> (and a WingNode<float>), whose flap command words are
// compared with the double node's. The difference is the arithmetic of the fixed controller
// alone (the closed loops would diverge at the sensor-quantisation level). Also the fixed
// controller's saturation count (must be 0) and, on a FW_FIXED_PROFILE build, the largest
// intermediate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "fw/app/wing_node.hpp"
#include "wing_bench_config.hpp"
#include "fw/core/fixed_formats.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

namespace {

struct Pitch final : hal::PitchSensor {
  hal::Sample<std::int32_t> s{};
  hal::Sample<std::int32_t> read() override { return s; }
};
struct Flap final : hal::FlapActuator {
  hal::Sample<hal::FlapState> s{};
  std::int32_t cmd = 0;
  hal::Status command(std::int32_t a) override {
    cmd = a;
    return hal::Status::kOk;
  }
  hal::Sample<hal::FlapState> read() override { return s; }
};

template <typename S>
struct Rig {
  Pitch pitch;
  Flap flap;
  fw::app::WingNode<S> node;
  explicit Rig(const fw::wing::FlutterParams& p) : node(pitch, flap, p) {}
  bool step(const hal::WingSensorMsg& m, bool on, std::int32_t& cmd_urad) {
    typename fw::app::WingNode<S>::Measurement meas;
    meas.pitch.value = m.pitch_urad;
    meas.pitch.status = hal::Status::kOk;
    meas.flap.value.angle_urad = m.flap_angle_urad;
    meas.flap.value.rate_10urad_s = m.flap_rate_10urad_s;
    meas.flap.status = hal::Status::kOk;
    node.set_control_enabled(on);
    typename fw::app::WingNode<S>::Command c{};
    const bool ok = node.step(meas, c);
    cmd_urad = ok ? c.flap_urad : node.safe_command().flap_urad;
    return ok;
  }
};

constexpr long kLate = 20000;  ///< t = 20 s: wing-u15-lco 5 s after the switch-on (last saturation 18.3 s)
struct Dev {
  std::int32_t max_fixed = 0, max_float = 0;  ///< max |cmd - cmd_double| [µrad]
  std::int32_t late_fixed = 0, late_float = 0;  ///< the same from period kLate on (after the switch-on transient)
  long at_fixed = -1;
  long failed_fixed = 0;
  std::uint32_t saturations = 0;
  double max_e2_dev = 0;
  long first_big = -1;
};

Dev replay(const std::string& scenario, bool verbose, std::string* table = nullptr, long table_from = 0,
           long table_n = 0) {
  const sim::wing::ScenarioConfig c = sim::wing::make_config(scenario);
  sim::wing::WingPlant plant(c.plant);
  Rig<double> rd(c.ctl);
  Rig<float> rf(c.ctl);
  Rig<fw::WingFixed> rx(c.ctl);
  fw::fixed_reset_saturation_count();
  const long n = std::lround(c.duration / c.dt);
  Dev d;
  for (long k = 0; k < n; ++k) {
    if (table != nullptr && k >= table_from + table_n) break;  // a table needs no more periods
    const double t = static_cast<double>(k) * c.dt;
    const bool on = t >= c.control_on_time - 1e-9;
    const hal::WingSensorMsg m = plant.sense();
    std::int32_t ud = 0, uf = 0, ux = 0;
    const bool okd = rd.step(m, on, ud);
    rf.step(m, on, uf);
    const std::uint32_t sat_before = fw::fixed_saturation_count();
    const bool okx = rx.step(m, on, ux);
    if (!okx) ++d.failed_fixed;
    EXPECT_TRUE(okd);
    const std::int32_t dx = std::abs(ux - ud), df = std::abs(uf - ud);
    if (dx > d.max_fixed) {
      d.max_fixed = dx;
      d.at_fixed = k;
    }
    d.max_float = std::max(d.max_float, df);
    if (k >= kLate) {
      d.late_fixed = std::max(d.late_fixed, dx);
      d.late_float = std::max(d.late_float, df);
    }
    const auto& od = rd.node.last_output();
    const auto& ox = rx.node.last_output();
    const double e2d = od.ab.e2, e2x = static_cast<double>(ox.ab.e2);
    d.max_e2_dev = std::max(d.max_e2_dev, std::fabs(e2d - e2x));
    if (verbose && (fw::fixed_saturation_count() != sat_before || (d.first_big < 0 && dx > 20000))) {
      if (d.first_big < 0) d.first_big = k;
      if (k - d.first_big < 5 || fw::fixed_saturation_count() != sat_before) {
        std::printf("k %ld sat %u->%u ud %d ux %d e2 %g/%g u_beta %g/%g a2d %g/%g gy %g/%g a2dm %g/%g\n", k,
                    sat_before, fw::fixed_saturation_count(), ud, ux, e2d, e2x, od.ab.u_beta,
                    static_cast<double>(ox.ab.u_beta), od.ab.a2d, static_cast<double>(ox.ab.a2d), od.ab.da2d_dy,
                    static_cast<double>(ox.ab.da2d_dy), od.ab.a2d_dot_m, static_cast<double>(ox.ab.a2d_dot_m));
        if (fw::fixed_saturation_count() > 20) verbose = false;
      }
    }
    if (table != nullptr && k >= table_from && k < table_from + table_n) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "{%d,%d,%d,%d,%d},\n", m.pitch_urad, m.flap_angle_urad, m.flap_rate_10urad_s,
                    on ? 1 : 0, ud);
      *table += buf;
    }
    hal::WingActuatorMsg cmd;
    cmd.flap_cmd_urad = ud;
    plant.actuate(cmd);
    plant.advance(c.dt);
  }
  d.saturations = fw::fixed_saturation_count();
  if (table != nullptr) return d;
  std::printf(
      "[wing-fixed-replay] %s: %ld periods, max|d flap_cmd| fixed %d urad (period %ld), float %d urad, "
      "max|d e2| fixed %.3g, fixed failed steps %ld, saturations %u; from t = 20 s: fixed %d urad, float %d urad\n",
      scenario.c_str(), n, d.max_fixed, d.at_fixed, d.max_float, d.max_e2_dev, d.failed_fixed, d.saturations,
      d.late_fixed, d.late_float);
  return d;
}

}  // namespace

// Bounds: the measured open-loop deviations with margin (docs/fixed/wing.md). Before the
// scaled reformulation the fixed controller saturated from the first period (1090 / 298
// saturations here, flap command off by 0.29 / 0.49 rad).
TEST(WingFixedReplay, U20) {
  const Dev d = replay("wing-u20", false);
  EXPECT_EQ(d.saturations, 0U);
  EXPECT_EQ(d.failed_fixed, 0);
  EXPECT_LE(d.max_fixed, WING_U20_MAX_DCMD_URAD);
  EXPECT_LE(d.max_e2_dev, 0.1);
}

// The LCO switch-on drives the flap into its travel limits (bang-bang for ~2 s) and the
// adaptation gate (|e2| < 1, no saturated command) switches; a rounding-level difference can
// flip the gate or the limit in one period, so the command deviation is bounded only by the
// travel (float shows the same, 0.52 rad); e2 (a function of the filters and the estimates)
// stays close.
TEST(WingFixedReplay, U15Lco) {
  const Dev d = replay("wing-u15-lco", false);
  EXPECT_EQ(d.saturations, 0U);
  EXPECT_EQ(d.failed_fixed, 0);
  EXPECT_LE(d.max_e2_dev, WING_U15_MAX_DE2);
  EXPECT_LE(d.late_fixed, WING_U15_LATE_MAX_DCMD_URAD);
}

// Provenance of the target bench's replay tables (wing_replay_u20.inc, wing_replay_u15_lco.inc):
// sensor words and the double node's command words of the in-process double closed loop.
// WING_REGEN=1 rewrites them.
namespace {
void check_table(const char* scenario, const char* file, long from, long n) {
  std::string text = std::string("// generated by tests/unit/fixed/wing_replay_test.cpp (WING_REGEN=1 fixed_wing_replay_test):\n") +
                     "// " + scenario + " double closed loop, periods " + std::to_string(from) + ".." +
                     std::to_string(from + n - 1) + ": pitch_urad, flap_angle_urad, flap_rate_10urad_s, control_on, "
                     "flap_cmd_urad (double node)\n";
  replay(scenario, false, &text, from, n);
  if (std::getenv("WING_REGEN") != nullptr) std::ofstream(file) << text;
  std::ifstream f(file);
  std::stringstream have;
  have << f.rdbuf();
  EXPECT_EQ(have.str(), text) << "stale " << file << ": rerun with WING_REGEN=1";
}
}  // namespace

TEST(WingFixedReplay, CommittedBenchTablesMatchHostDouble) {
  check_table("wing-u20", WING_TABLE_DIR "/wing_replay_u20.inc", WING_U20_FROM, WING_U20_PERIODS);
  check_table("wing-u15-lco", WING_TABLE_DIR "/wing_replay_u15_lco.inc", WING_LCO_FROM, WING_LCO_PERIODS);
}
