// HAL device implementations over the CAN link (hal/can/node_bus.hpp), on every transport.
// Each device is bound to signals of the protocol table (hal::can::SignalRef, looked up by
// name); statuses follow the slot (ok / stale with age / invalid / no data / fault), refined
// by the sender's own per-device status or validity bit when the message carries one.
#pragma once

#include <cstdint>

#include "hal/can/node_bus.hpp"
#include "hal/can/protocol.hpp"
#include "hal/devices.hpp"

namespace hal::can {

/// Status of a slot refined by an optional transmitted hal::Status field or validity flag.
inline hal::Status device_status(const SensorSlot& s, int status_sig, int valid_sig) {
  if (s.status != hal::Status::kOk) return s.status;
  if (status_sig >= 0) return static_cast<hal::Status>(s.d.raw[status_sig]);
  if (valid_sig >= 0 && s.d.raw[valid_sig] == 0) return hal::Status::kInvalid;
  return hal::Status::kOk;
}

/// Encoder counts from `value`; `status` (same message, optional) carries the encoder's own
/// hal::Status, `valid` (optional) a validity flag.
class CanEncoder final : public hal::Encoder {
 public:
  CanEncoder(NodeBus& b, SignalRef value, SignalRef status, SignalRef valid = SignalRef{})
      : b_(b), v_(value), st_(status.sig), valid_(valid.sig) {}
  hal::Sample<std::int32_t> read() override {
    const SensorSlot& s = b_.sensor(v_.msg);
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[v_.sig];
    r.status = device_status(s, st_, valid_);
    r.age = s.age;
    return r;
  }

 private:
  NodeBus& b_;
  SignalRef v_;
  int st_, valid_;
};

class CanMotorDac final : public hal::MotorDac {
 public:
  CanMotorDac(NodeBus& b, SignalRef cmd) : b_(b), c_(cmd) {}
  hal::Status write(std::int32_t v) override { return b_.stage(c_.msg, c_.sig, v); }

 private:
  NodeBus& b_;
  SignalRef c_;
};

/// Pitch angle from `value`; `valid` (same message) is the sensor's validity flag. The slot
/// is the bus's for its whole life: resolved once here, read() only loads.
class CanPitchSensor final : public hal::PitchSensor {
 public:
  CanPitchSensor(NodeBus& b, SignalRef value, SignalRef valid) : s_(&b.sensor(value.msg)), v_(value.sig), valid_(valid.sig) {}
  hal::Sample<std::int32_t> read() override {
    const SensorSlot& s = *s_;
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[v_];
    r.status = device_status(s, -1, valid_);
    r.age = s.age;
    return r;
  }

 private:
  const SensorSlot* s_;
  int v_;
  int valid_;
};

/// Flap servo: command into `cmd`, angle/rate/validity read from one message (its slot
/// resolved once, as above).
class CanFlapActuator final : public hal::FlapActuator {
 public:
  CanFlapActuator(NodeBus& b, SignalRef angle, SignalRef rate, SignalRef valid, SignalRef cmd)
      : b_(b), s_(&b.sensor(angle.msg)), a_(angle.sig), r_(rate.sig), v_(valid.sig), c_(cmd) {}
  hal::Status command(std::int32_t angle_urad) override { return b_.stage(c_.msg, c_.sig, angle_urad); }
  hal::Sample<hal::FlapState> read() override {
    const SensorSlot& s = *s_;
    hal::Sample<hal::FlapState> r;
    r.value.angle_urad = s.d.raw[a_];
    r.value.rate_10urad_s = s.d.raw[r_];
    r.status = device_status(s, -1, v_);
    r.age = s.age;
    return r;
  }

 private:
  NodeBus& b_;
  const SensorSlot* s_;
  int a_, r_, v_;
  SignalRef c_;
};

/// Navigation solution spread over several frames: ok only if every frame of the period
/// was accepted; the validity bits (valid, all of `valid_mask` required) refine it. The
/// status and age are the worst over the distinct messages of the signals (listed once in
/// the constructor), then each value is read from its slot. The slots are the bus's for its
/// whole life, so the constructor resolves every signal to the address of its raw value and
/// every message to its slot once; read() only loads.
class CanNavSensor final : public hal::NavSensor {
 public:
  CanNavSensor(NodeBus& b, const SignalRef (&p)[3], const SignalRef (&v)[3], const SignalRef (&w)[3],
               const SignalRef (&q)[4], SignalRef valid, std::int32_t valid_mask)
      : valid_(raw_of(b, valid)), mask_(valid_mask) {
    for (int i = 0; i < 3; ++i) {
      p_[i] = raw_of(b, p[i]);
      v_[i] = raw_of(b, v[i]);
      w_[i] = raw_of(b, w[i]);
      add_msg(b, p[i].msg);
      add_msg(b, v[i].msg);
      add_msg(b, w[i].msg);
    }
    for (int i = 0; i < 4; ++i) {
      q_[i] = raw_of(b, q[i]);
      add_msg(b, q[i].msg);
    }
    add_msg(b, valid.msg);
  }
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> r;
    hal::Status worst = hal::Status::kOk;
    std::uint32_t age = 0;
    for (int i = 0; i < n_msgs_; ++i) {
      const SensorSlot& sl = *slots_[i];
      if (static_cast<int>(sl.status) > static_cast<int>(worst)) worst = sl.status;
      if (sl.age > age) age = sl.age;
    }
    for (int i = 0; i < 3; ++i) {
      r.value.p[i] = *p_[i];
      r.value.v[i] = *v_[i];
      r.value.w[i] = *w_[i];
    }
    for (int i = 0; i < 4; ++i) r.value.q[i] = *q_[i];
    const std::int32_t valid = *valid_;
    if (worst == hal::Status::kOk && (valid & mask_) != mask_) worst = hal::Status::kInvalid;
    r.status = worst;
    r.age = age;
    return r;
  }

 private:
  static constexpr int kMaxMsgs = 14;  ///< one per signal at most
  static const std::int32_t* raw_of(const NodeBus& b, const SignalRef& s) { return &b.sensor(s.msg).d.raw[s.sig]; }
  void add_msg(const NodeBus& b, std::uint8_t m) {
    const SensorSlot* sl = &b.sensor(m);
    for (int i = 0; i < n_msgs_; ++i)
      if (slots_[i] == sl) return;
    slots_[n_msgs_++] = sl;
  }
  const std::int32_t* p_[3];
  const std::int32_t* v_[3];
  const std::int32_t* w_[3];
  const std::int32_t* q_[4];
  const std::int32_t* valid_;
  std::int32_t mask_;
  const SensorSlot* slots_[kMaxMsgs] = {};
  int n_msgs_ = 0;
};

/// Thrust + 3 torques into command signals.
class CanThrusters final : public hal::Thrusters {
 public:
  CanThrusters(NodeBus& b, SignalRef thrust, const SignalRef (&torque)[3]) : b_(b), thrust_(thrust) {
    for (int i = 0; i < 3; ++i) torque_[i] = torque[i];
  }
  hal::Status write(const hal::ThrustCommand& c) override {
    hal::Status worst = b_.stage(thrust_.msg, thrust_.sig, c.thrust_dN);
    for (int i = 0; i < 3; ++i) {
      const hal::Status s = b_.stage(torque_[i].msg, torque_[i].sig, c.torque_cNm[i]);
      if (static_cast<int>(s) > static_cast<int>(worst)) worst = s;
    }
    return worst;
  }

 private:
  NodeBus& b_;
  SignalRef thrust_;
  SignalRef torque_[3];
};

}  // namespace hal::can
