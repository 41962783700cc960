// Plant side of a CAN run: owns physical time. Per period k it puts the sensor frames of k
// (through the fault injector) and SYNC k on the bus, then waits for the node's command
// frames of k (counter k mod 16), collecting STATUS / TIMING frames on the way.
//  lockstep : wait as long as needed (reply_timeout_us, then the period counts as missed);
//  realtime : periods paced by an absolute 1 kHz (1/dt) clock; a reply later than the next
//             period start is a missed deadline.
// A missing command is held for `hold_periods` periods, then the actuator's own watchdog
// zeroes it (the drive side of a real CAN actuator).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "hal/can/codec.hpp"
#include "hal/linux/socketcan.hpp"
#include "sim/can/canlog.hpp"
#include "sim/can/fault.hpp"

namespace sim::can {

struct PlantBusConfig {
  hal::can::Node node = hal::can::Node::kFixture;
  std::string ifname = "vcan0";
  bool realtime = false;
  double dt = 1e-3;
  int reply_timeout_us = 2000000;  ///< lockstep: give up waiting for a period's commands
  int boot_timeout_us = 20000000;  ///< wait for the node's boot-up STATUS
  int down_period_us = 20000;      ///< wall time per period while the link is down (node free-runs)
  std::uint32_t hold_periods = 3;
  /// lockstep, while the node is lost (set_node_lost): wait this long for a period's commands
  /// until a frame of the node arrives (a restarted node's boot-up STATUS, a late answer);
  /// from then on every period waits the full reply_timeout_us again until the node answers
  /// or a whole period passes without any frame of it. A dead node costs 10 ms per period; a
  /// restarted one rejoins at its first answered SYNC however slow its first periods are.
  int lost_reply_timeout_us = 10000;
  std::vector<std::uint8_t> command_msgs;  ///< command message numbers expected every period
};

/// What the plant saw of the node per period (for the fault-matrix checks and the trace).
struct NodeView {
  bool have_status = false;
  bool safe = true;
  std::uint8_t reason = 0;
  std::uint32_t status_period = 0;
  std::uint32_t loop_max_us = 0, loop_mean_us = 0, loop_p99_us = 0, overruns = 0;
};

class PlantBus {
 public:
  PlantBus(hal::can::Port& port, const PlantBusConfig& cfg, FaultInjector& faults, CanLog& log);

  /// Wait for the node's boot-up STATUS frame. false on timeout.
  bool wait_boot();
  /// One exchange. cmd[i] receives the decoded frame of command_msgs[i]; returns true when all
  /// arrived (otherwise `got[i]` says which). `while_node_runs`, when given, is called once the
  /// period's frames and SYNC are on the bus and before the wait for the commands: work of the
  /// plant that the commands do not depend on (the previous period's CSV row) then runs while
  /// the node computes instead of on the lockstep's critical path. Never throws.
  bool exchange(std::uint32_t k, const std::vector<hal::can::Frame>& sensor, hal::can::Decoded* cmd, bool* got,
                const std::function<void()>* while_node_runs = nullptr);
  /// End-of-run SYNC so the node exits.
  void finish(std::uint32_t k);
  /// The plant's drive watchdog declared the node lost (true) or answering again (false).
  void set_node_lost(bool lost) {
    if (lost != node_lost_) node_heard_ = false;
    node_lost_ = lost;
  }

  const NodeView& node() const { return view_; }
  /// CLOCK_MONOTONIC [ns] of period 0 (set by wait_boot; realtime periods start at t0 + k dt).
  std::uint64_t t0_ns() const { return t0_ns_; }
  std::uint64_t frames_tx() const { return tx_; }
  std::uint64_t frames_rx() const { return rx_; }
  std::uint64_t bits_tx_rx() const { return bits_; }
  std::uint32_t missed() const { return missed_; }        ///< periods whose commands did not arrive in time
  std::uint32_t late() const { return late_; }            ///< command frames of an earlier period
  const hal::can::ErrorCounts& rx_counts() const { return dec_.counts(); }
  /// Command frames received whose values the codec rejected (must stay 0: never NaN/out of range).
  std::uint32_t bad_commands() const { return bad_cmd_; }
  std::uint32_t status_frames() const { return status_frames_; }
  /// STATUS / TIMING frames the codec rejected (wrong DLC, out-of-range or N/A value, stale
  /// counter): counted, never read into node(). A skipped counter only means frames were
  /// lost (the plant drains the bus unread while the link is down), so those are read.
  std::uint32_t rejected_status() const { return bad_status_; }

 private:
  void log(const hal::can::Frame& f, std::uint64_t wall_ns);
  bool send(const hal::can::Frame& f);
  /// Send `frames` in order through Port::send_many (over SocketCAN one sendmmsg for a period's
  /// sensor frames and SYNC); a frame the port does not take is lost and not logged, as with
  /// send(), and the next ones are still sent.
  void send_all(const std::vector<hal::can::Frame>& frames);
  void note_sent(const hal::can::Frame& f, std::uint64_t wall_ns);  ///< count and log a sent frame
  /// before_sync: read before SYNC k went out, so a command frame is late (never k's).
  void on_rx(const hal::can::Frame& f, std::uint32_t k, hal::can::Decoded* cmd, bool* got, std::uint64_t ts,
             bool before_sync = false);
  std::uint64_t now_ns() const;

  hal::can::Port& port_;
  PlantBusConfig cfg_;
  FaultInjector& faults_;
  CanLog& log_;
  hal::can::Decoder dec_;
  NodeView view_;
  std::vector<hal::can::Frame> out_;
  std::vector<std::pair<hal::can::Frame, std::uint64_t>> queued_;  ///< read before SYNC k (frame, rx time)
  std::uint64_t t0_ns_ = 0;
  std::uint64_t sim_us_ = 0;  ///< log time of the next frame in lockstep
  std::uint32_t k_ = 0;
  std::uint64_t tx_ = 0, rx_ = 0, bits_ = 0;
  std::uint32_t missed_ = 0, late_ = 0, bad_cmd_ = 0, status_frames_ = 0, bad_status_ = 0;
  bool link_is_down_ = false;
  bool node_lost_ = false;
  bool node_heard_ = false;  ///< a frame of the lost node arrived: wait for it in full
};

/// The plant's drive watchdog over the node, one call per period: a missing command is held
/// for hold_periods periods; the (hold_periods + 1)-th period in a row without the node's
/// commands is a loss (an event), the actuators are zero from it until the node answers
/// again. The run's verdict: a node still lost at the end fails it; a node that came back
/// leaves it to the scenario, the gap counted (missing_periods, zero_periods, events).
struct NodeWatch {
  std::uint32_t hold_periods = 3;
  bool lost = false;
  std::uint32_t missing_run = 0, lost_events = 0, missing_periods = 0, zero_periods = 0;
  double lost_first = -1, last_answer_before_loss = -1, rejoined = -1, last_answer = -1, lost_last = -1;
  /// Period k exchanged, all its commands arrived (got_all) or not. Returns true while the
  /// applied command may be the held one (or the fresh one), false when it must be zero.
  bool period(double k, bool got_all) {
    if (got_all) {
      if (lost) {
        lost = false;
        if (rejoined < 0) rejoined = k;
      }
      last_answer = k;
      missing_run = 0U;
      return true;
    }
    ++missing_run;
    ++missing_periods;
    if (missing_run == hold_periods + 1U && !lost) {
      lost = true;
      ++lost_events;
      lost_last = k;
      if (lost_first < 0) {
        lost_first = k;
        last_answer_before_loss = last_answer;
      }
    }
    const bool hold = missing_run <= hold_periods;
    if (!hold) ++zero_periods;
    return hold;
  }
};

}  // namespace sim::can
