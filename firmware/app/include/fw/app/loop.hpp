// The one control loop of every node (DESIGN.md, "The loop"):
//   wait for tick -> read every sensor -> check freshness/range -> step -> saturate ->
//   write every actuator -> account the time of each phase.
// Safety (ODrive/moteus style): the command defaults to the node's safe command and only a
// period that read valid data and stepped in time overwrites it.
//  - a sensor missing/invalid for `max_bad_periods` consecutive periods -> safe state
//    (kSensorStale / kSensorInvalid), the last good command is held before that;
//  - a step that produces a non-finite or failed output -> safe this period (kStepFailed);
//  - a read+step that exceeds the step budget -> safe command this period (kOverrun);
//  - recovery: the first period with valid data after a safe state calls node.on_recover()
//    (filters restart from the new measurement) and resumes normal output.
//
// Node concept (see firmware/app/include/fw/app/*_node.hpp):
//   using Measurement = ...; using Command = ...;
//   hal::Status read(Measurement&);              // all sensors; worst status
//   bool step(const Measurement&, Command&);     // controller step + saturation; false = bad
//   Command safe_command() const;
//   hal::Status write(const Command&);           // all actuators
//   void on_recover(const Measurement&);
#pragma once

#include <cstdint>

#include "fw/timing/clock.hpp"
#include "fw/timing/stats.hpp"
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
};

enum Phase : int { kPhaseRead = 0, kPhaseStep = 1, kPhaseWrite = 2, kPhaseTotal = 3, kPhaseCount = 4 };

struct LoopReport {
  std::uint32_t period = 0;
  bool safe = true;
  SafeReason reason = SafeReason::kStartup;
  hal::Status sensor = hal::Status::kNoData;
  hal::Status actuator = hal::Status::kOk;
};

template <class Node>
class ControlLoop {
 public:
  using Measurement = typename Node::Measurement;
  using Command = typename Node::Command;

  ControlLoop(Node& node, timing::Clock& clock, const LoopConfig& cfg = LoopConfig{})
      : node_(node),
        clock_(clock),
        cfg_(cfg),
        stats_{timing::Stats(cfg.step_budget_ns), timing::Stats(cfg.step_budget_ns),
               timing::Stats(cfg.period_ns / 4U), timing::Stats(cfg.period_ns)},
        last_cmd_(node.safe_command()) {}

  /// One period. Call after the tick for `period` has arrived.
  LoopReport run_once(std::uint32_t period) {
    LoopReport rep;
    rep.period = period;
    Command cmd = node_.safe_command();  // the safe output first; a good period overwrites it

    const std::uint32_t t0 = clock_.now();
    rep.sensor = node_.read(meas_);
    const std::uint32_t t1 = clock_.now();

    SafeReason reason = SafeReason::kNone;
    if (rep.sensor == hal::Status::kOk) {
      bad_ = 0;
      if (safe_ && ever_valid_) node_.on_recover(meas_);
      ever_valid_ = true;
      Command out = cmd;
      if (node_.step(meas_, out)) {
        cmd = out;
        last_cmd_ = out;
      } else {
        reason = SafeReason::kStepFailed;
      }
    } else {
      ++bad_;
      if (!ever_valid_) {
        reason = SafeReason::kStartup;
      } else if (bad_ >= cfg_.max_bad_periods) {
        reason = rep.sensor == hal::Status::kInvalid ? SafeReason::kSensorInvalid : SafeReason::kSensorStale;
      } else {
        cmd = last_cmd_;  // ride through a short gap on the last good command
      }
    }
    const std::uint32_t t2 = clock_.now();
    const std::uint32_t compute_ns = clock_.to_ns(t2 - t0);
    if (cfg_.enforce_budget && reason == SafeReason::kNone && compute_ns > cfg_.step_budget_ns) {
      reason = SafeReason::kOverrun;
      cmd = node_.safe_command();
    }
    if (reason != SafeReason::kNone) cmd = node_.safe_command();

    rep.actuator = node_.write(cmd);
    const std::uint32_t t3 = clock_.now();
    if (reason == SafeReason::kNone && rep.actuator != hal::Status::kOk) reason = SafeReason::kActuatorFault;

    stats_[kPhaseRead].add(clock_.to_ns(t1 - t0));
    stats_[kPhaseStep].add(clock_.to_ns(t2 - t1));
    stats_[kPhaseWrite].add(clock_.to_ns(t3 - t2));
    stats_[kPhaseTotal].add(clock_.to_ns(t3 - t0));

    safe_ = reason != SafeReason::kNone;
    if (safe_) ++safe_periods_;
    rep.safe = safe_;
    rep.reason = reason;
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
  const LoopReport& last() const { return last_; }
  std::uint32_t safe_periods() const { return safe_periods_; }
  const LoopConfig& config() const { return cfg_; }
  const Command& last_good_command() const { return last_cmd_; }

 private:
  Node& node_;
  timing::Clock& clock_;
  LoopConfig cfg_;
  timing::Stats stats_[kPhaseCount];
  Measurement meas_{};
  Command last_cmd_;
  LoopReport last_{};
  std::uint32_t bad_ = 0;
  std::uint32_t safe_periods_ = 0;
  bool safe_ = true;
  bool ever_valid_ = false;
};

}  // namespace fw::app
