// UUV node: navigation solution -> fw::uuv::RobustTracking<S>::step -> thruster + torques.
// Satisfies the Node concept of fw/app/loop.hpp and is run by fw::app::ControlLoop.
//  read():  NavSensor sample (integers, hal/units.hpp) stamped with the period index; the
//           node counts read() calls, so the reference time t = k dt stays on the loop's
//           period grid even when a period is skipped.
//  step():  integers -> S, p_d(t) and derivatives (4.47), controller step (saturated to the
//           actuator limits in Params), S -> integers (rounded). false on a refused step
//           (the controller's fw::StepStatus: last_output().status, step_status()).
//           In fixed point the integers go straight to the scaled law's internal units
//           (RobustTracking::ScaledInput: kSig p, kSig v, kQ q, each one rounded conversion of
//           its word) and p_d comes from fw::uuv::SoftStartSineFixed (Q11.20, phase reduced
//           in integer arithmetic): through the physical Input of the one Q18.13 scalar, p, v
//           and p_d lose 5 bits, and their rounding drove the torque onto its limit
//           (docs/fixed/uuv.md "Inputs per signal").
//  safe_command(): thrust and torques off.
#pragma once

#include <cstdint>
#include <type_traits>

#include "fw/app/in_place.hpp"
#include "fw/control/uuv/robust_tracking.hpp"
#include "fw/control/uuv/trajectory.hpp"
#include "fw/core/lsb.hpp"
#include "fw/core/step_status.hpp"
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

  /// period_s: the node's one control period [s]. The controller's Params::dt is set to
  /// S(period_s) (replacing whatever params.dt holds), and the reference time is t = k period_s, formed
  /// from the period in double (a fixed-point S(period_s) is quantised, e.g. 0.001 s in
  /// Q19.12 is 2.3 % short).
  UuvNode(hal::NavSensor& nav, hal::Thrusters& thrusters, const Params& params, double period_s,
          const fw::uuv::SoftStartSine<double>& traj = fw::uuv::SoftStartSine<double>{})
      : nav_(nav),
        thr_(thrusters),
        ctl_(with_period(params, period_s)),
        traj_{S(traj.amplitude), S(traj.omega), S(traj.soft), Vec3<S>(S(traj.axis(0)), S(traj.axis(1)), S(traj.axis(2)))},
        traj_fixed_(traj, period_s),
        time_of_period_(period_s) {}

  /// params with the controller's period Params::dt = S(period_s).
  static Params with_period(Params params, double period_s) {
    params.dt = S(period_s);
    return params;
  }

  hal::Status read(Measurement& m) {
    const hal::Sample<hal::NavState> s = nav_.read();
    m.nav = s.value;
    m.period = period_++;
    return s.status;
  }

  bool step(const Measurement& m, Command& cmd) {
    if constexpr (Controller::kScaledByDefault) {
      if (traj_fixed_.valid()) return step_scaled(m, cmd);
    }
    typename Controller::Input in;
    for (int i = 0; i < 3; ++i) {
      // fw::from_lsb: S(n) * S(lsb) for float/double; exact in fixed point.
      in.p(i) = fw::from_lsb<S>(m.nav.p[i], hal::units::kPositionPerLsb);
      in.v(i) = fw::from_lsb<S>(m.nav.v[i], hal::units::kVelocityPerLsb);
      in.w(i) = fw::from_lsb<S>(m.nav.w[i], hal::units::kAngularRatePerLsb);
    }
    in.q = Quat<S>::from(fw::from_lsb<S>(m.nav.q[0], hal::units::kQuatPerLsb),
                         fw::from_lsb<S>(m.nav.q[1], hal::units::kQuatPerLsb),
                         fw::from_lsb<S>(m.nav.q[2], hal::units::kQuatPerLsb),
                         fw::from_lsb<S>(m.nav.q[3], hal::units::kQuatPerLsb));
    in.ref = traj_.at(time_of_period_(static_cast<std::int32_t>(m.period)));  // S(k) * dt for float/double
    fw::app::construct_in_place(out_, [&] { return ctl_.step(in); });  // no temporary Output
    if (out_.status != StepStatus::kOk) return false;
    cmd.thrust_dN = fw::to_lsb<S>(out_.u1, hal::units::kThrustPerLsb);
    for (int i = 0; i < 3; ++i) cmd.torque_cNm[i] = fw::to_lsb<S>(out_.u2(i), hal::units::kBodyTorquePerLsb);
    return true;
  }

  /// Fixed point: the navigation words and p_d in the scaled law's units (header).
  bool step_scaled(const Measurement& m, Command& cmd) {
    const ScaledWords& c = traj_fixed_;
    typename Controller::ScaledInput in;
    for (int i = 0; i < 3; ++i) {
      in.p_h(i) = c.p(m.nav.p[i]);
      in.v_h(i) = c.v(m.nav.v[i]);
      in.w(i) = c.w(m.nav.w[i]);
    }
    in.q_h = Quat<S>::from(c.q(m.nav.q[0]), c.q(m.nav.q[1]), c.q(m.nav.q[2]), c.q(m.nav.q[3]));
    // p_d in Q11.20 -> kSig p_d in S: one rounding of the raw word (LSB 2^-20).
    const auto ref = c.traj.at(m.period);
    for (int i = 0; i < 3; ++i) {
      in.ref_h.pd(i) = c.ref(ref.pd(i).raw());
      in.ref_h.pd1(i) = c.ref(ref.pd1(i).raw());
      in.ref_h.pd2(i) = c.ref(ref.pd2(i).raw());
      in.ref_h.pd3(i) = c.ref(ref.pd3(i).raw());
    }
    fw::app::construct_in_place(out_, [&] { return ctl_.step(in); });  // no temporary Output
    if (out_.status != StepStatus::kOk) return false;
    cmd.thrust_dN = fw::to_lsb<S>(out_.u1, hal::units::kThrustPerLsb);
    for (int i = 0; i < 3; ++i) cmd.torque_cNm[i] = fw::to_lsb<S>(out_.u2(i), hal::units::kBodyTorquePerLsb);
    return true;
  }

  Command safe_command() const { return Command{}; }
  hal::Status write(const Command& cmd) { return thr_.write(cmd); }
  void on_recover(const Measurement&) {}  // static law: nothing to restart

  const Controller& controller() const { return ctl_; }
  const Output& last_output() const { return out_; }
  /// Why the last step() was refused (kOk: it was not); read by ControlLoop into LoopReport.
  StepStatus step_status() const { return out_.status; }
  S dt() const { return ctl_.params().dt; }

 private:
  hal::NavSensor& nav_;
  hal::Thrusters& thr_;
  Controller ctl_;
  static constexpr int kTrajFrac = 20;
  /// Fixed point: p_d in Q11.20 and the conversions of the words to the scaled law's units,
  /// their mantissas and shifts formed here (no double arithmetic in step()).
  struct ScaledWords {
    using Scale = typename Controller::Scale;
    ScaledWords(const fw::uuv::SoftStartSine<double>& s, double period_s) : traj(s, period_s) {}
    bool valid() const { return traj.valid(); }
    fw::uuv::SoftStartSineFixed<kTrajFrac> traj;
    fw::LsbScale<S> p{Scale::kSig * hal::units::kPositionPerLsb};
    fw::LsbScale<S> v{Scale::kSig * hal::units::kVelocityPerLsb};
    fw::LsbScale<S> w{hal::units::kAngularRatePerLsb};
    fw::LsbScale<S> q{Scale::kQ * hal::units::kQuatPerLsb};
    fw::LsbScale<S> ref{Scale::kSig / static_cast<double>(std::int64_t{1} << kTrajFrac)};
  };
  /// Stands in for ScaledWords where the controller takes the physical Input.
  struct NoScaledWords {
    NoScaledWords(const fw::uuv::SoftStartSine<double>&, double) {}
    bool valid() const { return false; }
  };
  using FixedWords = std::conditional_t<Controller::kScaledByDefault, ScaledWords, NoScaledWords>;
  fw::uuv::SoftStartSine<S> traj_;
  FixedWords traj_fixed_;  ///< fixed point: p_d and word conversions for step_scaled()
  fw::LsbScale<S> time_of_period_;  ///< k -> t = k period_s
  Output out_{};
  std::uint32_t period_ = 0;
};

}  // namespace fw::app
