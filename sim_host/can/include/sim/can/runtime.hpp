// The two processes of a CAN run and their orchestration.
//   can_hil node  <scenario> --if IF --out DIR [...]   firmware node (HAL over SocketCAN)
//   can_hil plant <scenario> --if IF --out DIR [...]   plant simulator (owns time)
//   can_hil run   <scenario> --bus vcan:IF|vm|auto ... both, then DIR/trace.csv
// Each system contributes CanScenarios from its one scenario definition (sim/can/scenario.hpp,
// registered by sim_host/scenarios/<sys>/register.cpp): the plant process (the definition's
// plant adapter against PlantSide) and the node process (the firmware node on its CanDevices
// over NodeSide). The plant writes DIR/plant.csv, the node DIR/node.csv (node internals, keyed
// by period); merge_trace() joins them into DIR/trace.csv in the in-process runner's column
// order, with the definition's derived columns, so the two traces can be compared byte for byte.
#pragma once

#include <signal.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fw/app/bus_node.hpp"
#include "fw/app/loop.hpp"
#include "fw/timing/host_clock.hpp"
#include "fw/timing/stats.hpp"
#include "hal/can/node_bus.hpp"
#include "hal/linux/socketcan.hpp"
#include "sim/can/canlog.hpp"
#include "sim/can/fault.hpp"
#include "sim/can/plant_bus.hpp"
#include "sim/can/text_files.hpp"
#include "sim/process.hpp"
#include "sim/period_profile.hpp"
#include "sim/progress.hpp"
#include "sim/trace.hpp"
#include "sim/timing_json.hpp"

namespace sim::can {

struct CanArgs {
  std::string scenario;
  std::string out = "out";
  std::string bus = "auto";  ///< run: vcan:IF | vm | pil | auto
  /// The node is not started: another node answers on the bus (the flash image under PIL).
  bool external_node = false;
  /// PIL: the flash image (default: the scenario's image in build/cortex-m4f, or
  /// build/cortex-m3 with --scalar fixed).
  std::string image;
  /// PIL fault: kill the image (SIGTERM to its QEMU) once it reports PERIODS periods served
  /// (its progress lines) and start it again DOWN_S seconds later ("PERIODS:DOWN_S"; empty =
  /// no fault).
  std::string pil_restart;
  /// Process faults of a SocketCAN run (the runner's, one at a time; docs/can.md "Process
  /// death and restart"). node_kill: SIGKILL the node at period P, no new node. node_restart
  /// "P:DOWN_S": SIGKILL it at period P and start a fresh node DOWN_S seconds later.
  /// plant_kill: SIGKILL the plant at period P. -1 / empty = none.
  long node_kill = -1;
  std::string node_restart;
  long plant_kill = -1;
  /// Internal (the runner to the child it will kill): the process stops itself (SIGSTOP) at
  /// period P -- the node after SYNC P arrived, before its commands; the plant before the
  /// sensor frames of P -- and the runner, seeing it stopped, SIGKILLs it. -1 = never.
  long stop_at = -1;
  std::string ifname = "vcan0";
  std::string mode = "lockstep";
  std::string wait = "auto";  ///< receive waits: auto | block | spin (sim/can/rtt.hpp, choose_wait)
  std::string scalar = "double";
  std::string fault;
  double duration = -1.0;
  int tick_timeout_ms = -1;  ///< node free-run timeout (default: 1000 lockstep, 3 realtime)
  bool plots = true;
  std::vector<std::string> extra;  ///< scenario --key=value options
  bool realtime() const { return mode == "realtime"; }
  std::vector<std::string> to_argv() const;
  /// The options only a CAN transport uses (--tick-timeout-ms, --image, --pil-restart and the
  /// process faults), as can_hil arguments: what `hil run` passes on to `can_hil run`.
  std::vector<std::string> transport_argv() const;
  /// `can_hil <verb> [scenario] options...`: the scenario (a[i] when it is not an option),
  /// then parse_options.
  static CanArgs parse(const std::vector<std::string>& a, std::size_t i);
  /// The one parser of a run's options, for can_hil and for hil run/demo (front = kHil):
  /// every value checked, a bad one refused with one line (cli::BadArgument). It starts from
  /// c's values, so a front end presets its own defaults (hil: --out out/<scenario>, --bus
  /// auto). kHil also takes --bus inproc, refuses the runner's internal options (--if,
  /// --external-node, --stop-at-period) and the CAN-only ones with --bus inproc.
  enum class Front { kCanHil, kHil };
  static void parse_options(const std::vector<std::string>& a, std::size_t i, CanArgs& c, Front front);
};

/// Column-named CSV rows, numbers as sim::put_number writes them (plant.csv / node.csv).
class Csv {
 public:
  bool open(const std::string& path, const std::vector<std::string>& cols);
  void row(const std::vector<double>& v);
  ~Csv();

 private:
  std::FILE* f_ = nullptr;
  std::size_t n_ = 0;
  std::string line_;
};

/// trace.csv = columns `order`, each taken from plant.csv or node.csv (joined on column "k";
/// a period without a node row gets nan). Returns false on a missing column.
struct CanScenario;
bool merge_trace(const std::string& dir, const CanScenario& sc, const CanArgs& a, std::string* err);

/// Plant-side encode of a sensor frame: a value the protocol cannot carry (outside the
/// signal's range, e.g. a real rate beyond the DBC limit) goes out as the N/A value, so the
/// node sees an invalid measurement instead of a silently stale or wrapped one. Returns the
/// number of values replaced (counted in result.txt as sensor_unencodable).
int encode_sensor(const hal::can::MessageDef& m, const std::int32_t* raw, std::uint8_t counter, hal::can::Frame& out);
std::uint32_t sensor_unencodable();

// ---- plant process ---------------------------------------------------------------------
class PlantSide {
 public:
  PlantSide(const CanArgs& a, hal::can::Node node, double dt, std::vector<std::uint8_t> command_msgs);
  /// Open the port + can.log, wait for the node's boot-up; duration_s (the run's simulated
  /// length, <= 0 unknown) sets the progress line's total and ETA.
  bool start(double duration_s = -1.0);
  /// One lockstep or realtime period (PlantBus::exchange; `while_node_runs` as there).
  bool exchange(std::uint32_t k, const std::vector<hal::can::Frame>& sensor, hal::can::Decoded* cmd, bool* got,
                const std::function<void()>* while_node_runs = nullptr) {
    if (a_.stop_at >= 0 && static_cast<long>(k) >= a_.stop_at) ::raise(SIGSTOP);  // the runner's kill point
    ++exchanged_;
    progress_.update(k);
    return bus_->exchange(k, sensor, cmd, got, while_node_runs);
  }
  /// True once a stop signal arrived (sim/process.hpp): the period loop ends there and
  /// finish() records the periods actually run.
  bool interrupted() const { return sim::process::stop_requested() != 0; }
  /// Send end-of-run (the interface is brought back up if a fault window had it down), write
  /// the bus figures into `kv` and DIR/result.txt. After a stop signal the run is a failure
  /// ("interrupted") over the periods exchanged so far.
  void finish(std::uint32_t periods, KvFile& kv);
  /// The plant process's exit status: kInterrupted after a stop signal, kNodeLost when the
  /// node was lost and had not answered again by the end of the run, else 0.
  int exit_code() const {
    return interrupted() ? sim::process::kInterrupted : (watch_.lost ? kNodeLost : 0);
  }
  static constexpr int kNodeLost = 3;
  PlantBus& bus() { return *bus_; }
  const FaultSpec& faults() const { return spec_; }
  /// Drive watchdog: true while the applied command should be the held one (missing
  /// commands for <= hold periods), false when it must be zeroed. The node is lost when a
  /// period is the (hold + 1)-th in a row without its commands: reported on stderr and in
  /// result.txt (node_lost_events, the first lost period, the last period answered before
  /// it, the first period answered again), the actuators held at zero until it answers.
  /// While it is lost, a lockstep period waits only PlantBusConfig::lost_reply_timeout_us
  /// for commands unless a frame of the node arrives (PlantBus::set_node_lost).
  bool hold_ok(bool got_all);
  /// CPU time per section of the plant's period loop (SIM_PROFILE=1), written by finish().
  sim::PeriodProfile& profile() { return prof_; }

 private:
  CanArgs a_;
  PlantBusConfig cfg_;
  FaultSpec spec_;
  hal::linux_can::SocketCan port_;
  CanLog log_;
  std::unique_ptr<FaultInjector> inj_;
  std::unique_ptr<PlantBus> bus_;
  NodeWatch watch_;
  std::uint32_t exchanged_ = 0;
  sim::Progress progress_;  ///< simulated time, x real time, ETA (SIM_PROGRESS, sim/progress.hpp)
  sim::PeriodProfile prof_;
};

// ---- node process ----------------------------------------------------------------------
class NodeSide {
 public:
  /// dt: the loop period; STATUS goes out every 10 ms and TIMING every 100 ms of it (the
  /// DBC's cycle times), i.e. every round(0.01 / dt) and round(0.1 / dt) periods.
  NodeSide(const CanArgs& a, hal::can::Node node, double dt = 1e-3);
  bool start();  ///< open the port (kernel filter for this node), send the boot-up STATUS
  hal::can::NodeBus& bus() { return *bus_; }
  /// The next period (NodeBus::wait), or false at the end of the run or after a stop signal.
  bool next(std::uint32_t& k) {
    if (sim::process::stop_requested() != 0 || !bus_->wait(k)) return false;
    if (a_.stop_at >= 0 && static_cast<long>(k) >= a_.stop_at) ::raise(SIGSTOP);  // the runner's kill point
    return true;
  }
  /// CPU time per section of the node's period loop (SIM_PROFILE=1), written by finish().
  sim::PeriodProfile& profile() { return prof_; }
  /// The node process's exit status: 0, or kInterrupted after a stop signal.
  int exit_code() const { return sim::process::stop_requested() != 0 ? sim::process::kInterrupted : 0; }
  /// The loop's clock: NullClock in lockstep (deterministic decisions and frames), the host
  /// clock in realtime. Wall time of each run_once is measured separately (timing.json).
  fw::timing::Clock& clock() { return a_.realtime() ? static_cast<fw::timing::Clock&>(host_) : static_cast<fw::timing::Clock&>(null_); }

  /// One period of the node (fw::app::bus_period: run_once, whose write phase sends the
  /// command frames, then STATUS and TIMING), its wall time measured around it.
  template <class Loop>
  fw::app::LoopReport period(Loop& loop, std::uint32_t k) {
    const std::uint32_t t0 = host_.now();
    const double mono = mono_s();
    const bool free_run = bus_->free_run_ticks() != free_seen_;  // wait() made this tick without a SYNC
    free_seen_ = bus_->free_run_ticks();
    const fw::app::LoopReport rep = fw::app::bus_period(*bus_, loop, k);
    wall_.add(host_.now() - t0);
    if (rep.safe) ++safe_;
    if (periods_ == 0) first_period_ = k;
    ++periods_;
    note_tick(k, mono, free_run, rep.safe);
    return rep;
  }
  /// timing.json + node_result.txt.
  template <class Loop>
  void finish(const Loop& loop) {
    finish_impl(sim::NodeTiming::of_loop("", loop, a_.realtime() ? "host steady_clock" : "null (lockstep: see wall)",
                                         a_.mode));
  }

 private:
  void finish_impl(sim::NodeTiming t);
  static double mono_s();  ///< CLOCK_MONOTONIC [s]: the same clock as the runner's in this machine
  /// The last SYNC'd period and the first free-run tick after it (period, time, safe): how
  /// long the node took from its last SYNC to the safe state when the plant died.
  void note_tick(std::uint32_t k, double mono, bool free_run, bool safe);
  CanArgs a_;
  hal::can::NodeBusConfig cfg_;
  hal::linux_can::SocketCan port_;
  std::unique_ptr<hal::can::NodeBus> bus_;
  fw::timing::HostClock host_;
  fw::timing::NullClock null_;
  fw::timing::Stats wall_{1000000U};
  std::uint32_t safe_ = 0, periods_ = 0, first_period_ = 0, free_seen_ = 0;
  double open_mono_ = -1;   ///< before the port was opened: no SYNC sent earlier can reach the node
  double start_mono_ = -1;  ///< the port open and the boot-up STATUS sent: every later SYNC reaches it
  double last_sync_k_ = -1, last_sync_mono_ = -1, free_k_ = -1, free_mono_ = -1, free_safe_ = -1;
  std::uint32_t safe_after_sync_ = 0, ticks_after_sync_ = 0;
  sim::PeriodProfile prof_;
};

// ---- scenarios -------------------------------------------------------------------------
struct CanScenario {
  std::string name;
  std::string system;
  std::function<int(const CanArgs&)> plant;
  std::function<int(const CanArgs&)> node;
  std::vector<std::string> trace_columns;  ///< the in-process trace.csv header
  std::function<int(const CanArgs&)> inproc;  ///< own in-process runner (fixture only), else empty
  /// Trace columns that need both sides (e.g. a Lyapunov function of true state and
  /// estimates), computed at the merge from the joined row.
  using Getter = std::function<double(const std::string&)>;
  using Deriver = std::function<std::vector<double>(const Getter&)>;
  std::vector<std::string> derived;
  std::function<Deriver(const CanArgs&)> make_deriver;
  /// The scenario's configuration from the options, without running: "" when valid, else the
  /// one line that says why not; can_hil run/batch refuse with it (exit 2) before starting.
  std::function<std::string(const CanArgs&)> check;
};

std::vector<CanScenario>& can_scenarios();
const CanScenario* find_can_scenario(const std::string& name);

/// Orchestration. `bus` = vcan:IF | vm | auto. Writes DIR/{trace.csv,can.log,timing.json,
/// plant.csv,node.csv,result.txt,node_result.txt,bus.txt}; returns the plant's result merged
/// with the bus figures (frames, load, missed, rejections, loop time).
KvFile run(const CanArgs& a, const std::string& self_exe);
/// Several scenarios over one bus: under the VM one boot runs them one after the other (the
/// boot is most of a short run's wall time), on native vcan they run in turn. Each writes
/// a.out/<scenario>/ as run() would (summary_can.txt included); a.scenario is ignored.
std::vector<KvFile> run_batch(const CanArgs& a, const std::vector<std::string>& scenarios, const std::string& self_exe);
/// "vcan:IF" when the kernel has vcan (an existing CAN interface or one we can create),
/// else "vm"; `why` says which and why.
std::string resolve_auto(const std::string& ifname, std::string* why);

/// The VM path: boot sim_host/vm/run_vm.sh with the static can_hil and run the listed
/// guest command lines; results unpack into out_dir/<i>/... as the guest wrote them.
/// `w` as one word of a POSIX sh command line (single quotes; a quote inside becomes '\'').
std::string sh_quote(const std::string& w);

bool run_in_vm(const std::vector<std::vector<std::string>>& guest_cmds, const std::string& out_dir,
               const std::string& self_exe, std::string* err, const std::vector<std::string>& extra_payload = {});


}  // namespace sim::can
