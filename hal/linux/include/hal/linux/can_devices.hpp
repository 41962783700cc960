// HAL device implementations over the CAN link (hal/linux/node_bus.hpp). Each device names
// the message and signal(s) it reads or writes in the protocol table; statuses follow the
// slot (ok / stale with age / invalid / no data / fault), refined by the sender's own
// per-device status or validity bit when the message carries one.
#pragma once

#include <cstdint>

#include "hal/devices.hpp"
#include "hal/linux/node_bus.hpp"

namespace hal::linux_can {

/// Status of a slot refined by an optional transmitted hal::Status field or validity flag.
inline hal::Status device_status(const SensorSlot& s, int status_sig, int valid_sig) {
  if (s.status != hal::Status::kOk) return s.status;
  if (status_sig >= 0) return static_cast<hal::Status>(s.d.raw[status_sig]);
  if (valid_sig >= 0 && s.d.raw[valid_sig] == 0) return hal::Status::kInvalid;
  return hal::Status::kOk;
}

class CanEncoder final : public hal::Encoder {
 public:
  CanEncoder(NodeBus& b, std::uint8_t msg, int sig, int status_sig = -1, int valid_sig = -1)
      : b_(b), msg_(msg), sig_(sig), st_(status_sig), valid_(valid_sig) {}
  hal::Sample<std::int32_t> read() override {
    const SensorSlot& s = b_.sensor(msg_);
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[sig_];
    r.status = device_status(s, st_, valid_);
    r.age = s.age;
    return r;
  }

 private:
  NodeBus& b_;
  std::uint8_t msg_;
  int sig_, st_, valid_;
};

class CanMotorDac final : public hal::MotorDac {
 public:
  CanMotorDac(NodeBus& b, std::uint8_t msg, int sig) : b_(b), msg_(msg), sig_(sig) {}
  hal::Status write(std::int32_t v) override { return b_.stage(msg_, sig_, v); }

 private:
  NodeBus& b_;
  std::uint8_t msg_;
  int sig_;
};

class CanPitchSensor final : public hal::PitchSensor {
 public:
  CanPitchSensor(NodeBus& b, std::uint8_t msg, int sig, int valid_sig) : b_(b), msg_(msg), sig_(sig), valid_(valid_sig) {}
  hal::Sample<std::int32_t> read() override {
    const SensorSlot& s = b_.sensor(msg_);
    hal::Sample<std::int32_t> r;
    r.value = s.d.raw[sig_];
    r.status = device_status(s, -1, valid_);
    r.age = s.age;
    return r;
  }

 private:
  NodeBus& b_;
  std::uint8_t msg_;
  int sig_, valid_;
};

/// Flap servo: command into (cmd_msg, cmd_sig), angle/rate from (msg, angle_sig, rate_sig).
class CanFlapActuator final : public hal::FlapActuator {
 public:
  CanFlapActuator(NodeBus& b, std::uint8_t msg, int angle_sig, int rate_sig, int valid_sig, std::uint8_t cmd_msg, int cmd_sig)
      : b_(b), msg_(msg), a_(angle_sig), r_(rate_sig), v_(valid_sig), cmsg_(cmd_msg), csig_(cmd_sig) {}
  hal::Status command(std::int32_t angle_urad) override { return b_.stage(cmsg_, csig_, angle_urad); }
  hal::Sample<hal::FlapState> read() override {
    const SensorSlot& s = b_.sensor(msg_);
    hal::Sample<hal::FlapState> r;
    r.value.angle_urad = s.d.raw[a_];
    r.value.rate_10urad_s = s.d.raw[r_];
    r.status = device_status(s, -1, v_);
    r.age = s.age;
    return r;
  }

 private:
  NodeBus& b_;
  std::uint8_t msg_;
  int a_, r_, v_;
  std::uint8_t cmsg_;
  int csig_;
};

/// One value of a multi-frame measurement: (message, signal).
struct SigRef {
  std::uint8_t msg;
  int sig;
};

/// Navigation solution spread over several frames: ok only if every frame of the period
/// was accepted; the validity bits (valid_ref, all of `valid_mask` required) refine it.
class CanNavSensor final : public hal::NavSensor {
 public:
  CanNavSensor(NodeBus& b, const SigRef (&p)[3], const SigRef (&v)[3], const SigRef (&w)[3], const SigRef (&q)[4],
               SigRef valid, std::int32_t valid_mask)
      : b_(b), valid_(valid), mask_(valid_mask) {
    for (int i = 0; i < 3; ++i) {
      p_[i] = p[i];
      v_[i] = v[i];
      w_[i] = w[i];
    }
    for (int i = 0; i < 4; ++i) q_[i] = q[i];
  }
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> r;
    hal::Status worst = hal::Status::kOk;
    std::uint32_t age = 0;
    auto get = [&](const SigRef& s) {
      const SensorSlot& sl = b_.sensor(s.msg);
      if (static_cast<int>(sl.status) > static_cast<int>(worst)) worst = sl.status;
      if (sl.age > age) age = sl.age;
      return sl.d.raw[s.sig];
    };
    for (int i = 0; i < 3; ++i) {
      r.value.p[i] = get(p_[i]);
      r.value.v[i] = get(v_[i]);
      r.value.w[i] = get(w_[i]);
    }
    for (int i = 0; i < 4; ++i) r.value.q[i] = get(q_[i]);
    const std::int32_t valid = get(valid_);
    if (worst == hal::Status::kOk && (valid & mask_) != mask_) worst = hal::Status::kInvalid;
    r.status = worst;
    r.age = age;
    return r;
  }

 private:
  NodeBus& b_;
  SigRef p_[3], v_[3], w_[3], q_[4];
  SigRef valid_;
  std::int32_t mask_;
};

/// Thrust + 3 torques into command signals.
class CanThrusters final : public hal::Thrusters {
 public:
  CanThrusters(NodeBus& b, SigRef thrust, const SigRef (&torque)[3]) : b_(b), thrust_(thrust) {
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
  SigRef thrust_;
  SigRef torque_[3];
};

}  // namespace hal::linux_can
