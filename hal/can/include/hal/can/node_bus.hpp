// Firmware-node side of the CAN link, the one used by every transport (SocketCAN on the host,
// SLCAN over the UART of a board, the recorded frames of the target replay): the period tick
// from the plant's SYNC frame, the receive path through the codec into one slot per sensor
// message (value, status, age), the command values staged with the codec's range checks and
// sent once per period in the loop's write phase (hal::CommandLink), and the node's STATUS /
// TIMING frames. The HAL devices over the slots are in hal/can/devices.hpp. Static storage,
// no heap: host and target.
//
// Per period k: frames arrive in the order [sensor frames of k][SYNC k]; wait() returns k
// when SYNC k arrives. Freshness is tied to the SYNC period: a sensor slot is kOk in period k
// only if a frame with counter k mod 16 was accepted after SYNC k-1 and before SYNC k (the
// newest accepted frame of that window is the candidate). Otherwise it is kInvalid if a
// frame was rejected (the codec says why; counted) or if two different frames carried the
// candidate's counter (a frame replayed 16 periods later beside the current one: no way to
// tell which is current; counted as a conflict), kStale (age > 0) if only a frame of another
// period came (late; counted) or nothing, kNoData before the first frame, kFault while the
// interface is down. A SYNC counts by its 28-bit period: only a period after the last
// accepted one is a tick (a repeated or replayed SYNC is rejected, counted).
// Without an accepted SYNC for tick_timeout_us -- measured on the port's monotonic clock,
// whatever else arrives -- the node free-runs (period + 1, then every tick_timeout_us) like
// its own timer would; a free-run tick has no fresh slot (kFault: the bus delivers no
// period), which the loop treats as safe at once. Worst case from the last SYNC to the safe
// command: tick_timeout_us (+ the 1 ms poll granularity of the socket). After idle_exit_us
// without a SYNC, or on the end-of-run SYNC (Period = kEndOfRun), wait() returns false.
// Before the first period the plant pings (SYNC Period = kBootPing) until the node answers
// with its boot-up STATUS.
#pragma once

#include <cstdint>

#include "hal/can/codec.hpp"
#include "hal/devices.hpp"
#include "hal/can/port.hpp"

namespace hal::can {

constexpr std::uint32_t kEndOfRun = 0x0FFFFFFFU;
/// SYNC with this period is the plant's boot-up ping: the node answers with a STATUS frame.
constexpr std::uint32_t kBootPing = 0x0FFFFFFEU;

struct NodeBusConfig {
  hal::can::Node node = hal::can::Node::kFixture;
  int tick_timeout_us = 1000000;   ///< free-run after this long without SYNC
  int idle_exit_us = 10000000;     ///< give up after this long without SYNC
  std::uint32_t status_every = 10; ///< STATUS every N periods (and on change)
  std::uint32_t timing_every = 100;
};

struct SensorSlot {
  hal::can::Decoded d{};  ///< the last fresh frame (what the devices read)
  std::uint32_t age = 0;
  hal::Status status = hal::Status::kNoData;
  hal::can::Error last_error = hal::can::Error::kOk;
  bool ever = false;
  // receive window since the last tick
  hal::can::Decoded rx{};      ///< newest accepted frame (the candidate)
  hal::can::Frame rx_frame{};  ///< its bytes, to tell a duplicate from a conflicting frame
  bool got_ok = false;         ///< a frame was accepted
  bool got_bad = false;        ///< a frame was rejected
  bool conflict = false;       ///< a different frame with the candidate's counter arrived
};

class NodeBus final : public hal::Tick, public hal::CommandLink {
 public:
  static constexpr int kSlots = 16;   ///< sensor messages 0x01..0x0F
  static constexpr int kCmdSlots = 8; ///< command messages 0x10..0x17

  NodeBus(Port& port, const NodeBusConfig& cfg);

  /// The ids this node receives (plant -> node groups): id & kRxMask == kRxId(node).
  static constexpr std::uint32_t rx_id(hal::can::Node n) { return static_cast<std::uint32_t>(n) << 5U; }
  static constexpr std::uint32_t kRxMask = 0x7E0U;

  bool wait(std::uint32_t& period) override;

  const SensorSlot& sensor(std::uint8_t msg) const { return slots_[msg & 0x0F]; }
  /// Stage raw value `raw` of signal `sig` of command message `msg`; it is sent at flush().
  hal::Status stage(std::uint8_t msg, int sig, std::int32_t raw);
  /// Send the staged command frames of this period (counter = period mod 16).
  hal::Status flush(std::uint32_t period);
  /// hal::CommandLink: the loop's write phase sends the period's command frames.
  hal::Status transmit(std::uint32_t period) override { return flush(period); }
  void send_status(bool safe, std::uint8_t reason, std::uint8_t sensor, std::uint8_t actuator, std::uint32_t period,
                   std::uint32_t safe_periods, bool force);
  /// True in the periods whose TIMING frame is due (every timing_every periods).
  bool timing_due(std::uint32_t period) const { return (period % cfg_.timing_every) == 0U; }
  void send_timing(std::uint32_t max_us, std::uint32_t mean_us, std::uint32_t p99_us, std::uint32_t overruns,
                   std::uint32_t period);

  bool link_down() const { return down_; }
  const hal::can::ErrorCounts& rx_counts() const { return dec_.counts(); }
  std::uint32_t free_run_ticks() const { return free_run_; }
  std::uint32_t frames_sent() const { return sent_; }
  std::uint32_t send_failures() const { return send_fail_; }
  std::uint32_t command_rejects() const { return cmd_reject_; }
  std::uint32_t error_frames() const { return error_frames_; }
  std::uint32_t sync_rejects() const { return sync_rejects_; }  ///< bad, repeated or replayed SYNCs
  std::uint32_t late_frames() const { return late_; }          ///< accepted frames of another period
  std::uint32_t conflicts() const { return conflicts_; }       ///< two different frames with one counter

 private:
  void on_frame(const hal::can::Frame& f);
  /// Close the period: synced = SYNC k arrived (false: a free-run tick).
  void tick_slots(bool synced, std::uint32_t k);
  hal::Status send(const hal::can::Frame& f);

  Port& port_;
  NodeBusConfig cfg_;
  hal::can::Decoder dec_;
  /// Where every received frame is decoded: one buffer for the node's life instead of a zeroed
  /// local per frame (a 40-byte memset each). Only what the decode of the current frame wrote
  /// is read (its signals' values and counter, on the paths where check_frame reached them).
  hal::can::Decoded scratch_{};
  SensorSlot slots_[kSlots];
  /// The payload of each command message of this node (index msg - kMsgCommand0) as it is
  /// staged: stage() checks a value and inserts it into its field, flush() inserts the
  /// counter, sends the words and zeroes them. A field not staged in a period stays 0, a
  /// valid value of every command signal (node_bus.cpp), so the frame is the one encode()
  /// makes of the staged values with 0 for the rest.
  hal::can::Words cmd_words_[kCmdSlots];
  /// A command signal as stage() checks and inserts it, resolved from the protocol table once
  /// in the constructor: the accepted raw range as its low end and span (one unsigned compare;
  /// the N/A value of every command signal lies below its range, node_bus.cpp), the field.
  struct CmdField {
    std::int32_t min_raw = 0;
    std::uint32_t span = 0;  ///< max_raw - min_raw
    std::uint8_t start = 0;
    std::uint8_t length = 0;
  };
  static constexpr int kCmdFields = 16;  ///< signals of one node's command messages (node_bus.cpp)
  CmdField cmd_field_[kCmdFields];
  std::uint8_t cmd_msg_[kCmdSlots] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  ///< by slot: msg, 0xFF none
  std::uint8_t cmd_n_sig_[kCmdSlots] = {};       ///< by slot: signals of the message
  std::uint8_t cmd_field_base_[kCmdSlots] = {};  ///< by slot: index of its signal 0 in cmd_field_
  hal::can::Frame cmd_frame_[kCmdSlots];        ///< by slot: the id and DLC set once, the payload by flush()
  std::uint8_t cmd_ctr_start_[kCmdSlots] = {};  ///< by slot: first bit of the 4-bit counter
  std::uint32_t period_ = 0;
  bool started_ = false;
  bool down_ = false;
  std::uint32_t free_run_ = 0;
  std::uint32_t sent_ = 0;
  std::uint32_t send_fail_ = 0;
  std::uint32_t cmd_reject_ = 0;
  std::uint8_t status_ctr_ = 0;
  std::uint8_t timing_ctr_ = 0;
  bool last_safe_ = true;
  std::uint8_t last_reason_ = 0xFF;
  std::uint32_t error_frames_ = 0;
  std::uint32_t sync_rejects_ = 0;
  std::uint32_t late_ = 0;
  std::uint32_t conflicts_ = 0;
  std::uint32_t last_sync_k_ = 0;
  bool clock_set_ = false;
  std::uint64_t last_sync_us_ = 0;  ///< port clock at the last accepted SYNC (or the first wait)
  std::uint64_t next_free_us_ = 0;  ///< when the next free-run tick is due
  std::uint8_t cmd_slot_[kCmdSlots] = {};  ///< the slots of this node's command messages, in table order
  int n_cmd_ = 0;
  std::uint8_t sens_msgs_[kSlots] = {};  ///< slot indices of this node's sensor messages
  int n_sens_ = 0;
};

}  // namespace hal::can
