// Registers robot-vfc and robot-nf with the hil runner.
#include <cstdio>
#include <string>

#include "registry.hpp"
#include "run_support.hpp"
#include "sim/robot/scenario.hpp"

namespace sim::robot {

namespace {

hil::RunResult run(ScenarioConfig cfg, const hil::RunOptions& opts) {
  hil::RunResult r;
  if (opts.bus != "inproc") {
    r.headline = "bus '" + opts.bus + "' not available for the robot yet (inproc only)";
    return r;
  }
  if (opts.duration_s > 0.0) cfg.duration_s = opts.duration_s;
  // Scenario-specific options: --velocity_hz=F (velocity filter corner), --goal=X,Y (NF goal).
  for (const std::string& e : opts.extra) {
    const auto eq = e.find('=');
    const std::string k = e.substr(0, eq), v = e.substr(eq + 1);
    if (k == "velocity_hz") {
      cfg.node.velocity_wn_rad_s = 2.0 * 3.14159265358979323846 * std::stod(v);
    } else if (k == "goal") {
      const auto c = v.find(',');
      cfg.node.nf.world.goal1 = std::stod(v.substr(0, c));
      cfg.node.nf.world.goal2 = std::stod(v.substr(c + 1));
    } else {
      r.headline = "unknown robot option --" + e + " (velocity_hz=F, goal=X,Y)";
      return r;
    }
  }
  if (cfg.metrics_window_s > cfg.duration_s) cfg.metrics_window_s = cfg.duration_s;
  Metrics m;
  if (opts.scalar == "double") {
    m = run_scenario<double>(cfg, opts.out_dir);
  } else if (opts.scalar == "float") {
    m = run_scenario<float>(cfg, opts.out_dir);
  } else if (opts.scalar == "fixed") {  // issue 8: fw::RobotFixed (fw/core/fixed_formats.hpp)
    m = run_scenario<fw::RobotFixed>(cfg, opts.out_dir);
  } else {
    r.headline = "scalar '" + opts.scalar + "' not supported by the robot controllers (double|float)";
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
}

}  // namespace sim::robot
