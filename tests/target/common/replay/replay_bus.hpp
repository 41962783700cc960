// The CAN side of the target replay: a period's recorded sensor frames are decoded by the
// project's codec (hal::can::Decoder: id, DLC, range, N/A and rolling-counter checks) into
// per-message slots, the node reads them through HAL devices with the semantics of
// hal/linux/can_devices.hpp (status from the slot, refined by a transmitted status field or a
// validity flag), and its commands are staged per signal and encoded into command frames
// (hal::can::encode) with the period's counter. Static storage only; target and host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can/codec.hpp"
#include "hal/devices.hpp"

namespace replay {

constexpr int kWordsPerFrame = 4;  ///< id, dlc | flags << 8, data[0..3] LE, data[4..7] LE

inline void frame_to_words(const hal::can::Frame& f, std::int32_t* w) {
  w[0] = static_cast<std::int32_t>(f.id);
  w[1] = static_cast<std::int32_t>(f.dlc | (f.flags << 8U));
  for (int h = 0; h < 2; ++h) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8U) | f.data[4 * h + i];
    w[2 + h] = static_cast<std::int32_t>(v);
  }
}

inline hal::can::Frame words_to_frame(const std::int32_t* w) {
  hal::can::Frame f;
  f.id = static_cast<std::uint32_t>(w[0]);
  f.dlc = static_cast<std::uint8_t>(static_cast<std::uint32_t>(w[1]) & 0xFFU);
  f.flags = static_cast<std::uint8_t>((static_cast<std::uint32_t>(w[1]) >> 8U) & 0xFFU);
  for (int h = 0; h < 2; ++h) {
    const auto v = static_cast<std::uint32_t>(w[2 + h]);
    for (int i = 0; i < 4; ++i) f.data[4 * h + i] = static_cast<std::uint8_t>((v >> (8U * static_cast<unsigned>(i))) & 0xFFU);
  }
  return f;
}

struct Slot {
  hal::can::Decoded d{};
  hal::Status status = hal::Status::kNoData;
  std::uint32_t age = 0;
  bool ever = false;
};

/// kSens sensor messages (msg numbers kMsgSensor0 + i), kCmd command messages.
template <int kSens, int kCmd>
class ReplayBus {
 public:
  explicit ReplayBus(hal::can::Node node)
      : node_(node), dec_(node, static_cast<std::uint8_t>(hal::can::kRxSensor | hal::can::kRxSync)) {
    for (int i = 0; i < kCmd; ++i)
      cmd_def_[i] = hal::can::find_message(hal::can::make_id(node, static_cast<std::uint8_t>(hal::can::kMsgCommand0 + i)));
  }

  /// Codec receive path of one period: decode every frame, update the slots.
  void receive(const std::int32_t* words, int n_frames) {
    bool got[static_cast<std::size_t>(kSens)] = {};
    for (int j = 0; j < n_frames; ++j) {
      const hal::can::Frame f = words_to_frame(words + j * kWordsPerFrame);
      hal::can::Decoded d;
      const hal::can::Result r = dec_.decode(f, d);
      if (r.msg == nullptr) continue;
      const int m = static_cast<int>(hal::can::msg_of(f.id)) - static_cast<int>(hal::can::kMsgSensor0);
      if (m < 0 || m >= kSens) continue;
      if (r.ok()) {
        slots_[m].d = d;
        got[m] = true;
      } else {
        slots_[m].status = hal::Status::kInvalid;
      }
    }
    for (int m = 0; m < kSens; ++m) {
      Slot& s = slots_[m];
      if (got[m]) {
        s.status = hal::Status::kOk;
        s.age = 0;
        s.ever = true;
      } else {
        if (s.status != hal::Status::kInvalid) s.status = s.ever ? hal::Status::kStale : hal::Status::kNoData;
        ++s.age;
      }
    }
  }
  const Slot& sensor(int i) const { return slots_[i]; }

  hal::Status stage(int cmd, int sig, std::int32_t raw) {
    raw_[cmd][sig] = raw;
    return hal::Status::kOk;
  }
  /// Codec transmit path: encode every command message with the period's counter.
  /// Returns the number of frames that failed to encode (out of range / N/A).
  int transmit(std::uint32_t period, hal::can::Frame* out) {
    int bad = 0;
    for (int i = 0; i < kCmd; ++i) {
      const hal::can::Result r =
          hal::can::encode(*cmd_def_[i], raw_[i], static_cast<std::uint8_t>(period % hal::can::kCounterModulo), out[i]);
      if (!r.ok()) ++bad;
    }
    return bad;
  }
  /// Command signal values decoded back from a transmitted frame (for the comparison).
  static void command_values(const hal::can::Frame& f, std::int32_t* raw_out, int n) {
    const hal::can::MessageDef* m = hal::can::find_message(f.id);
    int j = 0;
    for (int i = 0; m != nullptr && i < m->n_signals && j < n; ++i) {
      if (i == m->counter) continue;
      raw_out[j++] = hal::can::get_raw(f, m->signals[i]);
    }
  }

 private:
  hal::can::Node node_;
  hal::can::Decoder dec_;
  Slot slots_[static_cast<std::size_t>(kSens)];
  const hal::can::MessageDef* cmd_def_[static_cast<std::size_t>(kCmd)] = {};
  std::int32_t raw_[static_cast<std::size_t>(kCmd)][hal::can::kMaxSignals] = {};
};

inline hal::Status slot_status(const Slot& s, int status_sig, int valid_sig) {
  if (s.status != hal::Status::kOk) return s.status;
  if (status_sig >= 0) return static_cast<hal::Status>(s.d.raw[status_sig]);
  if (valid_sig >= 0 && s.d.raw[valid_sig] == 0) return hal::Status::kInvalid;
  return hal::Status::kOk;
}

/// Sensor frames of one period from raw signal values (the plant side, host recorder).
inline int encode_sensor(hal::can::Node node, int msg_index, const std::int32_t* raw, std::uint32_t period,
                         std::int32_t* words) {
  const hal::can::MessageDef* m =
      hal::can::find_message(hal::can::make_id(node, static_cast<std::uint8_t>(hal::can::kMsgSensor0 + msg_index)));
  hal::can::Frame f;
  const hal::can::Result r = hal::can::encode(*m, raw, static_cast<std::uint8_t>(period % hal::can::kCounterModulo), f);
  frame_to_words(f, words);
  return r.ok() ? 0 : 1;
}

}  // namespace replay

namespace replay {

/// HAL devices on a ReplayBus (semantics of hal::linux_can::Can* devices).
template <class Bus>
class BusEncoder final : public hal::Encoder {
 public:
  BusEncoder(Bus& b, int slot, int sig, int status_sig) : b_(b), slot_(slot), sig_(sig), st_(status_sig) {}
  hal::Sample<std::int32_t> read() override {
    const Slot& s = b_.sensor(slot_);
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[sig_];
    r.status = slot_status(s, st_, -1);
    r.age = s.age;
    return r;
  }

 private:
  Bus& b_;
  int slot_, sig_, st_;
};

template <class Bus>
class BusDac final : public hal::MotorDac {
 public:
  BusDac(Bus& b, int cmd, int sig) : b_(b), cmd_(cmd), sig_(sig) {}
  hal::Status write(std::int32_t v) override { return b_.stage(cmd_, sig_, v); }

 private:
  Bus& b_;
  int cmd_, sig_;
};

template <class Bus>
class BusPitch final : public hal::PitchSensor {
 public:
  BusPitch(Bus& b, int slot, int sig, int valid_sig) : b_(b), slot_(slot), sig_(sig), valid_(valid_sig) {}
  hal::Sample<std::int32_t> read() override {
    const Slot& s = b_.sensor(slot_);
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[sig_];
    r.status = slot_status(s, -1, valid_);
    r.age = s.age;
    return r;
  }

 private:
  Bus& b_;
  int slot_, sig_, valid_;
};

template <class Bus>
class BusFlap final : public hal::FlapActuator {
 public:
  BusFlap(Bus& b, int slot, int angle_sig, int rate_sig, int valid_sig, int cmd, int cmd_sig)
      : b_(b), slot_(slot), a_(angle_sig), r_(rate_sig), v_(valid_sig), cmd_(cmd), csig_(cmd_sig) {}
  hal::Status command(std::int32_t angle_urad) override { return b_.stage(cmd_, csig_, angle_urad); }
  hal::Sample<hal::FlapState> read() override {
    const Slot& s = b_.sensor(slot_);
    hal::Sample<hal::FlapState> r;
    r.value.angle_urad = s.d.raw[a_];
    r.value.rate_10urad_s = s.d.raw[r_];
    r.status = slot_status(s, -1, v_);
    r.age = s.age;
    return r;
  }

 private:
  Bus& b_;
  int slot_, a_, r_, v_, cmd_, csig_;
};

}  // namespace replay
