// Robot scenarios: one config struct per run (serialised whole into scenario.json) and the
// in-process runs of the scenario definition (sim/robot/definition.hpp: the frames of each
// period through an in-memory CAN port to the node, sim/can/scenario.hpp run_inproc).
#pragma once

#include <array>
#include <map>
#include <string>

#include "fw/app/robot_config.hpp"
#include "fw/app/robot_node.hpp"
#include "sim/robot/plant.hpp"

namespace sim::robot {

struct ScenarioConfig {
  std::string name = "robot-vfc";
  fw::app::RobotMode mode = fw::app::RobotMode::kVelocityField;
  double duration_s = 30.0;
  double dt_s = fw::app::robot_config::kDt;              ///< loop period = plant step (firmware configuration)
  PlantParams plant{};
  std::array<double, 2> q0{0.0, -1.0471975511965976};  ///< rad
  fw::app::RobotNodeConfig<double> node{};             ///< controller params (cast to the run's scalar)
  double metrics_window_s = 10.0;                       ///< VFC: figures over the last window
  double goal_tolerance_m = 1e-3;                       ///< NF: "reached" = within this of x* and stays
  bool compare_frozen = false;                          ///< hil: also run with θ̂ frozen (run_with_frozen)
};

/// The two scenarios of the thesis with this project's choices (docs/robot.md).
ScenarioConfig vfc_config();
ScenarioConfig nf_config();
/// The same runs with adaptation on and θ̂ frozen side by side (run_with_frozen): the VFC from
/// its shipped estimates, the NF from θ̂2(0) = ½ θ (docs/robot.md "Does the adaptation matter").
ScenarioConfig vfc_adapt_config();
ScenarioConfig nf_adapt_config();

struct Metrics {
  bool ok = false;
  std::string headline;
  std::map<std::string, double> values;
};

/// Run a scenario in-process with controller scalar S ∈ {double, float, fw::RobotFixed}. If
/// out_dir is non-empty, writes out_dir/trace.csv, scenario.json and timing.json.
template <typename S>
Metrics run_scenario(const ScenarioConfig& cfg, const std::string& out_dir);

/// The run with adaptation on (into out_dir) and the same run with θ̂ frozen at theta0 (into
/// out_dir/frozen); the frozen run's metrics are added with the prefix "frozen_".
template <typename S>
Metrics run_with_frozen(const ScenarioConfig& cfg, const std::string& out_dir);

/// Cast every controller parameter to S.
template <typename S>
fw::app::RobotNodeConfig<S> cast_config(const fw::app::RobotNodeConfig<double>& c);

}  // namespace sim::robot
