// Wing node: pitch sensor -> FlutterController<S>::step -> flap servo command, run by
// fw::app::ControlLoop (Node concept in fw/app/loop.hpp). Safe command: flap neutral (0).
//  - read(): pitch (hal::PitchSensor, µrad) and the servo's measured flap angle/rate
//    (hal::FlapActuator::read); the worst status of the two (ok < stale < invalid < no data < fault).
//  - step(): range checks (|alpha| <= pitch_plausible (1 rad), |beta| <= flap_plausible (0.5 rad), |beta'| <= 50 rad/s: outside
//    is a refused step, kImplausible -> safe this period), controller step (its
//    fw::StepStatus, step_status()), travel limit, µrad rounding.
//  - on_recover(): FlutterController::recover(): the K-filters restart (their stored history
//    is stale after an outage), the update law restarts with an Euler step, the actuator
//    extension restarts from the measured flap angle; the parameter estimates are kept
//    (restarted from their initial values only if not finite).
//  - set_control_enabled(): the scenario's switch-on (the U = 15 run starts open loop; the
//    filters run anyway).
#pragma once

#include <cstdint>

#include "fw/app/in_place.hpp"
#include "fw/control/wing/flutter_controller.hpp"
#include "fw/core/lsb.hpp"
#include "fw/core/saturation.hpp"
#include "fw/core/step_status.hpp"
#include "hal/devices.hpp"
#include "hal/status.hpp"
#include "hal/units.hpp"

namespace fw::app {

template <typename S>
class WingNode {
 public:
  using Controller = fw::wing::FlutterController<S>;

  struct Measurement {
    hal::Sample<std::int32_t> pitch{};
    hal::Sample<hal::FlapState> flap{};
  };
  struct Command {
    std::int32_t flap_urad = 0;
  };

  /// p.ab.dt is the node's one control period (the controller's filters are discretised for
  /// it; fw/app/wing_config.hpp sets it to kDt).
  WingNode(hal::PitchSensor& pitch, hal::FlapActuator& flap, const typename Controller::Params& p)
      : pitch_(pitch), flap_(flap), ctl_(p) {}

  hal::Status read(Measurement& m) {
    m.pitch = pitch_.read();
    m.flap = flap_.read();
    // The worst of the two: a faulted servo must not hide behind a merely stale pitch.
    return static_cast<int>(m.flap.status) > static_cast<int>(m.pitch.status) ? m.flap.status : m.pitch.status;
  }

  bool step(const Measurement& m, Command& cmd) {
    // fw::from_lsb: S(n) * S(lsb) for float/double (the words are < 2^24, exact in
    // float); exact in fixed point, where S(n) alone would saturate.
    const S y = fw::from_lsb<S>(m.pitch.value, hal::units::kPitchPerLsb);
    const S beta = fw::from_lsb<S>(m.flap.value.angle_urad, hal::units::kFlapAnglePerLsb);
    const S beta_dot = fw::from_lsb<S>(m.flap.value.rate_10urad_s, hal::units::kFlapRatePerLsb);
    if (!(fw::abs(y) <= ctl_.pitch_plausible()) || !(fw::abs(beta) <= ctl_.flap_plausible()) || !(fw::abs(beta_dot) <= S(50))) {
      status_ = StepStatus::kImplausible;
      return false;
    }
    typename Controller::Input in;
    in.y = y;
    in.beta = beta;
    in.beta_dot = beta_dot;
    in.control_on = control_on_;
    // The step's Output is built in last_ itself: `last_ = ctl_.step(in)` would build it in a
    // temporary and copy it (fw/app/in_place.hpp).
    fw::app::construct_in_place(last_, [&] { return ctl_.step(in); });
    status_ = last_.status;
    if (status_ != StepStatus::kOk) return false;
    const S u = saturate(last_.flap_cmd, ctl_.travel());
    cmd.flap_urad = fw::to_lsb<S>(u, hal::units::kFlapAnglePerLsb);  // round(u / 1 µrad)
    return true;
  }

  Command safe_command() const { return Command{}; }

  hal::Status write(const Command& cmd) { return flap_.command(cmd.flap_urad); }

  void on_recover(const Measurement&) { ctl_.recover(); }

  void set_control_enabled(bool on) { control_on_ = on; }
  bool control_enabled() const { return control_on_; }
  const Controller& controller() const { return ctl_; }
  const typename Controller::Output& last_output() const { return last_; }
  /// Why the last step() was refused (kOk: it was not); read by ControlLoop into LoopReport.
  StepStatus step_status() const { return status_; }

 private:
  hal::PitchSensor& pitch_;
  hal::FlapActuator& flap_;
  Controller ctl_;
  bool control_on_ = true;
  typename Controller::Output last_{};
  StepStatus status_ = StepStatus::kOk;
};

}  // namespace fw::app
