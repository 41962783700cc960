// Replay rig of the UUV node (fw::app::UuvNode, scenario uuv-track): the six navigation
// frames UUV_NAV_V, _W, _Q0.._Q3 in, UUV_THRUST + UUV_TORQUE out (0.1 N, 10 mN·m), through the
// node's CAN layer (replay_bus.hpp). The controller parameters (sim_host/scenarios/uuv/track.cpp
// controller_params of the default TrackConfig) come with the recording as generated code.
#pragma once

#include <cstdint>

#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "hal/uuv_msgs.hpp"
#include "replay_bus.hpp"

namespace replay {

using UuvParamsD = fw::uuv::RobustTracking<double>::Params;
void replay_config(UuvParamsD& p);  ///< generated with the recording (target)

template <typename S>
typename fw::uuv::RobustTracking<S>::Params cast_uuv_params(const UuvParamsD& d) {
  typename fw::uuv::RobustTracking<S>::Params p;
  p.kr = S(d.kr);
  p.kz = S(d.kz);
  p.mu = S(d.mu);
  p.delta1 = S(d.delta1);
  p.eps = S(d.eps);
  p.eps1 = S(d.eps1);
  p.eps2 = S(d.eps2);
  for (int i = 0; i < 3; ++i) {
    p.m[i] = S(d.m[i]);
    p.j[i] = S(d.j[i]);
    p.u2_max[i] = S(d.u2_max[i]);
    p.rho1_c[i] = S(d.rho1_c[i]);
  }
  for (int i = 0; i < 4; ++i) p.rho2_c[i] = S(d.rho2_c[i]);
  for (int i = 0; i < 6; ++i) p.th1_hat[i] = S(d.th1_hat[i]);
  for (int i = 0; i < 9; ++i) p.th2_hat[i] = S(d.th2_hat[i]);
  p.g1_max = S(d.g1_max);
  p.g2_max = S(d.g2_max);
  p.u1_max = S(d.u1_max);
  return p;
}

struct UuvTrackRig {
  static constexpr const char* kName = "uuv-track";
  static constexpr int kSensFrames = 6;
  static constexpr int kIn = kSensFrames * kWordsPerFrame;
  static constexpr int kOut = 4;
  /// Float-vs-double tolerance: 0.1 % of each actuator range (thrust 0.1 N LSB, torques 10 mN·m
  /// LSB); the host float replay of 3,000 periods stays within 1 LSB (thrust) and 8,019 LSB =
  /// 80 N·m = 0.04 % (torques, during the saturated start transient).
  static constexpr std::int32_t kTol[kOut] = {20, 20000, 20000, 20000};  // 0.1 % of 2000 N, 2e5 N·m

  using Config = UuvParamsD;
  static Config target_config() {
    Config c;
    replay_config(c);
    return c;
  }

  template <typename S>
  class Rig {
   public:
    using Node = fw::app::UuvNode<S>;
    using Devices = fw::app::UuvCanDevices;
    Rig(fw::timing::Clock& clock, const Config& cfg)
        : side_(hal::can::Node::kUuv, 1000U),
          node_(side_.dev.nav, side_.dev.thrusters, cast_uuv_params<S>(cfg), 1e-3),
          loop_(node_, clock, fw::app::LoopConfig{}, &side_.bus) {}
    void receive(const std::int32_t* w, std::uint32_t k) { (void)side_.receive(w, kSensFrames, k); }
    fw::app::LoopReport run(std::uint32_t k) { return loop_.run_once(k); }
    void transmit(std::uint32_t) {}  // the loop's write phase sent the command frames
    void output(std::int32_t* w) const {
      side_.command_values(hal::can::make_id(hal::can::Node::kUuv, Devices::kThrust.msg), w, 2);
      side_.command_values(hal::can::make_id(hal::can::Node::kUuv, Devices::kTorque[1].msg), w + 2, 2);
    }
    const fw::app::ControlLoop<Node>& loop() const { return loop_; }

   private:
    BusSide<Devices> side_;
    Node node_;
    fw::app::ControlLoop<Node> loop_;
  };
};

}  // namespace replay
