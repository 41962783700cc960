// Registers robot-vfc and robot-nf with the hil runner.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "registry.hpp"
#include "run_support.hpp"
#include "sim/robot/scenario.hpp"

namespace sim::robot {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// "a,b,c" -> {a, b, c}; empty if any field is not a number.
std::vector<double> parse_list(const std::string& v) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= v.size()) {
    const std::size_t c = std::min(v.find(',', pos), v.size());
    const std::string f = v.substr(pos, c - pos);
    char* end = nullptr;
    const double d = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size()) return {};
    out.push_back(d);
    pos = c + 1;
  }
  return out;
}

hil::RunResult run(ScenarioConfig cfg, const hil::RunOptions& opts) {
  hil::RunResult r;
  if (opts.bus != "inproc") {
    r.headline = "bus '" + opts.bus + "' not available for the robot yet (inproc only)";
    return r;
  }
  if (opts.duration_s > 0.0) cfg.duration_s = opts.duration_s;
  // Scenario-specific options (docs/robot.md): velocity_hz=F (velocity filter corner),
  // goal=X,Y (NF goal), adapt=on|off (update law on / θ̂ frozen at theta0), theta0=a,b,c,d,e
  // (initial θ̂ of the mode's controller), gradient=qq|xx (V = qᵀq or ½xᵀx in the VFC's
  // norm-squared term), rho=F (its weight), q0=D1,D2 (start, degrees), payload=KG (tip mass
  // of the plant), compare_frozen=1 (also run frozen into DIR/frozen).
  const bool vfc_mode = cfg.mode == fw::app::RobotMode::kVelocityField;
  for (const std::string& e : opts.extra) {
    const auto eq = e.find('=');
    const std::string k = e.substr(0, eq), v = e.substr(eq + 1);
    const std::vector<double> nums = parse_list(v);
    if (k == "velocity_hz" && nums.size() == 1) {
      cfg.node.velocity_wn_rad_s = 2.0 * kPi * nums[0];
    } else if (k == "goal" && nums.size() == 2) {
      cfg.node.nf.world.goal1 = nums[0];
      cfg.node.nf.world.goal2 = nums[1];
    } else if (k == "adapt" && (v == "on" || v == "off")) {
      cfg.node.vfc.adapt = cfg.node.nf.adapt = v == "on";
    } else if (k == "theta0" && nums.size() == 5) {
      for (int i = 0; i < 5; ++i) (vfc_mode ? cfg.node.vfc.theta0 : cfg.node.nf.theta0)[i] = nums[static_cast<std::size_t>(i)];
    } else if (k == "gradient" && (v == "qq" || v == "xx")) {
      cfg.node.vfc.gradient = v == "xx" ? fw::robot::GradientTerm::kTaskHalfNorm : fw::robot::GradientTerm::kJointQuadratic;
    } else if (k == "rho" && nums.size() == 1) {
      cfg.node.vfc.rho = nums[0];
    } else if (k == "q0" && nums.size() == 2) {
      cfg.q0 = {nums[0] * kPi / 180.0, nums[1] * kPi / 180.0};
    } else if (k == "payload" && nums.size() == 1) {
      cfg.plant.payload_kg = nums[0];
    } else if (k == "compare_frozen" && nums.size() == 1) {
      cfg.compare_frozen = nums[0] != 0.0;
    } else {
      r.headline = "bad robot option --" + e +
                   " (velocity_hz=F, goal=X,Y, adapt=on|off, theta0=a,b,c,d,e, gradient=qq|xx, rho=F, q0=D1,D2, "
                   "payload=KG, compare_frozen=0|1)";
      return r;
    }
  }
  if (cfg.metrics_window_s > cfg.duration_s) cfg.metrics_window_s = cfg.duration_s;
  Metrics m;
  if (opts.scalar == "double") {
    m = cfg.compare_frozen ? run_with_frozen<double>(cfg, opts.out_dir) : run_scenario<double>(cfg, opts.out_dir);
  } else if (opts.scalar == "float") {
    m = cfg.compare_frozen ? run_with_frozen<float>(cfg, opts.out_dir) : run_scenario<float>(cfg, opts.out_dir);
  } else if (opts.scalar == "fixed") {  // fw::RobotFixed (fw/core/fixed_formats.hpp)
    m = cfg.compare_frozen ? run_with_frozen<fw::RobotFixed>(cfg, opts.out_dir)
                           : run_scenario<fw::RobotFixed>(cfg, opts.out_dir);
  } else {
    r.headline = "scalar '" + opts.scalar + "' not supported by the robot controllers (double|float|fixed)";
    return r;
  }
  hil::make_plots("plot_robot.py", opts.out_dir, opts);
  r.ok = m.ok;
  r.headline = m.headline;
  r.metrics = m.values;
  return r;
}

}  // namespace

void register_scenarios(hil::Registry& reg) {
  reg.add({"robot-vfc", "robot",
           "2-link WAM, adaptive velocity-field control (2.9)-(2.10) on the circular contour, 30 s",
           [](const hil::RunOptions& o) { return run(vfc_config(), o); }});
  reg.add({"robot-nf", "robot",
           "2-link WAM, adaptive navigation-function control (2.31)-(2.32) through 4 obstacles, 20 s",
           [](const hil::RunOptions& o) { return run(nf_config(), o); }});
  reg.add({"robot-vfc-adapt", "robot",
           "robot-vfc twice: adaptation (2.10) on, and theta-hat frozen at its start (DIR/frozen), 30 s",
           [](const hil::RunOptions& o) { return run(vfc_adapt_config(), o); }});
  reg.add({"robot-nf-adapt", "robot",
           "robot-nf from theta-hat(0) = theta/2, adaptation (2.32) on and frozen (DIR/frozen), 20 s",
           [](const hil::RunOptions& o) { return run(nf_adapt_config(), o); }});
}

}  // namespace sim::robot
