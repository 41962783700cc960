// can_hil rtt: the raw SocketCAN round trip of one lockstep period's frames (src/rtt.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can/protocol.hpp"

namespace sim::can {

/// can_hil rtt --if IF --system robot|wing|uuv|fixture --periods N [--out FILE]
int rtt_main(const std::vector<std::string>& args);
/// Lockstep: the sender of a frame waits for the answer right after sending, so nothing is
/// gained when a frame's wake-up preempts it. Under SCHED_OTHER every sensor frame woke the
/// node, which preempted the plant (VM profile: 5.8 involuntary switches of the plant per UUV
/// period of 7 frames). SCHED_BATCH turns wake-up preemption off: the plant puts the whole
/// period on the bus, then the node reads it in one go. The plant and node of a lockstep run
/// and both processes of can_hil rtt call this; realtime runs keep SCHED_OTHER (their wake-up
/// latency is what they measure).
void lockstep_scheduling(bool realtime);
/// The node's period (its SYNC's cycle) [us].
std::uint32_t sync_period_us(hal::can::Node n);

}  // namespace sim::can
