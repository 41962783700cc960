// Replay rig of the robot arm node (fw::app::RobotNode, scenarios robot-vfc / robot-nf):
// one ROBOT_ENC frame per period in (Enc1, Enc2, Status1, Status2), one ROBOT_TORQUE frame out
// (Tau1, Tau2 in mN·m), through the hal::can codec. See fixture_rig.hpp for the rig interface.
#pragma once

#include <cstdint>

#include "fw/app/loop.hpp"
#include "fw/app/robot_node.hpp"
#include "replay_bus.hpp"

namespace replay {

template <fw::app::RobotMode kMode>
struct RobotRig {
  static constexpr const char* kName = kMode == fw::app::RobotMode::kVelocityField ? "robot-vfc" : "robot-nf";
  static constexpr int kSensFrames = 1;
  static constexpr int kIn = kSensFrames * kWordsPerFrame;
  static constexpr int kOut = 2;
  /// Float-vs-double tolerance of the torque commands, mN·m: 0.1 % of the node's limits
  /// (40 / 20 N·m); the host float replay of the recorded 3,000 periods differs from the
  /// double run by at most 1 mN·m (both scenarios, rec_*.host.json).
  static constexpr std::int32_t kTol[kOut] = {40, 20};

  struct Config {};
  static Config target_config() { return Config{}; }

  template <typename S>
  class Rig {
   public:
    using Node = fw::app::RobotNode<S>;
    using Bus = ReplayBus<1, 1>;
    Rig(fw::timing::Clock& clock, const Config&)
        : bus_(hal::can::Node::kRobot),
          enc1_(bus_, 0, 0, 2),
          enc2_(bus_, 0, 1, 3),
          dac1_(bus_, 0, 0),
          dac2_(bus_, 0, 1),
          node_(enc1_, enc2_, dac1_, dac2_, node_config()),
          loop_(node_, clock) {}
    void receive(const std::int32_t* w) { bus_.receive(w, kSensFrames); }
    fw::app::LoopReport run(std::uint32_t k) { return loop_.run_once(k); }
    void transmit(std::uint32_t k) { bus_.transmit(k, frames_); }
    void output(std::int32_t* w) const { Bus::command_values(frames_[0], w, kOut); }
    const fw::app::ControlLoop<Node>& loop() const { return loop_; }

   private:
    static typename Node::Config node_config() {
      typename Node::Config c;  // the scenarios use the node's defaults (thesis gains)
      c.mode = kMode;
      return c;
    }
    Bus bus_;
    BusEncoder<Bus> enc1_, enc2_;
    BusDac<Bus> dac1_, dac2_;
    Node node_;
    fw::app::ControlLoop<Node> loop_;
    hal::can::Frame frames_[1];
  };
};

using RobotVfcRig = RobotRig<fw::app::RobotMode::kVelocityField>;
using RobotNfRig = RobotRig<fw::app::RobotMode::kNavigation>;

}  // namespace replay
