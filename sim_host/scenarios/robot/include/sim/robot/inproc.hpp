// In-process HAL backends of the robot node: the encoders read the current RobotSensorMsg,
// the DACs fill the RobotActuatorMsg (docs/architecture.md "Scenario structure", item 4).
#pragma once

#include "hal/devices.hpp"
#include "hal/robot_msgs.hpp"

namespace sim::robot {

class InprocBus {
 public:
  class Enc final : public hal::Encoder {
   public:
    Enc(InprocBus& b, int i) : b_(b), i_(i) {}
    hal::Sample<std::int32_t> read() override {
      hal::Sample<std::int32_t> s;
      s.value = b_.sensor_.encoder_counts[i_];
      s.status = b_.fresh_ ? b_.sensor_.encoder_status[i_] : hal::Status::kStale;
      s.age = b_.fresh_ ? 0U : 1U;
      return s;
    }

   private:
    InprocBus& b_;
    int i_;
  };
  class Dac final : public hal::MotorDac {
   public:
    Dac(InprocBus& b, int i) : b_(b), i_(i) {}
    hal::Status write(std::int32_t torque_mNm) override {
      b_.cmd_.torque_mNm[i_] = torque_mNm;
      return hal::Status::kOk;
    }

   private:
    InprocBus& b_;
    int i_;
  };

  void set(const hal::RobotSensorMsg& m) {
    sensor_ = m;
    fresh_ = true;
  }
  void drop() { fresh_ = false; }  ///< fault injection: no sensor frame this period
  const hal::RobotActuatorMsg& cmd() const { return cmd_; }

  Enc enc1{*this, 0}, enc2{*this, 1};
  Dac dac1{*this, 0}, dac2{*this, 1};

 private:
  hal::RobotSensorMsg sensor_{};
  hal::RobotActuatorMsg cmd_{};
  bool fresh_ = false;
};

}  // namespace sim::robot
