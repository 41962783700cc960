// DIR/timing.json of every run: the one writer for the in-process scenarios, the SocketCAN
// node process and the flash image under QEMU (PIL). Schema `lonkar-timing-2`:
//
//   { "schema": "lonkar-timing-2", "note": ..., <run values>,
//     "nodes": [ { "node", "clock", "mode", "unit" ("ns" | "instructions"), "period_ns",
//                  "step_budget_ns", "safe_periods", <info strings, e.g. "board">,
//                  "phases": { "read" | "step" | "write" | "total":
//                              { "count", "min", "max", "max_at_period", "mean", "stddev",
//                                "p99_upper", "budget", "overruns", "bucket", "histogram" } },
//                  "wall":   { "run_once": {same fields} }     (host wall time of a period
//                                                               when the loop's clock is null)
//                  "counters": { name: n, ... }, "rx": { codec error: n, ... } } ] }
//
// Every figure is in the node's "unit"; a field the source does not have (an image reports no
// histogram) is left out rather than written as 0. The file is whole or absent
// (sim::write_file_atomic).
//
//   sim::TimingReport rep;                                    // any number of nodes
//   rep.add_loop("robot_node", loop, "steady_clock");         // a fw::app::ControlLoop<...>
//   rep.save(out_dir + "/timing.json");
// or, for one loop:  sim::write_timing_json(out_dir + "/timing.json", "robot_node", loop);
//
// Wall-clock figures: reported, never gated on (CI gates on the target replay's instruction
// counts, toolchain/budgets/instructions.json). With the lockstep NullClock every phase figure
// is 0 and "clock" says so.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fw/app/loop.hpp"
#include "fw/timing/stats.hpp"
#include "sim/atomic_file.hpp"
#include "sim/json.hpp"

namespace sim {

/// The figures of one loop phase. NaN = not known to the source (left out of the file).
struct PhaseFigures {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  double count = kUnknown, min = kUnknown, max = kUnknown, max_at_period = kUnknown, mean = kUnknown,
         stddev = kUnknown, p99_upper = kUnknown, budget = kUnknown, overruns = kUnknown, bucket = kUnknown;
  std::vector<double> histogram;  ///< Stats::kBuckets buckets of `bucket`, then the overflow bucket

  static PhaseFigures of(const fw::timing::Stats& s) {
    PhaseFigures f;
    f.count = s.count();
    f.min = s.min();
    f.max = s.max();
    f.max_at_period = s.max_index();
    f.mean = s.mean();
    f.stddev = std::sqrt(s.variance());
    f.p99_upper = s.p99();
    f.budget = s.budget_ns();
    f.overruns = s.overruns();
    f.bucket = s.bucket_ns();
    for (int i = 0; i <= fw::timing::Stats::kBuckets; ++i) f.histogram.push_back(static_cast<double>(s.bucket(i)));
    return f;
  }
};

/// One node's timing: its loop phases plus what its transport adds.
struct NodeTiming {
  std::string node, clock, mode = "lockstep", unit = "ns";
  double period_ns = PhaseFigures::kUnknown, step_budget_ns = PhaseFigures::kUnknown,
         safe_periods = PhaseFigures::kUnknown;
  std::vector<std::pair<std::string, std::string>> info;  ///< text facts (e.g. "board")
  PhaseFigures phase[fw::app::kPhaseCount];
  bool has_wall = false;
  PhaseFigures wall;  ///< host wall time of one whole period (the CAN node process)
  std::vector<std::pair<std::string, double>> counters;
  std::vector<std::pair<std::string, double>> rx;

  /// The loop's own figures (config, safe periods, per-phase Stats) of a fw::app::ControlLoop.
  template <class Loop>
  static NodeTiming of_loop(const std::string& node, const Loop& loop, const std::string& clock,
                            const std::string& mode) {
    NodeTiming n;
    n.node = node;
    n.clock = clock;
    n.mode = mode;
    n.period_ns = loop.config().period_ns;
    n.step_budget_ns = loop.config().step_budget_ns;
    n.safe_periods = loop.safe_periods();
    for (int p = 0; p < fw::app::kPhaseCount; ++p) n.phase[p] = PhaseFigures::of(loop.stats(static_cast<fw::app::Phase>(p)));
    return n;
  }
};

inline const char* phase_name(int p) {
  static const char* kNames[fw::app::kPhaseCount] = {"read", "step", "write", "total"};
  return (p >= 0 && p < fw::app::kPhaseCount) ? kNames[p] : "?";
}

inline void phase_json(Json& j, const char* key, const PhaseFigures& f) {
  j.begin_object(key);
  const std::pair<const char*, double> fields[] = {
      {"count", f.count},     {"min", f.min},         {"max", f.max},       {"max_at_period", f.max_at_period},
      {"mean", f.mean},       {"stddev", f.stddev},   {"p99_upper", f.p99_upper}, {"budget", f.budget},
      {"overruns", f.overruns}, {"bucket", f.bucket}};
  for (const auto& [k, v] : fields)
    if (!std::isnan(v)) j.kv(k, v);
  if (!f.histogram.empty()) j.kv("histogram", f.histogram);
  j.end_object();
}

class TimingReport {
 public:
  /// Add one node's loop (any fw::app::ControlLoop<Node>); its figures are copied now.
  template <class Loop>
  void add_loop(const std::string& node, const Loop& loop, const std::string& clock = "steady_clock",
                const std::string& mode = "lockstep") {
    nodes_.push_back(NodeTiming::of_loop(node, loop, clock, mode));
  }
  void add_node(NodeTiming n) { nodes_.push_back(std::move(n)); }
  /// Extra figures of a run (e.g. the plant side's missed deadlines in realtime mode).
  void add_value(const std::string& key, double v) { values_.emplace_back(key, v); }

  std::string text() const {
    Json j;
    j.begin_object();
    j.kv("schema", "lonkar-timing-2");
    j.kv("note", "figures in each node's unit: reported, never gated (CI gates on target instruction counts)");
    for (const auto& kv : values_) j.kv(kv.first.c_str(), kv.second);
    j.begin_array("nodes");
    for (const auto& n : nodes_) {
      j.begin_object();
      j.kv("node", n.node).kv("clock", n.clock).kv("mode", n.mode).kv("unit", n.unit);
      for (const auto& [k, v] : n.info) j.kv(k.c_str(), v);
      if (!std::isnan(n.period_ns)) j.kv("period_ns", n.period_ns);
      if (!std::isnan(n.step_budget_ns)) j.kv("step_budget_ns", n.step_budget_ns);
      if (!std::isnan(n.safe_periods)) j.kv("safe_periods", n.safe_periods);
      j.begin_object("phases");
      for (int p = 0; p < fw::app::kPhaseCount; ++p) phase_json(j, phase_name(p), n.phase[p]);
      j.end_object();
      if (n.has_wall) {
        j.begin_object("wall");
        phase_json(j, "run_once", n.wall);
        j.end_object();
      }
      if (!n.counters.empty()) {
        j.begin_object("counters");
        for (const auto& [k, v] : n.counters) j.kv(k.c_str(), v);
        j.end_object();
      }
      if (!n.rx.empty()) {
        j.begin_object("rx");
        for (const auto& [k, v] : n.rx) j.kv(k.c_str(), v);
        j.end_object();
      }
      j.end_object();
    }
    j.end_array();
    j.end_object();
    return j.text() + "\n";
  }
  /// Whole or absent; throws when the file cannot be written.
  void save(const std::string& path) const {
    std::string err;
    if (!write_file_atomic(path, text(), &err)) throw std::runtime_error(err);
  }

 private:
  std::vector<NodeTiming> nodes_;
  std::vector<std::pair<std::string, double>> values_;
};

/// One node's loop -> path (the common case: `sim::write_timing_json(dir + "/timing.json", "uuv_node", loop)`).
template <class Loop>
void write_timing_json(const std::string& path, const std::string& node, const Loop& loop,
                       const std::string& clock = "steady_clock", const std::string& mode = "lockstep") {
  TimingReport r;
  r.add_loop(node, loop, clock, mode);
  r.save(path);
}

}  // namespace sim
