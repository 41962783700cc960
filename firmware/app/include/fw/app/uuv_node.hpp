// UUV node: navigation solution -> fw::uuv::RobustTracking<S>::step -> thruster + torques.
// Satisfies the Node concept of fw/app/loop.hpp and is run by fw::app::ControlLoop.
//  read():  NavSensor sample (integers, hal/units.hpp) stamped with the period index; the
//           node counts read() calls, so the reference time t = k dt stays on the loop's
//           period grid even when a period is skipped.
//  step():  integers -> S, p_d(t) and derivatives (4.47), controller step (saturated to the
//           actuator limits in Params), S -> integers (rounded). false on a refused input.
//  safe_command(): thrust and torques off.
#pragma once

#include <cstdint>

#include "fw/control/uuv/robust_tracking.hpp"
#include "fw/control/uuv/trajectory.hpp"
#include "hal/devices.hpp"
#include "hal/status.hpp"
#include "hal/units.hpp"

namespace fw::app {

template <typename S>
class UuvNode {
 public:
  using Controller = fw::uuv::RobustTracking<S>;
  using Params = typename Controller::Params;
  using Output = typename Controller::Output;

  struct Measurement {
    hal::NavState nav{};
    std::uint32_t period = 0;
  };
  using Command = hal::ThrustCommand;

  UuvNode(hal::NavSensor& nav, hal::Thrusters& thrusters, const Params& params, S dt,
          const fw::uuv::SoftStartSine<S>& traj = fw::uuv::SoftStartSine<S>{})
      : nav_(nav), thr_(thrusters), ctl_(params), dt_(dt), traj_(traj) {}

  hal::Status read(Measurement& m) {
    const hal::Sample<hal::NavState> s = nav_.read();
    m.nav = s.value;
    m.period = period_++;
    return s.status;
  }

  bool step(const Measurement& m, Command& cmd) {
    typename Controller::Input in;
    for (int i = 0; i < 3; ++i) {
      in.p(i) = S(m.nav.p[i]) * S(hal::units::kPositionPerLsb);
      in.v(i) = S(m.nav.v[i]) * S(hal::units::kVelocityPerLsb);
      in.w(i) = S(m.nav.w[i]) * S(hal::units::kAngularRatePerLsb);
    }
    in.q = Quat<S>::from(S(m.nav.q[0]) * S(hal::units::kQuatPerLsb), S(m.nav.q[1]) * S(hal::units::kQuatPerLsb),
                         S(m.nav.q[2]) * S(hal::units::kQuatPerLsb), S(m.nav.q[3]) * S(hal::units::kQuatPerLsb));
    in.ref = traj_.at(S(m.period) * dt_);
    out_ = ctl_.step(in, dt_);
    if (!out_.ok) return false;
    cmd.thrust_dN = to_lsb(out_.u1, S(1.0 / hal::units::kThrustPerLsb));
    for (int i = 0; i < 3; ++i) cmd.torque_cNm[i] = to_lsb(out_.u2(i), S(1.0 / hal::units::kBodyTorquePerLsb));
    return true;
  }

  Command safe_command() const { return Command{}; }
  hal::Status write(const Command& cmd) { return thr_.write(cmd); }
  void on_recover(const Measurement&) {}  // static law: nothing to restart

  const Controller& controller() const { return ctl_; }
  const Output& last_output() const { return out_; }
  S dt() const { return dt_; }

 private:
  /// x * lsb_per_unit rounded to the nearest integer; x is already within the actuator
  /// limits, the clamp only guards the integer range.
  static std::int32_t to_lsb(S x, S lsb_per_unit) {
    S n = x * lsb_per_unit;
    const S lim = S(2.0e9);
    if (n > lim) n = lim;
    if (n < -lim) n = -lim;
    return static_cast<std::int32_t>(n >= S(0) ? n + S(0.5) : n - S(0.5));
  }

  hal::NavSensor& nav_;
  hal::Thrusters& thr_;
  Controller ctl_;
  S dt_;
  fw::uuv::SoftStartSine<S> traj_;
  Output out_{};
  std::uint32_t period_ = 0;
};

}  // namespace fw::app
