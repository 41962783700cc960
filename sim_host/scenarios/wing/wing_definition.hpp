// The wing scenarios' one definition (the interface in sim/can/scenario.hpp): the config from
// name + options, the plant adapter (WingSensorMsg -> WING_PITCH + WING_FLAP, WING_FLAP_CMD ->
// WingActuatorMsg), the node on fw::app::WingCanDevices with its switch-on, the trace columns
// of each side, V2 (3.39) and |x̃| from the merged row (true state from the plant, estimates
// and the K-filter state estimate x̂ from the node), and the metrics. The in-process runner,
// the SocketCAN plant and node processes and both registries (hil, can_hil) use it.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "hal/can/protocol.hpp"
#include "hal/wing_msgs.hpp"
#include "sim/can/runtime.hpp"
#include "wing_plant.hpp"
#include "wing_scenario.hpp"

namespace sim::wing {

/// The wing's scenarios: name, description, and whether it is one run of the definition (the
/// side-by-side comparisons are several runs, in-process only).
struct ScenarioEntry {
  const char* name;
  const char* description;
  bool single_run;
};
const std::vector<ScenarioEntry>& scenario_table();

/// Command-line options (docs/wing.md) applied to a config; an unknown option or a bad value
/// throws sim::cli::BadArgument (one line).
void apply_options(ScenarioConfig& c, double duration_s, const std::vector<std::string>& extra);

struct Definition {
  using Config = ScenarioConfig;
  using Fixed = fw::WingFixed;
  using Getter = sim::can::CanScenario::Getter;
  static constexpr bool kStopWhenNotFinite = false;  ///< a diverged plant runs to the end
  static constexpr hal::can::Node kNode = hal::can::Node::kWing;
  static constexpr int kTh0 = fw::wing::kNumTheta0, kTh1 = fw::wing::kNumTheta1;

  static bool config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& c,
                     std::string& err);
  static std::vector<std::uint8_t> command_msgs() { return {hal::can::kMsgCommand0}; }
  static double dt(const Config& c) { return c.dt; }
  /// Periods 0 .. steps - 1.
  static long steps(const Config& c) { return std::lround(c.duration / c.dt) - 1; }
  static fw::app::LoopConfig loop_config(const Config& c) {
    fw::app::LoopConfig lc;
    lc.period_ns = static_cast<std::uint32_t>(c.dt * 1e9 + 0.5);
    return lc;
  }
  static const char* timing_node() { return "wing_node"; }
  static std::vector<std::string> trace_columns();
  static std::vector<std::string> plant_columns();
  static std::vector<std::string> node_columns();
  static std::vector<std::string> derived_columns() { return {"V2", "xtilde_norm"}; }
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
    WingPlant plant_;
    hal::WingActuatorMsg applied_{};
    const hal::can::MessageDef* pitch_;
    const hal::can::MessageDef* flap_;
  };

  template <typename S>
  struct Node {
    using Type = fw::app::WingNode<S>;
    // The controller's Params are double-valued for every S; copied whole, so every field of
    // the scenario's controller configuration reaches the node.
    Node(hal::can::NodeBus& bus, const Config& c)
        : dev(bus), node(dev.pitch, dev.flap, c.ctl), c_(c), of_(fw::wing::derive_output_feedback(c.plant.wing, c.U)) {}
    fw::app::WingCanDevices dev;
    Type node;
    /// The scenario's switch-on, on the node's period grid.
    void before(std::uint32_t k) { node.set_control_enabled(static_cast<double>(k) * c_.dt >= c_.control_on_time - 1e-9); }
    void row(std::uint32_t k, const fw::app::LoopReport& rep, std::vector<double>& o) const {
      const auto& ab = node.controller().backstepping();
      const auto& out = node.last_output();
      const auto th0 = ab.theta0_hat();
      const auto th1 = ab.theta1_hat();
      double nb0 = 0, nb1 = 0;
      for (int i = 0; i < fw::wing::kNumTheta0; ++i) {
        nb0 += th0(i) * th0(i) / (ab.sigma0()(i) * ab.sigma0()(i));
        nb1 += th1(i) * th1(i) / (ab.sigma1()(i) * ab.sigma1()(i));
      }
      nb0 = std::sqrt(nb0);
      nb1 = std::sqrt(nb1);
      // the K-filter state estimate (3.17) with the true parameters: x̃ = T z - x̂ at the merge
      const fw::Vec4<double> xhat = fw::wing::KFilterBank<double>::estimate(ab.filter_bank(), of_.theta, of_.B);
      o = {static_cast<double>(k), static_cast<double>(out.beta_d), static_cast<double>(out.act.beta_c),
           static_cast<double>(out.act.r), static_cast<double>(out.ab.e1), static_cast<double>(out.ab.e2), nb0, nb1,
           th0(0), th1(fw::wing::kNumTheta), th1(fw::wing::kNumTheta + 1), th1(fw::wing::kNumTheta + 2), th1(1),
           th1(3), rep.safe ? 1.0 : 0.0, static_cast<double>(rep.reason)};
      for (int i = 0; i < kTh0; ++i) o.push_back(th0(i));
      for (int i = 0; i < kTh1; ++i) o.push_back(th1(i));
      for (int i = 0; i < 4; ++i) o.push_back(xhat(i));
    }

   private:
    Config c_;
    fw::wing::OutputFeedbackModel of_;
  };

  /// V2 (3.39) in double at the true state and |x̃|, from the merged row.
  class Derive {
   public:
    explicit Derive(const Config& c);
    std::vector<double> operator()(const Getter& g) const;

   private:
    fw::wing::OutputFeedbackModel of_;
    fw::wing::AdaptiveBackstepping<double> ab_;  ///< the node's design: σ, P, β2, gains
  };

  class Metrics {
   public:
    explicit Metrics(const Config& c) : c_(c) {}
    void add(const Getter& g);
    sim::wing::Metrics finish() const;

   private:
    Config c_;
    sim::wing::Metrics m_;
    double v2_min_ = 1e300, v2_on_ = -1;
    double last_alpha_out_ = -1, last_h_out_ = -1;
    double lco_max_ = -1e9, lco_min_ = 1e9, lco_sum_ = 0;
    long lco_n_ = 0, n_ = 0;
    std::vector<double> lco_t_, lco_a_, t_, u_, v2_;
  };
};

}  // namespace sim::wing
