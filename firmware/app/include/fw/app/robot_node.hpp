// Robot arm node (thesis ch. 2 on the WAM): two encoders and two motor DACs through the HAL,
// one of the two adaptive controllers. Per period (fw::app::ControlLoop drives it):
//   read encoders (counts) -> q [rad] -> filtered backward difference q̇ estimate
//   -> controller step -> torque limits -> motor DACs [mN·m]
// The velocity is never measured: as on the WAM (no tachometers) it is
//   q̇ ≈ LPF((q_k − q_{k−1}) / dt),  LPF = 2nd-order, damping 0.9 (vfc.cpp), corner wn.
// Satisfies the Node concept of fw/app/loop.hpp.
#pragma once

#include <cstdint>

#include "fw/app/robot_config.hpp"
#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"
#include "fw/control/robot/status.hpp"
#include "fw/core/butterworth.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/lsb.hpp"
#include "fw/core/saturation.hpp"
#include "hal/devices.hpp"
#include "hal/robot_msgs.hpp"
#include "hal/status.hpp"
#include "hal/units.hpp"

namespace fw::app {

/// The node's configuration; the defaults are the firmware's (fw/app/robot_config.hpp). The
/// node's one control period is dt_s: the node sets the controllers' Params::dt (vfc.dt,
/// nf.dt) to S(dt_s) and configures the velocity filters for it; config() returns the
/// configuration with those set.
template <typename S>
struct RobotNodeConfig {
  RobotMode mode = RobotMode::kVelocityField;
  typename robot::AdaptiveVelocityField<S>::Params vfc{};    ///< dt: set from dt_s by the node
  typename robot::AdaptiveNavigation<S>::Params nf{};        ///< dt: set from dt_s by the node
  double dt_s = robot_config::kDt;                           ///< control period [s]
  double velocity_wn_rad_s = robot_config::kVelocityWnRadS;  ///< velocity filter corner
  double velocity_zeta = robot_config::kVelocityZeta;        ///< velocity filter damping
  S tau_max[2] = {S(robot_config::kTauMaxNm[0]), S(robot_config::kTauMaxNm[1])};  ///< torque limits [N·m]
};

template <typename S>
class RobotNode {
 public:
  struct Measurement {
    std::int32_t counts[2] = {0, 0};
  };
  using Command = hal::RobotActuatorMsg;
  using Config = RobotNodeConfig<S>;
  using Vfc = robot::AdaptiveVelocityField<S>;
  using Nf = robot::AdaptiveNavigation<S>;

  /// What the last step saw and computed (read-only, for the trace).
  struct Internals {
    Vec2<S> q = Vec2<S>::Zero();
    Vec2<S> qd = Vec2<S>::Zero();        ///< velocity estimate
    Vec2<S> tau_cmd = Vec2<S>::Zero();   ///< controller torque before limits
    Vec2<S> tau_out = Vec2<S>::Zero();   ///< after limits
    Vec2<S> eta = Vec2<S>::Zero();
    Vec2<S> x = Vec2<S>::Zero();
    robot::Theta<S> theta_hat = robot::Theta<S>::Zero();
    S phi = S(0);
    S contour = S(0);
    robot::Status status = robot::Status::kOk;
    bool limited = false;
  };

  RobotNode(hal::Encoder& enc1, hal::Encoder& enc2, hal::MotorDac& dac1, hal::MotorDac& dac2,
            const Config& cfg = Config{})
      : enc_{&enc1, &enc2}, dac_{&dac1, &dac2}, cfg_(with_period(cfg)), vfc_(cfg_.vfc), nf_(cfg_.nf) {
    for (auto& f : vel_) f.configure(cfg_.velocity_wn_rad_s, cfg_.velocity_zeta, cfg_.dt_s);
  }

  /// cfg with the controllers' period Params::dt set from the node's period dt_s.
  static Config with_period(Config cfg) {
    cfg.vfc.dt = S(cfg.dt_s);
    cfg.nf.dt = S(cfg.dt_s);
    return cfg;
  }

  hal::Status read(Measurement& m) {
    hal::Status worst = hal::Status::kOk;
    for (int i = 0; i < 2; ++i) {
      const hal::Sample<std::int32_t> s = enc_[i]->read();
      if (s.ok()) m.counts[i] = s.value;
      if (static_cast<int>(s.status) > static_cast<int>(worst)) worst = s.status;
    }
    return worst;
  }

  bool step(const Measurement& m, Command& cmd) {
    const Vec2<S> q = to_rad(m);
    if (!filters_ready_) restart_filters(q);
    Vec2<S> qd;
    qd(0) = vel_[0].step(q(0));
    qd(1) = vel_[1].step(q(1));
    in_.q = q;
    in_.qd = qd;
    Vec2<S> tau = Vec2<S>::Zero();
    if (cfg_.mode == RobotMode::kVelocityField) {
      typename Vfc::Input in;
      in.q = q;
      in.qd = qd;
      const typename Vfc::Output o = vfc_.step(in);
      in_.status = o.status;
      in_.eta = o.eta;
      in_.x = o.x;
      in_.theta_hat = o.theta_hat;
      in_.contour = o.contour;
      tau = o.tau;
    } else {
      typename Nf::Input in;
      in.q = q;
      in.qd = qd;
      const typename Nf::Output o = nf_.step(in);
      in_.status = o.status;
      in_.eta = o.eta;
      in_.x = o.x;
      in_.theta_hat = o.theta_hat;
      in_.phi = o.phi;
      tau = o.tau;
    }
    in_.tau_cmd = tau;
    if (in_.status != StepStatus::kOk) {
      in_.tau_out.setZero();
      return false;
    }
    Vec2<S> lim;
    lim << cfg_.tau_max[0], cfg_.tau_max[1];
    in_.limited = saturate(tau, lim);
    in_.tau_out = tau;
    for (int i = 0; i < 2; ++i) cmd.torque_mNm[i] = to_mNm(tau(i));
    return true;
  }

  Command safe_command() const { return Command{}; }

  hal::Status write(const Command& cmd) {
    hal::Status worst = hal::Status::kOk;
    for (int i = 0; i < 2; ++i) {
      const hal::Status s = dac_[i]->write(cmd.torque_mNm[i]);
      if (static_cast<int>(s) > static_cast<int>(worst)) worst = s;
    }
    return worst;
  }

  /// After a safe period: restart the velocity filters from the new position (a jump in q
  /// across the gap must not become a velocity spike); the estimates are kept.
  void on_recover(const Measurement& m) { restart_filters(to_rad(m)); }

  const Internals& internals() const { return in_; }
  /// Why the last step() was refused (kOk: it was not); read by ControlLoop into LoopReport.
  StepStatus step_status() const { return in_.status; }
  const Vfc& vfc() const { return vfc_; }
  const Nf& nf() const { return nf_; }
  const Config& config() const { return cfg_; }

  static Vec2<S> to_rad(const Measurement& m) {
    // fw::from_lsb: S(count) * S(rad per count) for float/double; exact in fixed point.
    constexpr double per_count = 2.0 * 3.14159265358979323846 / static_cast<double>(hal::units::kEncoderCountsPerRev);
    Vec2<S> q;
    q(0) = fw::from_lsb<S>(m.counts[0], per_count);
    q(1) = fw::from_lsb<S>(m.counts[1], per_count);
    return q;
  }

  static std::int32_t to_mNm(S tau) {
    return fw::to_lsb<S>(tau, hal::units::kTorquePerLsb);  // round(tau / 1e-3 N·m)
  }

 private:
  void restart_filters(const Vec2<S>& q) {
    vel_[0].reset(q(0));
    vel_[1].reset(q(1));
    filters_ready_ = true;
  }

  hal::Encoder* enc_[2];
  hal::MotorDac* dac_[2];
  Config cfg_;
  Vfc vfc_;
  Nf nf_;
  BackwardDifferenceFilter<S> vel_[2];
  bool filters_ready_ = false;
  Internals in_{};
};

}  // namespace fw::app
