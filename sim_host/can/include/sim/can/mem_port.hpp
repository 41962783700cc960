// In-memory CAN link of the in-process runner: the node's hal::can::Port (the one NodeBus
// reads and writes) over two frame queues inside the one process, and the plant's end of it
// with the exchange of PlantSide (sensor frames of k, SYNC k, the node's command frames of k
// back). The node runs synchronously inside exchange(): NodeBus::wait, then fw::app::bus_period
// -- the same node-side code as SocketCAN and the flash images. The port's clock is simulated
// time (k dt), so the node's tick timeout measures periods, not wall time.
#pragma once

#include <cstdint>
#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <vector>

#include "hal/can/codec.hpp"
#include "hal/can/node_bus.hpp"
#include "hal/can/port.hpp"

namespace sim::can {

class MemPort final : public hal::can::Port {
 public:
  hal::can::Io send(const hal::can::Frame& f, int) override {
    to_plant.push_back(f);
    return hal::can::Io::kOk;
  }
  hal::can::Io recv(hal::can::Frame& f, int timeout_us, std::uint64_t* ts_ns = nullptr) override {
    if (to_node.empty()) {
      now_ += static_cast<std::uint64_t>(timeout_us > 0 ? timeout_us : 1);  // time passes while nothing comes
      return hal::can::Io::kTimeout;
    }
    f = to_node.front();
    to_node.pop_front();
    if (ts_ns != nullptr) *ts_ns = now_ * 1000ULL;
    return hal::can::Io::kOk;
  }
  bool link_up() const override { return true; }
  std::uint64_t now_us() const override { return now_; }
  void sleep_us(int us) override { now_ += static_cast<std::uint64_t>(us > 0 ? us : 0); }
  void set_now_us(std::uint64_t t) { now_ = t > now_ ? t : now_; }

  std::deque<hal::can::Frame> to_node;   ///< plant -> node
  std::deque<hal::can::Frame> to_plant;  ///< node -> plant

 private:
  std::uint64_t now_ = 0;
};

/// The plant's end: the interface of PlantSide::exchange over a MemPort, with the node run in
/// the call (`run_node(k)`: NodeBus::wait + bus_period).
class MemLink {
 public:
  MemLink(hal::can::Node node, double dt, std::vector<std::uint8_t> command_msgs)
      : node_(node), dt_(dt), cmds_(std::move(command_msgs)), dec_(node, hal::can::kRxCommand | hal::can::kRxStatus) {
    cfg_.node = node;
    cfg_.status_every = static_cast<std::uint32_t>(std::max(1L, std::lround(0.01 / dt)));
    cfg_.timing_every = static_cast<std::uint32_t>(std::max(1L, std::lround(0.1 / dt)));
    cfg_.idle_exit_us = 0x7FFFFFFF;
    bus_ = std::make_unique<hal::can::NodeBus>(port_, cfg_);
  }
  hal::can::NodeBus& bus() { return *bus_; }

  template <class RunNode>
  bool exchange(std::uint32_t k, const std::vector<hal::can::Frame>& sensor, hal::can::Decoded* cmd, bool* got,
                RunNode&& run_node) {
    port_.set_now_us(static_cast<std::uint64_t>(static_cast<double>(k) * dt_ * 1e6 + 0.5));
    for (const auto& f : sensor) port_.to_node.push_back(f);
    const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(node_, hal::can::kMsgSync));
    const std::int32_t raw[2] = {static_cast<std::int32_t>(k & 0x0FFFFFFFU), 0};
    hal::can::Frame sync;
    hal::can::encode(*m, raw, static_cast<std::uint8_t>(k % 16U), sync);
    port_.to_node.push_back(sync);
    std::uint32_t period = 0;
    if (bus_->wait(period)) run_node(period);
    for (std::size_t i = 0; i < cmds_.size(); ++i) got[i] = false;
    while (!port_.to_plant.empty()) {
      const hal::can::Frame f = port_.to_plant.front();
      port_.to_plant.pop_front();
      hal::can::Decoded d;
      const hal::can::Result r = dec_.decode(f, d);
      const std::uint8_t msg = hal::can::msg_of(f.id);
      if (r.msg == nullptr || msg == hal::can::kMsgStatus || msg == hal::can::kMsgTiming) continue;
      if (r.error == hal::can::Error::kOutOfRange || r.error == hal::can::Error::kNotAvailable ||
          r.error == hal::can::Error::kWrongDlc || d.counter != (k % hal::can::kCounterModulo))
        continue;
      for (std::size_t i = 0; i < cmds_.size(); ++i) {
        if (cmds_[i] == msg && !got[i]) {
          cmd[i] = d;
          got[i] = true;
        }
      }
    }
    bool all = true;
    for (std::size_t i = 0; i < cmds_.size(); ++i) all = all && got[i];
    return all;
  }

 private:
  hal::can::Node node_;
  double dt_;
  std::vector<std::uint8_t> cmds_;
  hal::can::Decoder dec_;
  hal::can::NodeBusConfig cfg_;
  MemPort port_;
  std::unique_ptr<hal::can::NodeBus> bus_;
};

}  // namespace sim::can
