// In-process HAL backends of the wing node: they read the current WingSensorMsg and fill the
// WingActuatorMsg (docs/architecture.md, "Scenario structure", step 4).
#pragma once

#include "hal/devices.hpp"
#include "hal/wing_msgs.hpp"

namespace sim::wing {

class InprocWingBus {
 public:
  class Pitch final : public hal::PitchSensor {
   public:
    explicit Pitch(InprocWingBus& b) : b_(b) {}
    hal::Sample<std::int32_t> read() override {
      hal::Sample<std::int32_t> s;
      s.value = b_.sensor_.pitch_urad;
      s.status = b_.sensor_.pitch_valid ? hal::Status::kOk : hal::Status::kNoData;
      return s;
    }

   private:
    InprocWingBus& b_;
  };
  class Flap final : public hal::FlapActuator {
   public:
    explicit Flap(InprocWingBus& b) : b_(b) {}
    hal::Status command(std::int32_t angle_urad) override {
      b_.cmd_.flap_cmd_urad = angle_urad;
      return hal::Status::kOk;
    }
    hal::Sample<hal::FlapState> read() override {
      hal::Sample<hal::FlapState> s;
      s.value.angle_urad = b_.sensor_.flap_angle_urad;
      s.value.rate_10urad_s = b_.sensor_.flap_rate_10urad_s;
      s.status = b_.sensor_.flap_valid ? hal::Status::kOk : hal::Status::kNoData;
      return s;
    }

   private:
    InprocWingBus& b_;
  };

  void set(const hal::WingSensorMsg& m) { sensor_ = m; }
  const hal::WingActuatorMsg& cmd() const { return cmd_; }
  Pitch& pitch() { return pitch_; }
  Flap& flap() { return flap_; }

 private:
  hal::WingSensorMsg sensor_{};
  hal::WingActuatorMsg cmd_{};
  Pitch pitch_{*this};
  Flap flap_{*this};
};

}  // namespace sim::wing
