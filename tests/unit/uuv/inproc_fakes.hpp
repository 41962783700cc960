// Test doubles of the UUV node's HAL devices for the unit tests: the navigation sensor reads
// the UuvSensorMsg set last, the thrusters keep the last command.
#pragma once

#include "hal/devices.hpp"
#include "hal/uuv_msgs.hpp"

namespace sim::uuv {

class InprocNav final : public hal::NavSensor {
 public:
  void set(const hal::UuvSensorMsg& m) {
    msg_ = m;
    fresh_ = true;
  }
  hal::Sample<hal::NavState> read() override {
    hal::Sample<hal::NavState> s;
    s.value = msg_.nav;
    if (!fresh_) {
      s.status = hal::Status::kStale;
      s.age = 1;
    } else if ((msg_.valid & hal::kUuvNavAll) != hal::kUuvNavAll) {
      s.status = hal::Status::kInvalid;
    } else {
      s.status = hal::Status::kOk;
    }
    fresh_ = false;
    return s;
  }

 private:
  hal::UuvSensorMsg msg_{};
  bool fresh_ = false;
};

class InprocThrusters final : public hal::Thrusters {
 public:
  hal::Status write(const hal::ThrustCommand& cmd) override {
    msg_.cmd = cmd;
    return hal::Status::kOk;
  }
  const hal::UuvActuatorMsg& msg() const { return msg_; }

 private:
  hal::UuvActuatorMsg msg_{};
};

}  // namespace sim::uuv
