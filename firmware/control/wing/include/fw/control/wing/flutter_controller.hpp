// The wing node's controller: adaptive output-feedback backstepping (3.13)-(3.43) on the
// pitch measurement, plus the flap actuator extension (3.44)-(3.48).
//   filters run every period (also with control off, as in the thesis's U = 15 run);
//   update laws and the flap command only while control_on.
// The v filters are driven by u_beta = U^2 beta_measured (the flap angle the wing actually
// sees), so the filter identity (3.17)-(3.18) holds with a servo in between and while the
// command is limited.
#pragma once

#include "fw/control/wing/adaptive_backstepping.hpp"
#include "fw/control/wing/flap_actuator.hpp"
#include "fw/core/core_instances.hpp"
#include "fw/core/saturation.hpp"
#include "fw/core/step_status.hpp"

namespace fw::wing {

struct FlutterParams {
  BacksteppingParams ab{};
  FlapActuatorParams act{};
  double travel = 0.26;  ///< flap command limit [rad] (= the plant's flap travel)
  /// The node's plausibility range of the measured flap angle [rad]: outside it the period is
  /// a failed step (safe command). Above the travel, so a healthy servo never trips it.
  double flap_plausible = 0.5;
  double pitch_plausible = 1.0;  ///< the same for the measured pitch [rad]
  /// Freeze the update laws in a period that follows a saturated flap command (anti-windup;
  /// not in the thesis, whose Lyapunov argument assumes the designed u_beta is applied).
  bool freeze_on_saturation = true;
};

template <typename S>
class FlutterController {
 public:
  using Backstepping = AdaptiveBackstepping<S>;
  using Actuator = FlapActuatorControl<S>;

  using Params = FlutterParams;

  struct State {
    typename Backstepping::State ab{};
    typename Actuator::State act{};
    bool was_on = false;
    bool saturated = false;
  };

  struct Input {
    S y = S(0);         ///< pitch [rad]
    S beta = S(0);      ///< measured flap angle [rad]
    S beta_dot = S(0);  ///< measured flap rate [rad/s]
    bool control_on = true;
  };

  struct Output {
    S flap_cmd = S(0);  ///< servo command [rad], within +-travel
    S beta_d = S(0);    ///< designed flap angle u_beta / U^2 (3.39)
    typename Backstepping::Output ab{};
    typename Actuator::Output act{};
    StepStatus status = StepStatus::kBadInput;  ///< kOk: flap_cmd is valid and the state advanced
  };

  FlutterController() { configure(Params{}); }
  explicit FlutterController(const Params& p) { configure(p); }

  void configure(Params p);

  void reset();

  /// After a safe period (WingNode::on_recover): the backstepping recovers (filters, and
  /// estimates if not finite), and the actuator extension restarts from the measured flap
  /// angle at the next step (as at a switch-on).
  void recover();

  /// One control period of Params::ab.dt (the actuator extension is discretised for the same
  /// period). A refused step (status != kOk) commits nothing: kBadPeriod if Params::ab.dt is
  /// not > 0 or not finite, kBadInput for a non-finite flap measurement; the backstepping
  /// commits only a finite step (its status is passed on), and if the actuator extension's
  /// output is not finite (kNonFinite) the backstepping, the actuator extension and the flags
  /// are restored.
  Output step(const Input& in);

  /// Plausibility limits of the node's measurements and the flap travel, in S (converted
  /// once in configure()).
  S travel() const { return travel_; }
  S flap_plausible() const { return flap_plausible_; }
  S pitch_plausible() const { return pitch_plausible_; }

  State state() const { return State{ab_.state(), act_.state(), was_on_, saturated_}; }
  void set_state(const State& s) {
    ab_.set_state(s.ab);
    act_.set_state(s.act);
    was_on_ = s.was_on;
    saturated_ = s.saturated;
  }
  const Params& params() const { return p_; }
  const Backstepping& backstepping() const { return ab_; }
  Backstepping& backstepping() { return ab_; }
  const Actuator& actuator() const { return act_; }

 private:
  Params p_{};
  Backstepping ab_{};
  Actuator act_{};
  S u2_ = S(0);
  ScaledGain<S> inv_u2_{};
  S travel_ = S(0), flap_plausible_ = S(0), pitch_plausible_ = S(0);
  bool was_on_ = false;
  bool saturated_ = false;
};

// FlutterController members, inline on the target and compiled once per scalar on the host
// (fw/core/core_instances.hpp).
template <typename S>
FW_CORE_INLINE void FlutterController<S>::configure(Params p) {
  p.act.U = p.ab.U;
  p.act.dt = p.ab.dt;
  p.act.travel = p.travel;
  p_ = p;
  ab_.configure(p.ab);
  if (ab_.period_ok()) act_.configure(p.act);  // else step() refuses every period (kBadPeriod)
  u2_ = S(p.ab.U * p.ab.U);
  inv_u2_ = ScaledGain<S>::make(1.0 / (p.ab.U * p.ab.U));
  travel_ = S(p.travel);
  flap_plausible_ = S(p.flap_plausible);
  pitch_plausible_ = S(p.pitch_plausible);
  was_on_ = false;
}

template <typename S>
FW_CORE_INLINE void FlutterController<S>::reset() {
  ab_.reset();
  act_.reset(S(0));
  was_on_ = false;
  saturated_ = false;
}

template <typename S>
FW_CORE_INLINE void FlutterController<S>::recover() {
  ab_.recover();
  was_on_ = false;
  saturated_ = false;
}

template <typename S>
FW_CORE_INLINE auto FlutterController<S>::step(const Input& in) -> Output {
  Output o;
  if (!ab_.period_ok()) {
    o.status = StepStatus::kBadPeriod;
    return o;
  }
  if (!fw::isfinite(in.beta) || !fw::isfinite(in.beta_dot)) return o;  // kBadInput
  const typename Actuator::State act_before = act_.state();  // the backstepping keeps its own
  const bool was_on_before = was_on_, saturated_before = saturated_;
  typename Backstepping::Input bi;
  bi.y = in.y;
  bi.u_beta = u2_ * in.beta;
  bi.adapt = in.control_on && !(p_.freeze_on_saturation && saturated_);
  o.ab = ab_.step(bi);
  if (o.ab.status != StepStatus::kOk) {
    o.status = o.ab.status;
    return o;
  }
  if (in.control_on) {
    if (!was_on_) act_.reset(in.beta);
    o.beta_d = inv_u2_.apply(o.ab.u_beta);
    o.act = act_.step(o.beta_d, in.beta, in.beta_dot, o.ab.e2);
    o.flap_cmd = saturate(o.act.u, travel_);
    saturated_ = !(fw::abs(o.act.u) < travel_) || !(fw::abs(o.beta_d) < travel_);
  } else {
    o.flap_cmd = S(0);
    saturated_ = false;
  }
  was_on_ = in.control_on;
  if (!fw::isfinite(o.act.u)) {
    ab_.undo_step();  // the backstepping's step was accepted: back to the state before it
    act_.set_state(act_before);
    was_on_ = was_on_before;
    saturated_ = saturated_before;
    o.status = StepStatus::kNonFinite;
    return o;
  }
  o.status = StepStatus::kOk;
  return o;
}

FW_CORE_EXTERN_INSTANCES(FlutterController, WingFixed);

}  // namespace fw::wing
