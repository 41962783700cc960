// The one control loop of every node (DESIGN.md, "The loop"):
//   wait for tick -> read every sensor -> check freshness/range -> step -> saturate ->
//   write every actuator -> account the time of each phase.
// Safety (ODrive/moteus style): the command defaults to the node's safe command and only a
// good period -- fresh valid data, a successful step, in budget, every actuator written --
// or a ride-through of one overwrites it. The rules (docs/architecture.md, "The loop:
// safe-state semantics"), N = max_bad_periods:
//  - hold: a period whose sensors are stale or invalid rides through on the command of the
//    last good period, only if every period since then rode through (any safe period ends
//    the hold) and for at most N - 1 periods (the hold expires); otherwise it is safe
//    (kSensorStale / kSensorInvalid). The N-th consecutive bad period is always safe;
//  - a device or bus fault (hal::Status::kFault) is safe at once: no ride-through;
//  - intermittent faults: a leaky counter rises by fault_up in each of the first N - 1 bad
//    periods of a run (the periods a gap may ride through) and falls by fault_down in each
//    period with valid data (floor 0, ceiling fault_trip). Reaching fault_trip trips the safe
//    state and latches it, in good periods too, until the counter is back at 0. Runs longer
//    than N - 1 are handled by the consecutive rule and add nothing beyond their first N - 1;
//  - a step that produces a non-finite or failed output -> safe this period (kStepFailed);
//    LoopReport::step_status says why, for a node that reports it (step_status());
//  - a read+step that exceeds the step budget -> safe command this period (kOverrun);
//  - a failed actuator write -> safe (kActuatorFault); the safe command is written after it,
//    so every actuator that still accepts commands gets it;
//  - on a bus the devices only stage values and the period's frames leave at the end of the
//    write phase (hal::CommandLink::transmit); a failed transmit is kActuatorFault of that
//    period. Frames already on the bus cannot be recalled, so nothing is re-sent: the next
//    period's frames carry the next decision;
//  - recovery: the first period with valid data after a safe state (and, after a trip, once
//    the counter is back at 0) calls node.on_recover() (filters restart from the new
//    measurement) and resumes normal output.
//
// Node concept (see firmware/app/include/fw/app/*_node.hpp):
//   using Measurement = ...; using Command = ...;
//   hal::Status read(Measurement&);              // all sensors; worst status
//   bool step(const Measurement&, Command&);     // controller step + saturation; false = bad
//   Command safe_command() const;
//   hal::Status write(const Command&);           // all actuators
//   void on_recover(const Measurement&);
//   optional: fw::StepStatus step_status() const;  // why the last step() returned false
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>

#include "fw/core/step_status.hpp"
#include "fw/timing/clock.hpp"
#include "fw/timing/stats.hpp"
#include "hal/devices.hpp"
#include "hal/status.hpp"

namespace fw::app {

enum class SafeReason : std::uint8_t {
  kNone = 0,
  kStartup = 1,        ///< no valid measurement yet
  kSensorStale = 2,    ///< sensor missing/stale for max_bad_periods
  kSensorInvalid = 3,  ///< sensor invalid (range/NaN/codec) for max_bad_periods
  kStepFailed = 4,     ///< controller returned a non-finite or failed output
  kOverrun = 5,        ///< read+step exceeded the step budget
  kActuatorFault = 6,  ///< an actuator write failed
};

inline const char* to_string(SafeReason r) {
  switch (r) {
    case SafeReason::kNone: return "none";
    case SafeReason::kStartup: return "startup";
    case SafeReason::kSensorStale: return "sensor_stale";
    case SafeReason::kSensorInvalid: return "sensor_invalid";
    case SafeReason::kStepFailed: return "step_failed";
    case SafeReason::kOverrun: return "overrun";
    case SafeReason::kActuatorFault: return "actuator_fault";
  }
  return "?";
}

struct LoopConfig {
  std::uint32_t max_bad_periods = 3;      ///< N of DESIGN.md
  std::uint32_t step_budget_ns = 500000;  ///< read+step budget within the 1 ms period
  /// Enforce the budget (overrun -> safe command). Lockstep simulation sets this false: the
  /// plant waits for the node, so wall time is measured and reported but cannot be missed,
  /// and the trace stays deterministic. Real time and the target always enforce.
  bool enforce_budget = true;
  std::uint32_t period_ns = 1000000;      ///< loop period (1 kHz)
  /// Intermittent-fault counter (leaky bucket): + fault_up per bad period that could ride
  /// through, - fault_down per period with valid data, trip (latched) at fault_trip. Bad two
  /// periods in three trips after 11 periods; fewer than one bad period in three (a gap of
  /// N - 1 followed by 2(N - 1) good ones) never trips.
  std::uint32_t fault_up = 2;
  std::uint32_t fault_down = 1;
  std::uint32_t fault_trip = 12;
};

enum Phase : int { kPhaseRead = 0, kPhaseStep = 1, kPhaseWrite = 2, kPhaseTotal = 3, kPhaseCount = 4 };

struct LoopReport {
  std::uint32_t period = 0;
  bool safe = true;
  SafeReason reason = SafeReason::kStartup;
  hal::Status sensor = hal::Status::kNoData;
  hal::Status actuator = hal::Status::kOk;
  bool held = false;            ///< rode through on the command of the last good period
  std::uint32_t hold_age = 0;   ///< periods since that good period (held periods only)
  std::uint32_t fault_level = 0;  ///< intermittent-fault counter after this period
  bool latched = false;         ///< safe because the counter tripped (until it is back at 0)
  /// kStepFailed: why the node's step was refused (the node's step_status(); kNonFinite for
  /// a node without one). kOk in every other period.
  StepStatus step_status = StepStatus::kOk;
};

namespace detail {
template <class Node, class = void>
struct HasStepStatus : std::false_type {};
template <class Node>
struct HasStepStatus<Node, std::void_t<decltype(std::declval<const Node&>().step_status())>> : std::true_type {};
}  // namespace detail

template <class Node>
class ControlLoop {
 public:
  using Measurement = typename Node::Measurement;
  using Command = typename Node::Command;

  /// `link`: the transport the actuator devices stage into (a NodeBus), or null when the
  /// devices act directly (in-process plants, devices with their own drivers).
  ControlLoop(Node& node, timing::Clock& clock, const LoopConfig& cfg = LoopConfig{}, hal::CommandLink* link = nullptr)
      : node_(node),
        clock_(clock),
        link_(link),
        cfg_(cfg),
        stats_{timing::Stats(cfg.step_budget_ns), timing::Stats(cfg.step_budget_ns),
               timing::Stats(cfg.period_ns / 4U), timing::Stats(cfg.period_ns)},
        hold_(node.safe_command()),
        budget_ticks_(budget_in_ticks(clock, cfg.step_budget_ns)),
        scale_(clock.scale()) {}

  /// One period. Call after the tick for `period` has arrived.
  LoopReport run_once(std::uint32_t period) {
    LoopReport rep;
    rep.period = period;
    Command cmd = node_.safe_command();  // the safe output first; a good period overwrites it

    const std::uint32_t t0 = clock_.now();
    rep.sensor = node_.read(meas_);
    const std::uint32_t t1 = clock_.now();

    SafeReason reason = SafeReason::kNone;
    bool stepped = false;  // this period's command comes from a step on valid data
    if (rep.sensor == hal::Status::kOk) {
      bad_run_ = 0;
      level_ = level_ > cfg_.fault_down ? level_ - cfg_.fault_down : 0U;
      if (latched_ && level_ == 0U) latched_ = false;
      if (latched_) {
        reason = latch_reason_;  // tripped: stay safe until the counter has drained
      } else {
        if (safe_ && ever_valid_) node_.on_recover(meas_);
        ever_valid_ = true;
        Command out = cmd;
        if (node_.step(meas_, out)) {
          cmd = out;
          stepped = true;
        } else {
          reason = SafeReason::kStepFailed;
          if constexpr (detail::HasStepStatus<Node>::value) {
            rep.step_status = node_.step_status();
          } else {
            rep.step_status = StepStatus::kNonFinite;
          }
        }
      }
    } else {
      const SafeReason sensor_reason =
          rep.sensor == hal::Status::kInvalid ? SafeReason::kSensorInvalid : SafeReason::kSensorStale;
      if (bad_run_ < 0xFFFFFFFFU) ++bad_run_;
      if (ever_valid_ && bad_run_ < cfg_.max_bad_periods) {
        level_ = level_ + cfg_.fault_up < cfg_.fault_trip ? level_ + cfg_.fault_up : cfg_.fault_trip;
        if (level_ >= cfg_.fault_trip && !latched_) {
          latched_ = true;
          latch_reason_ = sensor_reason;
        }
      }
      if (!ever_valid_) {
        reason = SafeReason::kStartup;
      } else if (latched_ || bad_run_ >= cfg_.max_bad_periods || rep.sensor == hal::Status::kFault ||
                 !hold_valid_ || hold_age_ + 1U >= cfg_.max_bad_periods) {
        reason = sensor_reason;
      } else {
        cmd = hold_;  // ride through a short gap on the command of the last good period
        ++hold_age_;
        rep.held = true;
        rep.hold_age = hold_age_;
      }
    }
    const std::uint32_t t2 = clock_.now();
    // to_ns(t2 - t0) > step_budget_ns, compared in ticks (budget_in_ticks()).
    if (cfg_.enforce_budget && reason == SafeReason::kNone && t2 - t0 > budget_ticks_) {
      reason = SafeReason::kOverrun;
    }
    if (reason != SafeReason::kNone) cmd = node_.safe_command();

    rep.actuator = node_.write(cmd);
    if (reason == SafeReason::kNone && rep.actuator != hal::Status::kOk) {
      reason = SafeReason::kActuatorFault;
      (void)node_.write(node_.safe_command());  // best effort: every actuator still listening goes safe
    }
    if (link_ != nullptr) {
      const hal::Status sent = link_->transmit(period);
      if (sent != hal::Status::kOk) {
        if (static_cast<int>(sent) > static_cast<int>(rep.actuator)) rep.actuator = sent;
        if (reason == SafeReason::kNone) reason = SafeReason::kActuatorFault;
      }
    }
    const std::uint32_t t3 = clock_.now();

    stats_[kPhaseRead].add(scale_.to_ns(t1 - t0));
    stats_[kPhaseStep].add(scale_.to_ns(t2 - t1));
    stats_[kPhaseWrite].add(scale_.to_ns(t3 - t2));
    stats_[kPhaseTotal].add(scale_.to_ns(t3 - t0));

    safe_ = reason != SafeReason::kNone;
    if (safe_) {
      ++safe_periods_;
      hold_valid_ = false;  // a safe period ends the hold
      rep.held = false;
      rep.hold_age = 0;
    } else if (stepped) {
      hold_ = cmd;  // a good period: its command is the one a short gap may hold
      hold_valid_ = true;
      hold_age_ = 0;
    }
    rep.safe = safe_;
    rep.reason = reason;
    rep.fault_level = level_;
    rep.latched = latched_;
    last_ = rep;
    return rep;
  }

  /// Run until the tick source ends.
  template <class TickT>
  void run(TickT& tick) {
    std::uint32_t period = 0;
    while (tick.wait(period)) run_once(period);
  }

  const timing::Stats& stats(Phase p) const { return stats_[p]; }

  /// The largest tick count d with clock.to_ns(d) <= budget_ns. to_ns is non-decreasing in
  /// its argument and the clock's rate is a constant of the clock, so to_ns(d) > budget_ns
  /// exactly when d > budget_in_ticks(clock, budget_ns): the loop checks the budget on the
  /// tick difference, before the period's conversions to ns (which come after its last clock
  /// read). Binary search, once at construction.
  static std::uint32_t budget_in_ticks(const timing::Clock& clock, std::uint32_t budget_ns) {
    const timing::TickScale scale = clock.scale();  // the rate's divisions once, not per probe
    std::uint32_t lo = 0U, hi = 0xFFFFFFFFU;  // to_ns(0) == 0 <= budget_ns
    if (scale.to_ns(hi) <= budget_ns) return hi;
    while (hi - lo > 1U) {  // to_ns(lo) <= budget_ns < to_ns(hi)
      const std::uint32_t mid = lo + (hi - lo) / 2U;
      if (scale.to_ns(mid) <= budget_ns) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  }
  const LoopReport& last() const { return last_; }
  std::uint32_t safe_periods() const { return safe_periods_; }
  const LoopConfig& config() const { return cfg_; }
  /// The command of the last good period (what a short gap rides on while hold_valid()).
  const Command& last_good_command() const { return hold_; }
  bool hold_valid() const { return hold_valid_; }
  /// Intermittent-fault counter and whether it has tripped (latched safe state).
  std::uint32_t fault_level() const { return level_; }
  bool latched() const { return latched_; }

 private:
  Node& node_;
  timing::Clock& clock_;
  hal::CommandLink* link_;
  LoopConfig cfg_;
  timing::Stats stats_[kPhaseCount];
  Measurement meas_{};
  Command hold_;
  LoopReport last_{};
  std::uint32_t bad_run_ = 0;     ///< consecutive periods without valid data
  std::uint32_t hold_age_ = 0;    ///< ride-through periods since the last good period
  std::uint32_t level_ = 0;       ///< intermittent-fault counter
  SafeReason latch_reason_ = SafeReason::kNone;
  bool hold_valid_ = false;       ///< hold_ is the command of a good period not followed by a safe one
  bool latched_ = false;
  std::uint32_t safe_periods_ = 0;
  bool safe_ = true;
  bool ever_valid_ = false;
  std::uint32_t budget_ticks_;  ///< step_budget_ns in ticks of clock_ (budget_in_ticks())
  timing::TickScale scale_;     ///< clock_'s ticks to ns (its rate, read once)
};

}  // namespace fw::app
