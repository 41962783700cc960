// Replay rig of the wing node (fw::app::WingNode, scenarios wing-u20 / wing-u15-lco):
// WING_PITCH (Pitch, Valid) and WING_FLAP (FlapAngle, FlapRate, Valid) frames in, one
// WING_FLAP_CMD frame out (µrad), through the node's CAN layer (replay_bus.hpp); plus one word per period with
// the scenario's control switch (wing-u15-lco runs open loop until 15 s).
// The controller parameters depend on the scenario (U, plant servo, travel): the recording
// carries them as generated code, replay_config(FlutterParams&), for the target.
#pragma once

#include <cstdint>

#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"
#include "replay_bus.hpp"

namespace replay {

void replay_config(fw::wing::FlutterParams& p);  ///< generated with the recording (target)

template <int kId>
struct WingRig {
  static constexpr const char* kName = kId == 20 ? "wing-u20" : "wing-u15-lco";
  static constexpr int kSensFrames = 2;
  static constexpr int kIn = kSensFrames * kWordsPerFrame + 1;
  static constexpr int kOut = 1;
  /// Float-vs-double tolerance of the flap command, µrad: 0.1 % of the 0.26 rad travel
  /// (wing-u20: the host float replay stays within 18 µrad, the target within 22).
  static constexpr std::int32_t kTol[kOut] = {260};
  /// wing-u15-lco after the switch-on at 15 s (period 15000): the flap saturates in the limit
  /// cycle and a float and a double controller fed the identical recorded measurements part
  /// in single periods, when the saturated command changes side a period earlier or later
  /// (host float vs double 22,367 µrad = 8.6 % of the travel, target vs double 35,986 µrad =
  /// 13.8 %, target vs host float 56,169 µrad). The replay can only bound this: 25 % of the
  /// travel there; before the switch-on the 0.1 % bound holds (docs/timing.md).
  static std::int32_t tolerance(std::uint32_t period, int c) {
    return (kId == 15 && period >= 15000U) ? 65000 : kTol[c];
  }

  using Config = fw::wing::FlutterParams;
  static Config target_config() {
    Config c;
    replay_config(c);
    return c;
  }

  template <typename S>
  class Rig {
   public:
    using Node = fw::app::WingNode<S>;
    Rig(fw::timing::Clock& clock, const Config& cfg)
        : side_(hal::can::Node::kWing, 1000U),
          node_(side_.dev.pitch, side_.dev.flap, cfg),
          loop_(node_, clock, fw::app::LoopConfig{}, &side_.bus) {}
    void receive(const std::int32_t* w, std::uint32_t k) {
      (void)side_.receive(w, kSensFrames, k);
      node_.set_control_enabled(w[kSensFrames * kWordsPerFrame] != 0);
    }
    fw::app::LoopReport run(std::uint32_t k) { return loop_.run_once(k); }
    void transmit(std::uint32_t) {}  // the loop's write phase sent the command frame
    void output(std::int32_t* w) const {
      side_.command_values(hal::can::make_id(hal::can::Node::kWing, fw::app::WingCanDevices::kFlapCmd.msg), w, kOut);
    }
    const fw::app::ControlLoop<Node>& loop() const { return loop_; }

   private:
    BusSide<fw::app::WingCanDevices> side_;
    Node node_;
    fw::app::ControlLoop<Node> loop_;
  };
};

using WingU20Rig = WingRig<20>;
using WingU15Rig = WingRig<15>;

}  // namespace replay
