// Registers the robot scenarios (sim/robot/definition.hpp) with the hil runner and with
// can_hil: both lists come from the one scenario table.
#include <cstdio>
#include <string>

#include "registry.hpp"
#include "run_support.hpp"
#include "sim/can/scenario.hpp"
#include "sim/robot/definition.hpp"

namespace sim::robot {

namespace {

hil::RunResult run(const std::string& name, const hil::RunOptions& opts) {
  hil::RunResult r;
  if (opts.bus != "inproc") {
    r.headline = "bus '" + opts.bus + "' not available for the robot yet (inproc only)";
    return r;
  }
  ScenarioConfig cfg;
  if (!Definition::config(name, opts.duration_s, opts.extra, cfg, r.headline)) return r;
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
  for (const ScenarioEntry& e : scenario_table()) {
    const std::string name = e.name;
    const ScenarioConfig c = e.config();
    char len[32];
    std::snprintf(len, sizeof len, "%s%.0f s", c.compare_frozen ? "2 x " : "", c.duration_s);
    reg.add({name, "robot", e.description, [name](const hil::RunOptions& o) { return run(name, o); }, len, true,
             [name](const hil::RunOptions& o) {
               return sim::can::config_error<Definition>(name, o.duration_s, o.extra);
             }});
  }
}

}  // namespace sim::robot

namespace sim::can {
void register_robot() {
  for (const sim::robot::ScenarioEntry& e : sim::robot::scenario_table())
    can_scenarios().push_back(can_scenario<sim::robot::Definition>(e.name, "robot"));
}
}  // namespace sim::can
