// hil analyze wing --sweep [--U=20,15] [--modes=ideal,shipped] [--gammas=1e-4,...]
//                          [--fractions=0,0.2,0.5] [--law=thesis|normalised] [--nu=N]
//                          [--theta-min=F] [--duration=S] [--rate-hz=R] [--csv=FILE]
// Runs the Cartesian product of the lists through the lockstep scenario (double, no trace)
// and prints one markdown row per run: regulated or not, settling (or suppression) time,
// peak flap angle, the normalised estimate norms at the end. gamma = 0 is adaptation frozen
// at the initial estimates. U = 20 is the wing-u20 scenario, U = 15 the wing-u15-lco one
// (open loop 15 s, then control).
//   ideal:   apply_ideal_actuator (the thesis's conditions for 3.39)
//   shipped: the shipped servo, travel, rate limit, actuator extension and safeguards
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "wing_analysis.hpp"
#include "wing_scenario.hpp"

namespace sim::wing {

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<double> split_d(const std::string& s) {
  std::vector<double> out;
  for (const auto& x : split(s)) out.push_back(std::stod(x));
  return out;
}

}  // namespace

int sweep(const std::vector<std::string>& args) {
  std::vector<double> Us{20.0, 15.0};
  std::vector<std::string> modes{"ideal", "shipped"};
  std::vector<double> gammas{1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0};
  std::vector<double> fractions{0.0};
  std::string law = "thesis", csv;
  double nu = 1.0, theta_min = -1.0, duration = -1.0, rate_hz = -1.0;
  for (const auto& a : args) {
    const auto eq = a.find('=');
    const std::string k = a.substr(0, eq), v = eq == std::string::npos ? "" : a.substr(eq + 1);
    if (k == "--sweep") continue;
    if (k == "--U") Us = split_d(v);
    else if (k == "--modes") modes = split(v);
    else if (k == "--gammas") gammas = split_d(v);
    else if (k == "--fractions") fractions = split_d(v);
    else if (k == "--law") law = v;
    else if (k == "--nu") nu = std::stod(v);
    else if (k == "--theta-min") theta_min = std::stod(v);
    else if (k == "--duration") duration = std::stod(v);
    else if (k == "--rate-hz") rate_hz = std::stod(v);
    else if (k == "--csv") csv = v;
    else {
      std::fprintf(stderr, "wing --sweep: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::FILE* f = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
  if (f != nullptr) {
    std::fprintf(f, "U,mode,law,theta_min,init_fraction,gamma,regulated,settle_s,peak_abs_beta_rad,max_abs_alpha_rad,"
                    "final_abs_alpha_rad,iae_alpha_rad_s,thb0_end,thb1_end,theta_norm_max,safe_periods\n");
  }
  std::printf("| U | actuator | law | theta(0) | gamma | regulated | settling [s] | peak abs(beta) [rad] | max abs(alpha) [rad] "
              "| final abs(alpha) [rad] | IAE alpha [rad s] | norm thb0 end | norm thb1 end | safe periods |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (double U : Us) {
    for (const auto& mode : modes) {
      for (double fr : fractions) {
        for (double g : gammas) {
          ScenarioConfig c = make_config(U < 17.5 ? "wing-u15-lco" : "wing-u20");
          if (mode == "ideal") apply_ideal_actuator(c);
          if (duration > 0) c.duration = duration;
          if (rate_hz > 0) set_loop_rate(c, rate_hz);
          c.ctl.ab.initial_fraction = fr;
          c.ctl.ab.gamma1 = g;
          c.ctl.ab.gamma2 = g;
          c.ctl.ab.law = law == "normalised" ? fw::wing::UpdateLaw::kNormalisedGradient : fw::wing::UpdateLaw::kThesisGradient;
          c.ctl.ab.nu = nu;
          c.ctl.ab.theta_bar_min = theta_min;
          const Metrics m = run_scenario(c, "double", "").m;
          const bool reg = m.finite && m.suppress_time >= 0 && m.final_alpha < c.settle_tol;
          char tm[32];
          if (reg) std::snprintf(tm, sizeof tm, "%.2f", m.suppress_time);
          else std::snprintf(tm, sizeof tm, "-");
          std::printf("| %.0f | %s | %s%s | %.2f x nominal | %.0e | %s | %s | %.3g | %.3g | %.3g | %.3g | %.4g | %.4g | %d |\n", U,
                      mode.c_str(), law.c_str(), theta_min >= 0 ? " + box" : "", fr, g, reg ? "yes" : "no", tm,
                      m.max_abs_beta, m.max_abs_alpha_on, m.final_alpha, m.iae_alpha, m.thb0_end, m.thb1_end,
                      m.safe_periods);
          std::fflush(stdout);
          if (f != nullptr) {
            std::fprintf(f, "%.17g,%s,%s,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", U,
                         mode.c_str(), law.c_str(), theta_min, fr, g, reg ? 1 : 0, m.suppress_time, m.max_abs_beta,
                         m.max_abs_alpha_on, m.final_alpha, m.iae_alpha, m.thb0_end, m.thb1_end, m.theta_norm_max,
                         m.safe_periods);
          }
        }
      }
    }
  }
  if (f != nullptr) std::fclose(f);
  return 0;
}

}  // namespace sim::wing
