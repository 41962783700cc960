// can_hil rtt: the raw SocketCAN round trip of one lockstep period's frames (src/rtt.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can/protocol.hpp"
#include "hal/linux/socketcan.hpp"

namespace sim::can {

/// can_hil rtt --if IF --system robot|wing|uuv|fixture --periods N [--wait auto|block|spin] [--out FILE]
int rtt_main(const std::vector<std::string>& args);

/// Which side of a run a process is. A spinning plant is pinned to the first CPU of the set it
/// starts with, the node to the second; both must start from the same set (a process started
/// by one that has pinned itself inherits its one CPU).
enum class Side { kPlant, kNode };

/// How a run's receive waits are made (`--wait`): the option (auto, block or spin), whether
/// the run is realtime, and how many CPUs the process may run on. Spinning (SocketCan's
/// Wait::kSpin) needs a CPU per side: with fewer than two, two spinning processes would each
/// wait out the other's time slice, so it is refused (block). Realtime runs block: their
/// wake-up latency is what they measure. auto spins whenever it may: lockstep runs are
/// judged by their results, not by how idle they leave the machine.
hal::linux_can::SocketCan::Wait choose_wait(const std::string& option, bool realtime, int cpus);

/// The scheduling of one side of a CAN run or of can_hil rtt; returns its receive wait.
/// Lockstep: the sender of a frame waits for the answer right after sending, so nothing is
/// gained when a frame's wake-up preempts it. Under SCHED_OTHER every sensor frame woke the
/// node, which preempted the plant (VM profile: 5.8 involuntary switches of the plant per UUV
/// period of 7 frames). SCHED_BATCH turns wake-up preemption off: the plant puts the whole
/// period on the bus, then the node reads it in one go. When the wait spins (choose_wait),
/// the process is also pinned: the plant to the first CPU it may run on, the node to the
/// second, so the two never share one. Realtime runs keep SCHED_OTHER and no pinning.
hal::linux_can::SocketCan::Wait lockstep_scheduling(bool realtime, const std::string& wait_option, Side side);

/// The node's period (its SYNC's cycle) [us].
std::uint32_t sync_period_us(hal::can::Node n);

}  // namespace sim::can
