// The UUV scenarios' one definition (the interface in sim/can/scenario.hpp): the config from
// name + options, the plant adapter (the navigation solution in the six UUV_NAV_* frames,
// UUV_THRUST + UUV_TORQUE -> UuvActuatorMsg), the node on fw::app::UuvCanDevices, the trace
// columns of each side, and the summary figures (TrackSummary). No derived columns: V is the
// node's own. The in-process runner, the SocketCAN plant and node processes and both
// registries (hil, can_hil) use it.
#pragma once

#include <string>
#include <vector>

#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "hal/can/codec.hpp"
#include "hal/can/protocol.hpp"
#include "hal/uuv_msgs.hpp"
#include "sim/can/runtime.hpp"
#include "sim/uuv/plant.hpp"
#include "sim/uuv/track.hpp"

namespace sim::uuv {

/// The UUV's scenarios: name, description, base config (nullptr: not one run of the
/// definition, e.g. the gain sweep).
struct ScenarioEntry {
  const char* name;
  const char* description;
  TrackConfig (*config)();
};
const std::vector<ScenarioEntry>& scenario_table();

struct Definition {
  using Config = TrackConfig;
  using Fixed = fw::UuvFixed;
  using Getter = sim::can::CanScenario::Getter;
  static constexpr hal::can::Node kNode = hal::can::Node::kUuv;
  /// The plant process ends the run at the first period whose plant state is not finite.
  static constexpr bool kStopWhenNotFinite = true;

  /// The named scenario's config with --duration (< 0: its own) and the --key=value options
  /// (apply_options); false with the one-line reason in err for an unknown scenario, an
  /// unknown option or a bad value.
  static bool config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& c,
                     std::string& err);
  static std::vector<std::uint8_t> command_msgs() { return {hal::can::kMsgCommand0, hal::can::kMsgCommand0 + 1}; }
  static double dt(const Config& c) { return 1.0 / c.rate_hz; }
  /// Periods 0 .. steps - 1 (or until the state is not finite).
  static long steps(const Config& c) { return std::lround(c.duration_s * c.rate_hz) - 1; }
  static fw::app::LoopConfig loop_config(const Config& c);
  static const char* timing_node() { return "uuv_node"; }
  static std::vector<std::string> trace_columns();
  static std::vector<std::string> plant_columns();
  static std::vector<std::string> node_columns();
  static std::vector<std::string> derived_columns() { return {}; }
  static void write_json(const Config& c, const std::string& scalar, const std::string& path);

  class Plant {
   public:
    explicit Plant(const Config& c);
    void sensor(std::uint32_t k, std::vector<hal::can::Frame>& out);
    void command(const hal::can::Decoded* cmd, const bool* got, bool hold_ok);
    void advance(double dt) { plant_.advance(dt); }
    void row(std::uint32_t k, std::vector<double>& out) const;
    bool state_finite() const { return plant_.state().pack().allFinite(); }

   private:
    Config c_;
    sim::uuv::Plant plant_;
    hal::UuvActuatorMsg applied_{};
    fw::uuv::SoftStartSine<double> traj_;
  };

  template <typename S>
  struct Node {
    using Type = fw::app::UuvNode<S>;
    Node(hal::can::NodeBus& bus, const Config& c)
        : dev(bus), node(dev.nav, dev.thrusters, controller_params<S>(c), dt(c)) {}
    fw::app::UuvCanDevices dev;
    Type node;
    void before(std::uint32_t) {}
    void row(std::uint32_t k, const fw::app::LoopReport& rep, std::vector<double>& r) const {
      const auto& o = node.last_output();
      auto d = [](const auto& x) { return static_cast<double>(x); };
      r = {d(k), d(o.r(0)), d(o.r(1)), d(o.r(2)), d(o.z(0)), d(o.z(1)), d(o.z(2)), d(o.V), d(o.rho1), d(o.rho2),
           d(o.u1_raw), d(o.u2_raw(0)), d(o.u2_raw(1)), d(o.u2_raw(2)), d(o.ubar1(0)), d(o.ubar1(1)), d(o.ubar1(2)),
           d(o.ubar1_dot(0)), d(o.ubar1_dot(1)), d(o.ubar1_dot(2)), o.sat_u1 ? 1.0 : 0.0, o.sat_u2 ? 1.0 : 0.0,
           rep.safe ? 1.0 : 0.0, d(static_cast<int>(rep.reason))};
    }
  };

  class Derive {
   public:
    explicit Derive(const Config&) {}
    std::vector<double> operator()(const Getter&) const { return {}; }
  };

  /// TrackSummary over the trace rows; `rows` (optional) receives every period. add() is
  /// false at the first row whose state or V is not finite: the run ends there.
  class Metrics {
   public:
    explicit Metrics(const Config& c, std::vector<TrackRow>* rows = nullptr);
    bool add(const Getter& g);
    TrackSummary finish() const;

   private:
    Config c_;
    std::vector<TrackRow>* rows_;
    double dt_;
    TrackSummary s_;
    double last_outside_ = -1.0, prev_v_ = -1.0;
    bool prev_outside_ = false;
    double ss_sum_ = 0.0, u2_sq_ = 0.0, u1_sq_ = 0.0, w_sq_ = 0.0;
    long sign_changes_[3] = {0, 0, 0}, reversals_[3] = {0, 0, 0};
    int rev_state_[3] = {0, 0, 0};  ///< last side (+1 / -1) beyond +-1 N m
    double prev_u2_[3] = {0.0, 0.0, 0.0};
    long ss_n_ = 0;
  };
};

}  // namespace sim::uuv
