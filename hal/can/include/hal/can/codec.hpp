// Codec of the protocol (hal/can/protocol.hpp): encode a message's raw signal values into a
// frame, and decode/check a received frame. Rejections say what was wrong and which signal:
//   unknown id (not in the receiver's set), wrong DLC, remote/extended/error frame,
//   stale counter (same as the last accepted: a repeat / duplicate / frozen sender),
//   skipped counter (a jump of more than max_counter_delta: frames were lost),
//   out-of-range value, not-available (NaN) value.
// Static storage only; compiled into the target images and the host nodes alike.
#pragma once

#include <cstdint>

#include "hal/can/protocol.hpp"

namespace hal::can {

enum class Error : std::uint8_t {
  kOk = 0,
  kUnknownId = 1,
  kWrongDlc = 2,
  kBadFrameType = 3,    ///< RTR, extended id or error frame where data was expected
  kStaleCounter = 4,
  kSkippedCounter = 5,
  kOutOfRange = 6,
  kNotAvailable = 7,    ///< the reserved N/A raw value (a NaN at the sender)
};
constexpr int kNumErrors = 8;

inline const char* to_string(Error e) {
  switch (e) {
    case Error::kOk: return "ok";
    case Error::kUnknownId: return "unknown_id";
    case Error::kWrongDlc: return "wrong_dlc";
    case Error::kBadFrameType: return "bad_frame_type";
    case Error::kStaleCounter: return "stale_counter";
    case Error::kSkippedCounter: return "skipped_counter";
    case Error::kOutOfRange: return "out_of_range";
    case Error::kNotAvailable: return "not_available";
  }
  return "?";
}

struct Result {
  Error error = Error::kOk;
  const MessageDef* msg = nullptr;  ///< the message (nullptr for unknown id)
  std::int8_t signal = -1;          ///< index of the offending signal in msg->signals, or -1
  bool ok() const { return error == Error::kOk; }
};

/// Decoded raw values of one frame, in the order of msg->signals.
struct Decoded {
  const MessageDef* msg = nullptr;
  std::int32_t raw[kMaxSignals] = {};
  std::uint8_t counter = 0;
};

/// Range and N/A check of one raw value against its signal definition.
inline Error check_value(const SignalDef& s, std::int32_t raw) {
  if (s.na && raw == na_raw(s)) return Error::kNotAvailable;
  if (raw < s.min_raw || raw > s.max_raw) return Error::kOutOfRange;
  return Error::kOk;
}

/// Build a frame from the raw values of every non-counter signal (in table order, the
/// counter slot is ignored) and the counter. Refuses (returns the error, frame untouched)
/// any value out of range or N/A: an invalid command never reaches the bus.
inline Result encode(const MessageDef& m, const std::int32_t* raw, std::uint8_t counter, Frame& out) {
  // One pass over the signals: each value is checked, then packed into the two payload
  // words (the same bytes as set_raw() of each signal into a zeroed frame, in table order);
  // the frame is written only when every value passed.
  Result r;
  r.msg = &m;
  Words w;
  for (int i = 0; i < m.n_signals; ++i) {
    const SignalDef& s = m.signals[i];
    std::int32_t v;
    if (i == m.counter) {
      v = static_cast<std::int32_t>(counter % kCounterModulo);
    } else {
      v = raw[i];
      const Error e = check_value(s, v);
      if (e != Error::kOk) {
        r.error = e;
        r.signal = static_cast<std::int8_t>(i);
        return r;
      }
    }
    put_field(w, s.start, s.length, v);  // every signal of the table is 1..32 bits (protocol.hpp)
  }
  Frame f;
  f.id = m.id;
  f.dlc = m.dlc;
  store_words(w, f.data);
  out = f;
  return r;
}

/// Stateless part of the decode: type, id in the receiver's set, DLC, values. Fills `d`.
/// `rx_node` restricts accepted ids to one node (the receiver's system); `rx_dir_mask`
/// selects which message groups that receiver accepts (kRxSensor | kRxSync for a firmware
/// node, kRxCommand | kRxStatus for a plant).
enum RxGroup : std::uint8_t { kRxSync = 1, kRxSensor = 2, kRxCommand = 4, kRxStatus = 8 };

inline std::uint8_t group_of(std::uint32_t id) {
  const std::uint8_t m = msg_of(id);
  if (m == kMsgSync) return kRxSync;
  if (m >= kMsgSensor0 && m < kMsgCommand0) return kRxSensor;
  if (m >= kMsgCommand0 && m < kMsgStatus) return kRxCommand;
  return kRxStatus;
}

inline Result check_frame(const Frame& f, Node rx_node, std::uint8_t rx_groups, Decoded& d) {
  Result r;
  if ((f.flags & (kFlagRtr | kFlagErr | kFlagExt)) != 0U) {
    r.error = Error::kBadFrameType;
    return r;
  }
  const MessageDef* m = find_message(f.id);
  if (m == nullptr || node_of(f.id) != static_cast<std::uint8_t>(rx_node) || (group_of(f.id) & rx_groups) == 0U) {
    r.error = Error::kUnknownId;
    return r;
  }
  r.msg = m;
  d.msg = m;
  if (f.dlc != m->dlc) {
    r.error = Error::kWrongDlc;
    return r;
  }
  const Words w = load_words(f.data);  // once per frame, every signal is extracted from it
  for (int i = 0; i < m->n_signals; ++i) {
    const SignalDef& s = m->signals[i];
    const std::int32_t v = get_field(w, s.start, s.length, s.is_signed);
    d.raw[i] = v;
    if (i == m->counter) {
      d.counter = static_cast<std::uint8_t>(v);
      continue;
    }
    const Error e = check_value(m->signals[i], v);
    if (e != Error::kOk && r.error == Error::kOk) {
      r.error = e;
      r.signal = static_cast<std::int8_t>(i);
    }
  }
  return r;
}

/// Rolling-counter supervision per message (E2E-style): a counter equal to the last accepted
/// one is stale; a jump larger than max_delta is a skip. Both reject the frame; a skip
/// re-synchronises (the next consecutive frame is accepted again).
class CounterTracker {
 public:
  explicit CounterTracker(std::uint8_t max_delta = 1U) : max_delta_(max_delta) {}

  Error accept(const MessageDef& m, std::uint8_t counter) {
    const int i = message_index(&m);
    if (i < 0 || i >= kNumMessages) return Error::kUnknownId;
    Slot& s = slots_[i];
    if (!s.seen) {
      s.seen = true;
      s.last = counter;
      return Error::kOk;
    }
    const std::uint8_t delta = static_cast<std::uint8_t>((counter + kCounterModulo - s.last) % kCounterModulo);
    s.last = counter;
    if (delta == 0U) return Error::kStaleCounter;
    if (delta > max_delta_) return Error::kSkippedCounter;
    return Error::kOk;
  }
  void reset() {
    for (auto& s : slots_) s = Slot{};
  }

 private:
  struct Slot {
    std::uint8_t last = 0;
    bool seen = false;
  };
  Slot slots_[kNumMessages];
  std::uint8_t max_delta_;
};

/// Rejection counters by error kind (reported in the node's timing.json).
struct ErrorCounts {
  std::uint32_t n[kNumErrors] = {};
  void add(Error e) { ++n[static_cast<int>(e)]; }
  std::uint32_t operator[](Error e) const { return n[static_cast<int>(e)]; }
  std::uint32_t rejected() const {
    std::uint32_t s = 0;
    for (int i = 1; i < kNumErrors; ++i) s += n[i];
    return s;
  }
};

/// Full receive path: check_frame, then the counter (only for frames that passed the
/// stateless checks). Counts every outcome.
class Decoder {
 public:
  Decoder(Node node, std::uint8_t groups, std::uint8_t max_counter_delta = 1U)
      : node_(node), groups_(groups), counters_(max_counter_delta) {}

  Result decode(const Frame& f, Decoded& d) {
    Result r = check_frame(f, node_, groups_, d);
    if (r.ok()) {
      const Error e = counters_.accept(*r.msg, d.counter);
      if (e != Error::kOk) {
        r.error = e;
        r.signal = static_cast<std::int8_t>(r.msg->counter);
      }
    }
    counts_.add(r.error);
    return r;
  }
  const ErrorCounts& counts() const { return counts_; }
  void reset() { counters_.reset(); }

 private:
  Node node_;
  std::uint8_t groups_;
  CounterTracker counters_;
  ErrorCounts counts_;
};

}  // namespace hal::can
