// The robot scenarios' one definition (the interface in sim/can/scenario.hpp): the config
// from name + options, the plant adapter (RobotSensorMsg -> ROBOT_ENC, ROBOT_TORQUE ->
// RobotActuatorMsg), the node on fw::app::RobotCanDevices, the trace columns of each side, V
// (2.21) / (2.36) from the merged row, and the metrics with their headline. The in-process
// runner, the SocketCAN plant and node processes and both registries (hil, can_hil) use it.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "hal/can/protocol.hpp"
#include "sim/can/runtime.hpp"
#include "sim/robot/plant.hpp"
#include "sim/robot/scenario.hpp"

namespace sim::robot {

/// The robot's scenarios: name, description, base config.
struct ScenarioEntry {
  const char* name;
  const char* description;
  ScenarioConfig (*config)();
};
const std::vector<ScenarioEntry>& scenario_table();

struct Definition {
  using Config = ScenarioConfig;
  using Fixed = fw::RobotFixed;
  using Getter = sim::can::CanScenario::Getter;
  static constexpr bool kStopWhenNotFinite = false;  ///< a diverged plant runs to the end
  static constexpr hal::can::Node kNode = hal::can::Node::kRobot;

  /// The named scenario's config with --duration (< 0: its own) and the --key=value options
  /// (docs/robot.md); false with `err` on an unknown name or a bad option.
  static bool config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& c,
                     std::string& err);
  static std::vector<std::uint8_t> command_msgs() { return {hal::can::kMsgCommand0}; }
  static double dt(const Config& c) { return c.dt_s; }
  static long steps(const Config& c);
  static fw::app::LoopConfig loop_config(const Config& c);
  static const char* timing_node() { return "robot_node"; }
  static std::vector<std::string> trace_columns();
  static std::vector<std::string> plant_columns();
  static std::vector<std::string> node_columns();
  static std::vector<std::string> derived_columns() { return {"V"}; }
  /// V (2.21) / (2.36) in double at the true state, from the merged row.
  class Derive {
   public:
    explicit Derive(const Config& c);
    std::vector<double> operator()(const Getter& g) const;

   private:
    Config c_;
    fw::robot::Theta<double> theta_;  ///< the plant's true θ
  };
  static void write_json(const Config& c, const std::string& scalar, const std::string& path);

  class Plant {
   public:
    explicit Plant(const Config& c);
    void sensor(std::uint32_t k, std::vector<hal::can::Frame>& out);
    void command(const hal::can::Decoded* cmd, const bool* got, bool hold_ok);
    void advance(double dt) { plant_.advance(dt); }
    void row(std::uint32_t k, std::vector<double>& out) const;
    bool state_finite() const;

   private:
    Config c_;
    sim::robot::Plant plant_;
    hal::RobotActuatorMsg applied_{};
    const hal::can::MessageDef* enc_;
  };

  template <typename S>
  struct Node {
    using Type = fw::app::RobotNode<S>;
    Node(hal::can::NodeBus& bus, const Config& c)
        : dev(bus), node(dev.enc1, dev.enc2, dev.dac1, dev.dac2, cast_config<S>(c.node)) {}
    fw::app::RobotCanDevices dev;
    Type node;
    void before(std::uint32_t) {}
    void row(std::uint32_t k, const fw::app::LoopReport& rep, std::vector<double>& o) const {
      const auto& in = node.internals();
      o = {static_cast<double>(k), static_cast<double>(in.q(0)), static_cast<double>(in.q(1)),
           static_cast<double>(in.qd(0)), static_cast<double>(in.qd(1)), static_cast<double>(in.eta(0)),
           static_cast<double>(in.eta(1)), static_cast<double>(in.theta_hat(0)), static_cast<double>(in.theta_hat(1)),
           static_cast<double>(in.theta_hat(2)), static_cast<double>(in.theta_hat(3)),
           static_cast<double>(in.theta_hat(4)), static_cast<double>(in.tau_cmd(0)), static_cast<double>(in.tau_cmd(1)),
           in.limited ? 1.0 : 0.0, rep.safe ? 1.0 : 0.0, static_cast<double>(static_cast<int>(in.status)),
           static_cast<double>(rep.reason)};
    }
  };

  /// The headline figures, accumulated over the trace rows.
  class Metrics {
   public:
    explicit Metrics(const Config& c);
    void add(const Getter& g);
    sim::robot::Metrics finish() const;

   private:
    Config c_;
    bool vfc_;
    long steps_;
    long k_ = 0;
    double contour_err_last_ = 0.0, eta_max_last_ = 0.0, eta_max_all_ = 0.0, contour_sq_last_ = 0.0;
    double eta_sq_last_ = 0.0;
    long n_last_ = 0;
    double goal_err_integral_ = 0.0;
    double ang_prev_ = 0.0, ang_unwrapped_ = 0.0, ang_at_window_ = 0.0;
    bool have_ang_ = false, have_window_ = false;
    double t_reach_contour_ = -1.0;
    double v0_, v_prev_, v_last_, v_max_rise_ = 0.0, v_sum_rise_ = 0.0;
    double th_min_[5], th_max_[5], th_end_[5] = {};
    double min_clear_, min_ws_clear_;
    double t_goal_ = -1.0, final_err_ = 0.0, phi0_ = 0.0;
    long limited_periods_ = 0, safe_periods_ = 0, bad_v_ = 0;
    double tau_abs_max_[2] = {0.0, 0.0};
  };
};

}  // namespace sim::robot
