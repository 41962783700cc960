// Host closed loops of the fixed-point controllers against the double plant: each
// scenario is run with the double controller and with the system's fw::<Sys>Fixed, and the
// test checks the scenario's own pass criterion, the headline metric against double, the
// actuator commands against double over the whole run (max |fixed - double|, from the two
// trace.csv files) and that no fixed-point operation saturated. It prints the host profile
// of the fixed run (largest intermediate, products lost to resolution) used to choose the
// Q formats (docs/fixed_point.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fw/core/fixed.hpp"

#ifdef FIXED_CL_ROBOT
#include "sim/robot/scenario.hpp"
#endif

namespace {

struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int col(const std::string& n) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n) return static_cast<int>(i);
    }
    return -1;
  }
};

Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  std::string line;
  if (!std::getline(f, line)) return c;
  std::stringstream hs(line);
  std::string cell;
  while (std::getline(hs, cell, ',')) c.names.push_back(cell);
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ls(line);
    while (std::getline(ls, cell, ',')) r.push_back(std::strtod(cell.c_str(), nullptr));
    c.rows.push_back(r);
  }
  return c;
}

/// max over the run of |a - b| for column `name`; -1 if missing.
double max_dev(const Csv& a, const Csv& b, const std::string& name) {
  const int ia = a.col(name), ib = b.col(name);
  if (ia < 0 || ib < 0 || a.rows.size() != b.rows.size()) return -1.0;
  double m = 0.0;
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    m = std::fmax(m, std::fabs(a.rows[k][static_cast<std::size_t>(ia)] - b.rows[k][static_cast<std::size_t>(ib)]));
  }
  return m;
}

void print_profile(const char* scen, double lsb) {
  const auto p = fw::fixed_profile();
  std::printf("[fixed-profile] %s: saturations %u, peak |intermediate| %.6g (%.1f %% of range), "
              "products lost to resolution %llu of %llu results\n",
              scen, fw::fixed_saturation_count(), static_cast<double>(p.peak_raw) * lsb,
              100.0 * static_cast<double>(p.peak_raw) / 2147483647.0,
              static_cast<unsigned long long>(p.mul_underflows), static_cast<unsigned long long>(p.results));
}

}  // namespace

#ifdef FIXED_CL_ROBOT
namespace {
void robot_case(const sim::robot::ScenarioConfig& cfg, const char* metric, double metric_tol) {
  const std::string dd = std::string("cl_") + cfg.name + "_double";
  const std::string dl = std::string("cl_") + cfg.name + "_float";
  const std::string df = std::string("cl_") + cfg.name + "_fixed";
  const auto md = sim::robot::run_scenario<double>(cfg, dd);
  const auto ml = sim::robot::run_scenario<float>(cfg, dl);
  fw::fixed_reset_saturation_count();
  fw::fixed_reset_profile();
  const auto mf = sim::robot::run_scenario<fw::RobotFixed>(cfg, df);
  print_profile(cfg.name.c_str(), fw::RobotFixed::lsb());
  EXPECT_EQ(fw::fixed_saturation_count(), 0U);
  EXPECT_TRUE(mf.ok) << mf.headline;
  ASSERT_TRUE(md.values.count(metric) == 1 && mf.values.count(metric) == 1) << metric;
  std::printf("[fixed-cl] %s %s double %.6g float %.6g fixed %.6g\n", cfg.name.c_str(), metric, md.values.at(metric),
              ml.values.at(metric), mf.values.at(metric));
  EXPECT_NEAR(mf.values.at(metric), md.values.at(metric), metric_tol);
  // Closed-loop command deviation: the runs diverge at the encoder-count level (one count is
  // 1.5 mrad, 1.5 rad/s through the velocity filter), so float shows the same kind of
  // deviation; the bound is relative to float's. The arithmetic alone is measured open loop
  // (same inputs) by fixed_bench_robot_test.
  const Csv a = read_csv(dd + "/trace.csv"), b = read_csv(df + "/trace.csv"), c = read_csv(dl + "/trace.csv");
  for (const char* col : {"tau1", "tau2"}) {
    const double d = max_dev(a, b, col), dfl = max_dev(a, c, col);
    std::printf("[fixed-cl] %s max |%s - double| over %zu periods: fixed %.4g N m, float %.4g N m\n", cfg.name.c_str(),
                col, a.rows.size(), d, dfl);
    EXPECT_GE(d, 0.0);
    EXPECT_LE(d, std::fmax(3.0 * dfl, 1.0));
  }
}
}  // namespace

TEST(FixedClosedLoop, RobotVfc) { robot_case(sim::robot::vfc_config(), "contour_err_max_last_window_m", 0.3e-3); }
TEST(FixedClosedLoop, RobotNf) { robot_case(sim::robot::nf_config(), "final_error_m", 0.3e-3); }
#endif
