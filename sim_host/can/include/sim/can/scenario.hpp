// One scenario definition per system, run by every transport.
//
// A system's definition (sim_host/scenarios/<sys>/include/sim/<sys>/definition.hpp) is a
// struct Def with
//   using Config;                                   the run's whole configuration
//   static bool config(name, duration_s, extra, Config&, std::string& err)
//                                                   the config from the scenario name and its options
//   static constexpr hal::can::Node kNode;  static std::vector<std::uint8_t> command_msgs();
//   static double dt(const Config&);  static long steps(const Config&);  (periods 0..steps)
//   static fw::app::LoopConfig loop_config(const Config&);
//   static const char* timing_node();               the node's name in timing.json
//   static std::vector<std::string> trace_columns(), plant_columns(), node_columns(), derived_columns();
//   class Plant {                                   the plant adapter
//     explicit Plant(const Config&);                (reset to the scenario's initial state)
//     void sensor(std::uint32_t k, std::vector<hal::can::Frame>&);   the sensor frames of period k
//     void command(const hal::can::Decoded*, const bool* got, bool hold_ok);  apply the command frames
//     void advance(double dt);
//     void row(std::uint32_t k, std::vector<double>&) const;   "k" + plant_columns()
//     bool state_finite() const; };
//   static constexpr bool kStopWhenNotFinite;       the plant process ends the run at a non-finite state
//   template <typename S> struct Node {             the firmware node on its CanDevices
//     using Type; Node(hal::can::NodeBus&, const Config&); Type node;
//     void before(std::uint32_t k);                 node-side settings of period k (e.g. a switch-on)
//     void row(std::uint32_t k, const fw::app::LoopReport&, std::vector<double>&) const; };  "k" + node_columns()
//   class Derive { explicit Derive(const Config&);                derived_columns() from the merged row
//     std::vector<double> operator()(const Getter&) const; };
//   class Metrics { explicit Metrics(const Config&, ...); void add(const Getter&) (or bool: false ends
//     the run after this row); Result finish() const; };
//   static void write_json(const Config&, const std::string& scalar, const std::string& path);  scenario.json
//                                                   (scalar: scalar_name<S>() of the run)
//   using Fixed;                                    the node's fixed-point scalar
//
// Transports: run_inproc() (one process; the frames go through an in-memory port, sim/can/
// mem_port.hpp, into the same NodeBus + CanDevices + fw::app::bus_period as SocketCAN and the
// target), plant_main() / node_main() (the two processes of a SocketCAN run, sim/can/runtime.hpp),
// whose plant.csv and node.csv merge_trace() joins and derives into the same trace.csv.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "fw/app/bus_node.hpp"
#include "fw/app/loop.hpp"
#include "fw/timing/host_clock.hpp"
#include "hal/can/codec.hpp"
#include "sim/can/mem_port.hpp"
#include "sim/can/runtime.hpp"
#include "sim/timing_json.hpp"
#include "sim/trace.hpp"

namespace sim::can {

using Getter = CanScenario::Getter;

/// "k" followed by `cols` (the key column of plant.csv / node.csv).
inline std::vector<std::string> keyed(const std::vector<std::string>& cols) {
  std::vector<std::string> v{"k"};
  v.insert(v.end(), cols.begin(), cols.end());
  return v;
}

/// Where each trace column comes from: the plant row, the node row (both keyed: index 0 is
/// "k") or the derived values -- the in-process form of merge_trace().
class RowMap {
 public:
  RowMap(const std::vector<std::string>& trace, const std::vector<std::string>& plant,
         const std::vector<std::string>& node, const std::vector<std::string>& derived)
      : plant_(keyed(plant)), node_(keyed(node)) {
    for (const auto& c : trace) {
      Src s{3, 0};
      for (std::size_t i = 0; i < plant_.size() && s.which == 3; ++i)
        if (plant_[i] == c) s = {0, i};
      for (std::size_t i = 0; i < node_.size() && s.which == 3; ++i)
        if (node_[i] == c) s = {1, i};
      for (std::size_t i = 0; i < derived.size() && s.which == 3; ++i)
        if (derived[i] == c) s = {2, i};
      if (s.which == 3) throw std::logic_error("trace column '" + c + "' in neither plant, node nor derived columns");
      src_.push_back(s);
    }
  }
  /// The merge_trace() getter over one plant row and one node row.
  double get(const std::string& name, const std::vector<double>& p, const std::vector<double>& n) const {
    for (std::size_t i = 0; i < plant_.size(); ++i)
      if (plant_[i] == name) return p[i];
    for (std::size_t i = 0; i < node_.size(); ++i)
      if (node_[i] == name) return n[i];
    return std::numeric_limits<double>::quiet_NaN();
  }
  void assemble(const std::vector<double>& p, const std::vector<double>& n, const std::vector<double>& d,
                std::vector<double>& row) const {
    row.resize(src_.size());
    for (std::size_t i = 0; i < src_.size(); ++i) {
      const Src& s = src_[i];
      row[i] = s.which == 0 ? p[s.i] : s.which == 1 ? n[s.i] : s.i < d.size() ? d[s.i] : std::nan("");
    }
  }

 private:
  struct Src {
    int which;  // 0 plant, 1 node, 2 derived, 3 unresolved
    std::size_t i;
  };
  std::vector<std::string> plant_, node_;
  std::vector<Src> src_;
};

/// A getter over a trace row (column names `cols`).
inline Getter row_getter(const std::vector<std::string>& cols, const std::vector<double>& row) {
  return [&cols, &row](const std::string& name) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return row[i];
    return std::numeric_limits<double>::quiet_NaN();
  };
}

/// The name of a controller scalar in scenario.json and on the command line: "double",
/// "float", or "fixed" for a definition's fixed-point type.
template <typename S>
const char* scalar_name() {
  if (std::is_same_v<S, double>) return "double";
  if (std::is_same_v<S, float>) return "float";
  return "fixed";
}

// ---- in-process ------------------------------------------------------------------------
/// The scenario in one process, lockstep: per period k the plant's sensor frames and SYNC k
/// go through the in-memory port to the node (NodeBus::wait, bus_period), its command frames
/// back to the plant; trace row; plant.advance(dt). If out_dir is non-empty, writes
/// scenario.json, trace.csv, timing.json there. Returns the definition's metrics.
template <class Def, typename S, class... MetricsArgs>
auto run_inproc(const typename Def::Config& c, const std::string& out_dir, MetricsArgs&&... margs) {
  const double dt = Def::dt(c);
  typename Def::Plant plant(c);
  MemLink link(Def::kNode, dt, Def::command_msgs());
  typename Def::template Node<S> host(link.bus(), c);
  fw::timing::HostClock clock;  // wall time per phase -> timing.json (measured, not enforced)
  fw::app::LoopConfig lc = Def::loop_config(c);
  lc.enforce_budget = false;  // lockstep: the plant waits; keeps the trace deterministic
  fw::app::ControlLoop<typename Def::template Node<S>::Type> loop(host.node, clock, lc, &link.bus());

  const std::vector<std::string> cols = Def::trace_columns();
  const RowMap map(cols, Def::plant_columns(), Def::node_columns(), Def::derived_columns());
  const bool write = !out_dir.empty();
  TraceWriter tr;
  if (write) {
    std::filesystem::create_directories(out_dir);
    Def::write_json(c, scalar_name<S>(), out_dir + "/scenario.json");
    tr.open(out_dir + "/trace.csv", cols);
  }
  typename Def::Metrics metrics(c, std::forward<MetricsArgs>(margs)...);
  const std::size_t n_cmd = Def::command_msgs().size();
  std::vector<hal::can::Decoded> cmd(n_cmd);
  std::unique_ptr<bool[]> got(new bool[n_cmd]);
  std::vector<hal::can::Frame> frames;
  std::vector<double> prow, nrow, row;
  const Getter merged = [&](const std::string& name) { return map.get(name, prow, nrow); };
  const Getter traced = row_getter(cols, row);
  const typename Def::Derive derive(c);
  const long steps = Def::steps(c);
  for (long k = 0; k <= steps; ++k) {
    const auto kk = static_cast<std::uint32_t>(k);
    frames.clear();
    plant.sensor(kk, frames);
    fw::app::LoopReport rep{};
    link.exchange(kk, frames, cmd.data(), got.get(),
                  [&](std::uint32_t p) {
                    host.before(p);
                    rep = fw::app::bus_period(link.bus(), loop, p);
                  });
    plant.command(cmd.data(), got.get(), true);
    plant.row(kk, prow);
    host.row(kk, rep, nrow);
    map.assemble(prow, nrow, derive(merged), row);
    bool go_on = true;
    if constexpr (std::is_same_v<decltype(metrics.add(traced)), bool>) go_on = metrics.add(traced);
    else metrics.add(traced);
    if (write) tr.row(row);
    if (!go_on) break;
    if (k < steps) plant.advance(dt);
  }
  if (write) sim::write_timing_json(out_dir + "/timing.json", Def::timing_node(), loop);
  return metrics.finish();
}

// ---- SocketCAN -------------------------------------------------------------------------
/// The plant process: the plant adapter against PlantSide; writes DIR/plant.csv.
template <class Def>
int plant_main(const typename Def::Config& c, const CanArgs& a) {
  const double dt = Def::dt(c);
  const long steps = Def::steps(c);
  PlantSide side(a, Def::kNode, dt, Def::command_msgs());
  if (!side.start(static_cast<double>(steps + 1) * dt)) return 1;  // the run's length: the progress line's total
  typename Def::Plant plant(c);
  Csv pc;
  pc.open(a.out + "/plant.csv", keyed(Def::plant_columns()));
  const std::size_t n_cmd = Def::command_msgs().size();
  std::vector<hal::can::Decoded> cmd(n_cmd);
  std::unique_ptr<bool[]> got(new bool[n_cmd]);
  std::vector<hal::can::Frame> frames;
  std::vector<double> prow;
  long finite_rows = 0, rows = 0;
  sim::PeriodProfile& prof = side.profile();
  enum { kSensor, kExchange, kCommand, kAdvance, kRow };
  prof.name(kSensor, "sensor");
  prof.name(kExchange, "exchange");
  prof.name(kCommand, "command");
  prof.name(kAdvance, "advance");
  prof.name(kRow, "row");
  // Period k's row (its values taken before the advance) is written during exchange k + 1,
  // after that period's frames are sent: formatting it then overlaps the node's period instead
  // of delaying the next sensor frames. The file gets the same rows in the same order; the
  // last one is written after the loop.
  bool row_pending = false;
  std::uint64_t t = 0;
  const std::function<void()> write_pending = [&] {
    if (!row_pending) return;
    t = prof.charge(kExchange, t);
    pc.row(prow);
    row_pending = false;
    t = prof.charge(kRow, t);
  };
  for (long k = 0; k <= steps; ++k) {
    if (side.interrupted()) break;  // finish() records the periods run
    const auto kk = static_cast<std::uint32_t>(k);
    t = prof.now();
    frames.clear();
    plant.sensor(kk, frames);
    t = prof.charge(kSensor, t);
    const bool all = side.exchange(kk, frames, cmd.data(), got.get(), &write_pending);
    t = prof.charge(kExchange, t);
    plant.command(cmd.data(), got.get(), side.hold_ok(all));
    plant.row(kk, prow);
    row_pending = true;
    t = prof.charge(kCommand, t);
    ++rows;
    if (plant.state_finite()) ++finite_rows;
    else if (Def::kStopWhenNotFinite) break;
    if (k < steps) plant.advance(dt);
    prof.charge(kAdvance, t);
  }
  t = prof.now();
  write_pending();
  KvFile kv;
  kv.ok = finite_rows == steps + 1;
  kv.headline = "plant state finite in every period: " + std::string(kv.ok ? "yes" : "no");
  kv.values["sim_time_s"] = static_cast<double>(rows) * dt;
  side.finish(static_cast<std::uint32_t>(rows), kv);
  return side.exit_code();
}

/// The node process: the firmware node on its CanDevices over SocketCAN; writes DIR/node.csv.
template <class Def, typename S>
int node_main(const typename Def::Config& c, const CanArgs& a) {
  NodeSide side(a, Def::kNode, Def::dt(c));
  if (!side.start()) return 1;
  typename Def::template Node<S> host(side.bus(), c);
  fw::app::ControlLoop<typename Def::template Node<S>::Type> loop(host.node, side.clock(), Def::loop_config(c),
                                                                 &side.bus());
  Csv nc;
  nc.open(a.out + "/node.csv", keyed(Def::node_columns()));
  std::vector<double> nrow;
  std::uint32_t k = 0;
  sim::PeriodProfile& prof = side.profile();
  enum { kWait, kPeriod, kRow };
  prof.name(kWait, "wait");
  prof.name(kPeriod, "period");
  prof.name(kRow, "row");
  std::uint64_t t = prof.now();
  while (side.next(k)) {
    t = prof.charge(kWait, t);
    host.before(k);
    const fw::app::LoopReport rep = side.period(loop, k);
    t = prof.charge(kPeriod, t);
    host.row(k, rep, nrow);
    nc.row(nrow);
    t = prof.charge(kRow, t);
  }
  side.finish(loop);
  return side.exit_code();
}

/// `f(S{})` for the run's scalar: double, float or the definition's fixed-point type.
template <class Def, class F>
int with_scalar(const std::string& scalar, F&& f) {
  if (scalar == "float") return f(float{});
  if (scalar == "fixed") return f(typename Def::Fixed{});
  return f(double{});
}

/// Why the named scenario cannot be configured from these options ("" when it can): the
/// check hil and can_hil make before anything runs.
template <class Def>
std::string config_error(const std::string& name, double duration_s, const std::vector<std::string>& extra) {
  typename Def::Config c;
  std::string err;
  return Def::config(name, duration_s, extra, c, err) ? std::string() : err;
}

/// The config of a CAN run from its arguments; on a bad option prints why and returns false.
template <class Def>
bool can_config(const std::string& name, const CanArgs& a, typename Def::Config& c) {
  std::string err;
  if (Def::config(name, a.duration, a.extra, c, err)) return true;
  std::fprintf(stderr, "can_hil %s: %s\n", name.c_str(), err.c_str());
  return false;
}

/// The CanScenario of one scenario of the definition (can_hil run/plant/node, the merge).
template <class Def>
CanScenario can_scenario(const std::string& name, const std::string& system) {
  CanScenario s;
  s.name = name;
  s.system = system;
  s.trace_columns = Def::trace_columns();
  s.plant = [name](const CanArgs& a) {
    typename Def::Config c;
    return can_config<Def>(name, a, c) ? plant_main<Def>(c, a) : 2;
  };
  s.node = [name](const CanArgs& a) {
    typename Def::Config c;
    if (!can_config<Def>(name, a, c)) return 2;
    return with_scalar<Def>(a.scalar, [&](auto tag) { return node_main<Def, decltype(tag)>(c, a); });
  };
  s.check = [name](const CanArgs& a) { return config_error<Def>(name, a.duration, a.extra); };
  s.derived = Def::derived_columns();
  s.make_deriver = [name](const CanArgs& a) -> CanScenario::Deriver {
    typename Def::Config c;
    if (!can_config<Def>(name, a, c)) return {};
    const auto d = std::make_shared<const typename Def::Derive>(c);
    return [d](const Getter& g) { return (*d)(g); };
  };
  return s;
}

}  // namespace sim::can
