// Replay rig of the UUV node (fw::app::UuvNode, scenario uuv-track): the six navigation
// frames UUV_NAV_V, _W, _Q0.._Q3 in, UUV_THRUST + UUV_TORQUE out (0.1 N, 10 mN·m), through the
// hal::can codec. The controller parameters (sim_host/scenarios/uuv/track.cpp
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

template <class Bus>
class BusNav final : public hal::NavSensor {
 public:
  explicit BusNav(Bus& b) : b_(b) {}
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> r;
    hal::Status worst = hal::Status::kOk;
    std::uint32_t age = 0;
    auto get = [&](int slot, int sig) {
      const Slot& s = b_.sensor(slot);
      if (static_cast<int>(s.status) > static_cast<int>(worst)) worst = s.status;
      if (s.age > age) age = s.age;
      return s.d.raw[sig];
    };
    // Layout of hal/can/protocol.hpp (as sim_host/can/src/sys_uuv.cpp): V {vx,vy,vz},
    // W {wx,wy,valid}, Q0 {q0,px}, Q1 {q1,py}, Q2 {q2,pz}, Q3 {q3,wz}.
    for (int i = 0; i < 3; ++i) {
      r.value.v[i] = get(0, i);
      r.value.p[i] = get(2 + i, 1);
    }
    r.value.w[0] = get(1, 0);
    r.value.w[1] = get(1, 1);
    r.value.w[2] = get(5, 1);
    for (int i = 0; i < 4; ++i) r.value.q[i] = get(2 + i, 0);
    const std::int32_t valid = get(1, 2);
    if (worst == hal::Status::kOk && (valid & hal::kUuvNavAll) != hal::kUuvNavAll) worst = hal::Status::kInvalid;
    r.status = worst;
    r.age = age;
    return r;
  }

 private:
  Bus& b_;
};

template <class Bus>
class BusThrusters final : public hal::Thrusters {
 public:
  explicit BusThrusters(Bus& b) : b_(b) {}
  hal::Status write(const hal::ThrustCommand& c) override {
    b_.stage(0, 0, c.thrust_dN);
    b_.stage(0, 1, c.torque_cNm[0]);
    b_.stage(1, 0, c.torque_cNm[1]);
    return b_.stage(1, 1, c.torque_cNm[2]);
  }

 private:
  Bus& b_;
};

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
    using Bus = ReplayBus<6, 2>;
    Rig(fw::timing::Clock& clock, const Config& cfg)
        : bus_(hal::can::Node::kUuv),
          nav_(bus_),
          thr_(bus_),
          node_(nav_, thr_, cast_uuv_params<S>(cfg), S(1e-3), fw::uuv::SoftStartSine<S>{}, 1e-3),
          loop_(node_, clock) {}
    void receive(const std::int32_t* w) { bus_.receive(w, kSensFrames); }
    fw::app::LoopReport run(std::uint32_t k) { return loop_.run_once(k); }
    void transmit(std::uint32_t k) { bus_.transmit(k, frames_); }
    void output(std::int32_t* w) const {
      Bus::command_values(frames_[0], w, 2);
      Bus::command_values(frames_[1], w + 2, 2);
    }
    const fw::app::ControlLoop<Node>& loop() const { return loop_; }

   private:
    Bus bus_;
    BusNav<Bus> nav_;
    BusThrusters<Bus> thr_;
    Node node_;
    fw::app::ControlLoop<Node> loop_;
    hal::can::Frame frames_[2];
  };
};

}  // namespace replay
