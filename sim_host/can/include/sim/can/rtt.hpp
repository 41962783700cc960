// can_hil rtt: the raw SocketCAN round trip of one lockstep period's frames (src/rtt.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can/protocol.hpp"

namespace sim::can {

/// can_hil rtt --if IF --system robot|wing|uuv|fixture --periods N [--out FILE]
int rtt_main(const std::vector<std::string>& args);
/// The node's period (its SYNC's cycle) [us].
std::uint32_t sync_period_us(hal::can::Node n);

}  // namespace sim::can
