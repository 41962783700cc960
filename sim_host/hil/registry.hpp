// Scenario registry of the `hil` runner. Each system registers its scenarios from
// sim_host/scenarios/<sys>/register.cpp; analysis commands (`hil analyze <sys> ...`) too.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sim::hil {

struct RunOptions {
  std::string out_dir = "out";
  std::string bus = "inproc";     ///< inproc | vcan:IFACE | vm | auto
  std::string mode = "lockstep";  ///< lockstep | realtime
  std::string scalar = "double";  ///< double | float | fixed
  std::string fault;              ///< plant-side fault injection spec, empty = none
  double duration_s = -1.0;       ///< < 0: the scenario's own duration
  bool plots = true;              ///< write PNG plots (needs /usr/bin/python3 + matplotlib)
  std::vector<std::string> extra; ///< scenario-specific --key=value options
  /// Options only a CAN transport uses (--tick-timeout-ms, --image, --pil-restart, --node-kill,
  /// --node-restart, --plant-kill), checked and passed on to can_hil as they are.
  std::vector<std::string> can_options;
};

/// Headline figures a scenario reports (printed, and written to DIR/summary.json).
struct RunResult {
  bool ok = false;                 ///< the scenario's own pass criterion
  std::string headline;            ///< e.g. "contour error (last 10 s) max 1.2 mm"
  std::map<std::string, double> metrics;
  std::map<std::string, std::string> info;  ///< text facts for summary.json (e.g. vm_accel, vm_reason)
};

using RunFn = std::function<RunResult(const RunOptions&)>;
/// The scenario's configuration from the options, without running it: "" when it is valid,
/// else the one line that says why not (a bad --key=value).
using CheckFn = std::function<std::string(const RunOptions&)>;
using AnalyzeFn = std::function<int(const std::vector<std::string>& args)>;

struct Scenario {
  std::string name;
  std::string system;
  std::string description;
  RunFn run;
  std::string length;     ///< simulated time of its runs, e.g. "30 s" or "2 x 30 s" (hil list)
  bool over_can = false;  ///< it also runs over SocketCAN (a can_hil scenario)
  CheckFn check;          ///< hil run / demo refuse bad scenario options with it (exit 2) before running
};

class Registry {
 public:
  void add(Scenario s) { scenarios_.push_back(std::move(s)); }
  void add_analysis(const std::string& system, AnalyzeFn fn) { analyses_[system] = std::move(fn); }
  const std::vector<Scenario>& scenarios() const { return scenarios_; }
  const Scenario* find(const std::string& name) const {
    for (const auto& s : scenarios_) {
      if (s.name == name) return &s;
    }
    return nullptr;
  }
  const AnalyzeFn* analysis(const std::string& system) const {
    auto it = analyses_.find(system);
    return it == analyses_.end() ? nullptr : &it->second;
  }

 private:
  std::vector<Scenario> scenarios_;
  std::map<std::string, AnalyzeFn> analyses_;
};

}  // namespace sim::hil
