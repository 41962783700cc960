// DIR/timing.json of a `hil run`: per node, per loop phase, the statistics of
// fw::timing::Stats in ns (count, min, max, mean, stddev, p99 upper bound, histogram), the
// budget and the overruns, plus the loop's safe-period count. Host only.
//
//   sim::TimingReport rep;                       // one file, any number of nodes
//   rep.add_loop("robot_node", loop, "steady_clock");   // a fw::app::ControlLoop<...>
//   rep.save(out_dir + "/timing.json");
// or, for one node:  sim::write_timing_json(out_dir + "/timing.json", "robot_node", loop);
//
// Wall-clock figures: reported, never gated on (CI gates on the target replay's instruction
// counts, toolchain/budgets/instructions.json). With the lockstep NullClock every figure is 0
// and "clock" says so.
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fw/app/loop.hpp"
#include "fw/timing/stats.hpp"
#include "sim/json.hpp"

namespace sim {

inline void timing_stats_json(Json& j, const char* key, const fw::timing::Stats& s) {
  j.begin_object(key);
  j.kv("count", static_cast<unsigned long>(s.count()));
  j.kv("min_ns", static_cast<unsigned long>(s.min()));
  j.kv("max_ns", static_cast<unsigned long>(s.max()));
  j.kv("max_at_period", static_cast<unsigned long>(s.max_index()));
  j.kv("mean_ns", s.mean());
  j.kv("stddev_ns", std::sqrt(s.variance()));
  j.kv("p99_ns_upper", static_cast<unsigned long>(s.p99()));
  j.kv("budget_ns", static_cast<unsigned long>(s.budget_ns()));
  j.kv("overruns", static_cast<unsigned long>(s.overruns()));
  j.kv("bucket_ns", static_cast<unsigned long>(s.bucket_ns()));
  j.begin_array("histogram");  // kBuckets linear buckets of bucket_ns, then the overflow bucket
  for (int i = 0; i <= fw::timing::Stats::kBuckets; ++i) j.value(static_cast<double>(s.bucket(i)));
  j.end_array();
  j.end_object();
}

class TimingReport {
 public:
  /// Add one node's loop (any fw::app::ControlLoop<Node>); its figures are copied now.
  template <class Loop>
  void add_loop(const std::string& node, const Loop& loop, const std::string& clock = "steady_clock",
                const std::string& mode = "lockstep") {
    NodeFigures n;
    n.node = node;
    n.clock = clock;
    n.mode = mode;
    n.period_ns = loop.config().period_ns;
    n.step_budget_ns = loop.config().step_budget_ns;
    n.safe_periods = loop.safe_periods();
    for (int p = 0; p < fw::app::kPhaseCount; ++p) n.phase[p] = loop.stats(static_cast<fw::app::Phase>(p));
    nodes_.push_back(n);
  }
  /// Extra figures of a run (e.g. the plant side's missed deadlines in realtime mode).
  void add_value(const std::string& key, double v) { values_.emplace_back(key, v); }

  std::string text() const {
    static const char* kNames[fw::app::kPhaseCount] = {"read", "step", "write", "total"};
    Json j;
    j.begin_object();
    j.kv("schema", "lonkar-timing-1");
    j.kv("note", "wall-clock figures in ns: reported, never gated (CI gates on target instruction counts)");
    for (const auto& kv : values_) j.kv(kv.first.c_str(), kv.second);
    j.begin_array("nodes");
    for (const auto& n : nodes_) {
      j.begin_object();
      j.kv("node", n.node).kv("clock", n.clock).kv("mode", n.mode);
      j.kv("period_ns", static_cast<unsigned long>(n.period_ns));
      j.kv("step_budget_ns", static_cast<unsigned long>(n.step_budget_ns));
      j.kv("safe_periods", static_cast<unsigned long>(n.safe_periods));
      j.begin_object("phases");
      for (int p = 0; p < fw::app::kPhaseCount; ++p) timing_stats_json(j, kNames[p], n.phase[p]);
      j.end_object();
      j.end_object();
    }
    j.end_array();
    j.end_object();
    return j.text() + "\n";
  }
  void save(const std::string& path) const {
    std::ofstream f(path);
    if (!f) throw std::runtime_error("cannot write " + path);
    f << text();
  }

 private:
  struct NodeFigures {
    std::string node, clock, mode;
    std::uint32_t period_ns = 0, step_budget_ns = 0, safe_periods = 0;
    fw::timing::Stats phase[fw::app::kPhaseCount];
  };
  std::vector<NodeFigures> nodes_;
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
