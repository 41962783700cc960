#include "sim/can/runtime.hpp"
#include "sim/can/rtt.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hal/can/protocol.hpp"
#include "sim/cli.hpp"
#include "sim/process.hpp"

#ifndef SIM_SOURCE_DIR
#define SIM_SOURCE_DIR "."
#endif
#ifndef SIM_VM_CACHE
#define SIM_VM_CACHE "build/vmcache"
#endif

namespace sim::can {

namespace fs = std::filesystem;

// ---- args ------------------------------------------------------------------------------
std::vector<std::string> CanArgs::to_argv() const {
  std::vector<std::string> v = {scenario, "--out", out, "--if", ifname, "--mode", mode, "--scalar", scalar};
  if (wait != "auto") v.insert(v.end(), {"--wait", wait});
  if (!fault.empty()) v.insert(v.end(), {"--fault", fault});
  if (duration >= 0) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", duration);
    v.insert(v.end(), {"--duration", b});
  }
  if (tick_timeout_ms > 0) v.insert(v.end(), {"--tick-timeout-ms", std::to_string(tick_timeout_ms)});
  if (!plots) v.push_back("--no-plots");
  if (external_node) v.push_back("--external-node");
  if (!image.empty()) v.insert(v.end(), {"--image", image});
  if (!pil_restart.empty()) v.insert(v.end(), {"--pil-restart", pil_restart});
  if (node_kill >= 0) v.insert(v.end(), {"--node-kill", std::to_string(node_kill)});
  if (!node_restart.empty()) v.insert(v.end(), {"--node-restart", node_restart});
  if (plant_kill >= 0) v.insert(v.end(), {"--plant-kill", std::to_string(plant_kill)});
  if (stop_at >= 0) v.insert(v.end(), {"--stop-at-period", std::to_string(stop_at)});
  for (const auto& e : extra) v.push_back("--" + e);
  return v;
}

std::vector<std::string> CanArgs::transport_argv() const {
  std::vector<std::string> v;
  if (tick_timeout_ms > 0) v.insert(v.end(), {"--tick-timeout-ms", std::to_string(tick_timeout_ms)});
  if (wait != "auto") v.insert(v.end(), {"--wait", wait});
  if (!image.empty()) v.insert(v.end(), {"--image", image});
  if (!pil_restart.empty()) v.insert(v.end(), {"--pil-restart", pil_restart});
  if (node_kill >= 0) v.insert(v.end(), {"--node-kill", std::to_string(node_kill)});
  if (!node_restart.empty()) v.insert(v.end(), {"--node-restart", node_restart});
  if (plant_kill >= 0) v.insert(v.end(), {"--plant-kill", std::to_string(plant_kill)});
  return v;
}

CanArgs CanArgs::parse(const std::vector<std::string>& a, std::size_t i) {
  CanArgs c;
  if (i < a.size() && a[i].rfind("--", 0) != 0) c.scenario = a[i++];
  parse_options(a, i, c, Front::kCanHil);
  return c;
}

void CanArgs::parse_options(const std::vector<std::string>& a, std::size_t i, CanArgs& c, Front front) {
  const bool hil = front == Front::kHil;
  for (; i < a.size(); ++i) {
    const std::string& k = a[i];
    if (hil && (k == "--if" || k == "--external-node" || k == "--stop-at-period"))
      throw cli::BadArgument("unknown option " + k + " (can_hil's, not hil's)");
    auto need = [&]() -> const std::string& {
      if (i + 1 >= a.size()) throw cli::BadArgument("missing value for " + k);
      return a[++i];
    };
    if (k == "--out") c.out = need();
    else if (k == "--bus") c.bus = cli::parse_bus(need(), hil);
    else if (k == "--if") c.ifname = cli::parse_bus("vcan:" + need(), false).substr(5);
    else if (k == "--mode") c.mode = cli::parse_mode(need());
    else if (k == "--wait") c.wait = cli::parse_wait(need());
    else if (k == "--scalar") c.scalar = cli::parse_scalar(need());
    else if (k == "--fault") c.fault = need();
    else if (k == "--duration") c.duration = cli::parse_duration(need());
    else if (k == "--tick-timeout-ms") c.tick_timeout_ms = cli::parse_tick_timeout_ms(need());
    else if (k == "--no-plots") c.plots = false;
    else if (k == "--external-node") c.external_node = true;
    else if (k == "--image") c.image = need();
    else if (k == "--pil-restart") c.pil_restart = need();
    else if (k == "--node-kill") c.node_kill = cli::parse_integer("--node-kill", need(), 1, 99999999);
    else if (k == "--node-restart") c.node_restart = need();
    else if (k == "--plant-kill") c.plant_kill = cli::parse_integer("--plant-kill", need(), 1, 99999999);
    else if (k == "--stop-at-period") c.stop_at = cli::parse_integer("--stop-at-period", need(), 0, 99999999);
    else if (k.rfind("--", 0) == 0 && k.find('=') != std::string::npos) c.extra.push_back(k.substr(2));
    else throw cli::BadArgument("unknown option " + k);
  }
  if (c.out.empty()) throw cli::BadArgument("--out: expected a directory");
  if (!c.pil_restart.empty()) {
    char* e1 = nullptr;
    const double kill_p = std::strtod(c.pil_restart.c_str(), &e1);
    char* e2 = nullptr;
    const double down_s = *e1 == ':' ? std::strtod(e1 + 1, &e2) : -1.0;
    if (*e1 != ':' || e2 == nullptr || *e2 != '\0' || !(kill_p > 0 && kill_p < 1e8) || !(down_s >= 0 && down_s < 3600))
      throw cli::BadArgument("--pil-restart '" + c.pil_restart +
                             "': expected PERIODS:DOWN_S (0 < PERIODS < 1e8, 0 <= DOWN_S < 3600 s)");
  }
  if (!c.node_restart.empty()) {
    const std::size_t colon = c.node_restart.find(':');
    const std::string what = "--node-restart '" + c.node_restart + "'";
    if (colon == std::string::npos) throw cli::BadArgument(what + ": expected PERIOD:DOWN_S (1 <= PERIOD <= 99999999, 0 <= DOWN_S <= 600 s)");
    cli::parse_integer("--node-restart PERIOD", c.node_restart.substr(0, colon), 1, 99999999);
    const double down = cli::parse_number("--node-restart DOWN_S", c.node_restart.substr(colon + 1));
    if (!(down >= 0.0 && down <= 600.0)) throw cli::BadArgument(what + ": expected DOWN_S in [0, 600] s");
  }
  if ((c.node_kill >= 0) + !c.node_restart.empty() + (c.plant_kill >= 0) > 1)
    throw cli::BadArgument("--node-kill, --node-restart and --plant-kill: at most one per run");
  if ((c.node_kill >= 0 || !c.node_restart.empty()) && (c.external_node || c.bus == "pil"))
    throw cli::BadArgument("--node-kill / --node-restart: the node is not a process of this run (use --pil-restart)");
  if (c.bus == "inproc" && !c.transport_argv().empty())
    throw cli::BadArgument(c.transport_argv()[0] + ": needs a CAN bus (--bus auto|vm|vcan:IF|pil), not --bus inproc");
  FaultSpec::parse(c.fault);  // a malformed spec is refused here, before any process starts
  if (c.bus.rfind("vcan:", 0) == 0) c.ifname = c.bus.substr(5);
}

// ---- files -----------------------------------------------------------------------------
bool Csv::open(const std::string& path, const std::vector<std::string>& cols) {
  f_ = std::fopen(path.c_str(), "w");
  if (f_ == nullptr) return false;
  n_ = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(f_, "%s%s", i ? "," : "", cols[i].c_str());
  std::fputc('\n', f_);
  // The header on disk at once: a process killed before its first buffer flush still leaves
  // a table the merge can read (its rows then nan in trace.csv), not an empty file.
  std::fflush(f_);
  return true;
}
void Csv::row(const std::vector<double>& v) {
  if (f_ == nullptr) return;
  if (v.size() != n_) throw std::logic_error("csv row has wrong column count");
  sim::csv_line(line_, v);
  std::fwrite(line_.data(), 1, line_.size(), f_);
}
Csv::~Csv() {
  if (f_ != nullptr) std::fclose(f_);
}

bool merge_trace(const std::string& dir, const CanScenario& sc, const CanArgs& args, std::string* err) {
  const std::vector<std::string>& order = sc.trace_columns;
  Table p, n;
  std::string note;
  fs::remove(dir + "/trace.csv");  // no trace of an earlier run survives a failed merge
  if (!load_table(dir + "/plant.csv", p, err, &note)) return false;
  std::string node_err;
  if (!load_table(dir + "/node.csv", n, &node_err, &note) && fs::exists(dir + "/node.csv") && !n.cols.empty()) {
    if (err) *err = node_err;  // a node.csv that exists but is corrupt (a missing one: no node rows)
    return false;
  }
  const int pk = p.col("k"), nk = n.col("k");
  std::map<std::string, std::size_t> node_row;
  if (nk >= 0) {
    for (std::size_t i = 0; i < n.rows.size(); ++i) node_row[n.rows[i][static_cast<std::size_t>(nk)]] = i;  // last wins
  }
  std::vector<std::pair<int, int>> src;  // (0 plant / 1 node / 2 derived / 3 none: nan, column)
  for (const auto& c : order) {
    const int a = p.col(c), b = n.col(c);
    int d = -1;
    for (std::size_t i = 0; i < sc.derived.size(); ++i)
      if (sc.derived[i] == c) d = static_cast<int>(i);
    if (a >= 0) src.emplace_back(0, a);
    else if (b >= 0) src.emplace_back(1, b);
    else if (d >= 0) src.emplace_back(2, d);
    else if (args.external_node) src.emplace_back(3, 0);  // the node's own state: not on the bus
    else {
      if (err) *err = "trace column '" + c + "' in neither plant.csv nor node.csv";
      return false;
    }
  }
  CanScenario::Deriver deriver;
  if (!sc.derived.empty() && sc.make_deriver) deriver = sc.make_deriver(args);
  // Written under a temporary name and renamed when complete: trace.csv is whole or absent.
  const std::string final_path = dir + "/trace.csv", tmp_path = final_path + ".tmp";
  std::FILE* f = std::fopen(tmp_path.c_str(), "w");
  if (f == nullptr) {
    if (err) *err = "cannot write " + tmp_path;
    return false;
  }
  for (std::size_t i = 0; i < order.size(); ++i) std::fprintf(f, "%s%s", i ? "," : "", order[i].c_str());
  std::fputc('\n', f);
  const std::string nan = "nan";
  for (const auto& r : p.rows) {
    const std::vector<std::string>* nr = nullptr;
    if (pk >= 0) {
      auto it = node_row.find(r[static_cast<std::size_t>(pk)]);
      if (it != node_row.end()) nr = &n.rows[it->second];
    }
    std::vector<double> dv;
    if (deriver) {
      const CanScenario::Getter g = [&](const std::string& name) {
        const int a = p.col(name);
        if (a >= 0) return std::strtod(r[static_cast<std::size_t>(a)].c_str(), nullptr);
        const int b = n.col(name);
        if (b >= 0 && nr != nullptr) return std::strtod((*nr)[static_cast<std::size_t>(b)].c_str(), nullptr);
        return std::numeric_limits<double>::quiet_NaN();
      };
      dv = deriver(g);
    }
    for (std::size_t i = 0; i < src.size(); ++i) {
      const auto [which, c] = src[i];
      char buf[sim::kNumberChars];
      const std::string* v = &nan;
      std::string tmp;
      if (which == 0) {
        v = &r[static_cast<std::size_t>(c)];
      } else if (which == 1) {
        if (nr != nullptr) v = &(*nr)[static_cast<std::size_t>(c)];
      } else if (which == 2 && static_cast<std::size_t>(c) < dv.size()) {
        tmp.assign(buf, sim::put_number(buf, dv[static_cast<std::size_t>(c)]));
        v = &tmp;
      }
      std::fprintf(f, "%s%s", i ? "," : "", v->c_str());
    }
    std::fputc('\n', f);
  }
  const bool written = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !written) {
    fs::remove(tmp_path);
    if (err) *err = "writing " + tmp_path + " failed";
    return false;
  }
  std::error_code ec;
  fs::rename(tmp_path, final_path, ec);
  if (ec) {
    if (err) *err = "rename " + tmp_path + ": " + ec.message();
    return false;
  }
  if (err) *err = note;  // success; a dropped incomplete row is reported here
  return true;
}

namespace {
std::uint32_t g_unencodable = 0;
}
std::uint32_t sensor_unencodable() { return g_unencodable; }

int encode_sensor(const hal::can::MessageDef& m, const std::int32_t* raw, std::uint8_t counter, hal::can::Frame& out) {
  if (hal::can::encode(m, raw, counter, out).ok()) return 0;
  // Build it by hand: the codec's encode() refuses N/A by design (a node never sends one).
  hal::can::Frame f;
  f.id = m.id;
  f.dlc = m.dlc;
  int replaced = 0;
  for (int i = 0; i < m.n_signals; ++i) {
    const hal::can::SignalDef& s = m.signals[i];
    std::int32_t v = i == m.counter ? static_cast<std::int32_t>(counter % hal::can::kCounterModulo) : raw[i];
    if (i != m.counter && hal::can::check_value(s, v) != hal::can::Error::kOk) {
      v = s.na ? hal::can::na_raw(s) : (v < s.min_raw ? s.min_raw : s.max_raw);
      ++replaced;
    }
    hal::can::set_raw(f, s, v);
  }
  out = f;
  g_unencodable += static_cast<std::uint32_t>(replaced);
  return replaced;
}

// ---- plant side ------------------------------------------------------------------------
PlantSide::PlantSide(const CanArgs& a, hal::can::Node node, double dt, std::vector<std::uint8_t> command_msgs) : a_(a) {
  cfg_.node = node;
  cfg_.ifname = a.ifname;
  cfg_.realtime = a.realtime();
  cfg_.dt = dt;
  cfg_.command_msgs = std::move(command_msgs);
  const int tick_ms = a.tick_timeout_ms > 0 ? a.tick_timeout_ms : (a.realtime() ? 3 : 1000);
  cfg_.down_period_us = tick_ms * 1000 + 2000;
  // An external node (a flash image over serial CAN, --bus pil) answers a SYNC only after the
  // serial link's round trip (7.6-11.6 ms median under QEMU, docs/pil.md), so while it is
  // lost a period waits 100 ms, not the 10 ms that suit a node on the same bus: a restarted
  // image's first answers then count as answers, not as missing periods.
  if (a.external_node) cfg_.lost_reply_timeout_us = 100000;
  spec_ = FaultSpec::parse(a.fault);
  inj_ = std::make_unique<FaultInjector>(spec_);
}

bool PlantSide::start(double duration_s) {
  fs::create_directories(a_.out);
  port_.set_wait(lockstep_scheduling(a_.realtime(), a_.wait, Side::kPlant));  // sim/can/rtt.hpp
  const hal::linux_can::Filter flt{static_cast<std::uint32_t>(cfg_.node) << 5U, 0x7E0U};
  if (!port_.open(a_.ifname, &flt, 1)) {
    std::fprintf(stderr, "can_plant: %s\n", port_.error().c_str());
    return false;
  }
  log_.open(a_.out + "/can.log", a_.ifname);
  bus_ = std::make_unique<PlantBus>(port_, cfg_, *inj_, log_);
  if (!bus_->wait_boot()) {
    std::fprintf(stderr, "can_plant: no boot-up STATUS from the node on %s\n", a_.ifname.c_str());
    return false;
  }
  progress_.begin(a_.scenario + " over " + a_.ifname, cfg_.dt, duration_s);
  return true;
}

bool PlantSide::hold_ok(bool got_all) {
  const double k = static_cast<double>(exchanged_) - 1.0;  // the period just exchanged
  const bool was_lost = watch_.lost;
  const bool hold = watch_.period(k, got_all);
  if (was_lost && !watch_.lost)
    std::fprintf(stderr, "can_plant: node answers again in period %.0f\n", k);
  if (!was_lost && watch_.lost)
    std::fprintf(stderr, "can_plant: node lost in period %.0f (no commands for %u periods): actuators at zero\n", k,
                 watch_.missing_run);
  if (bus_) bus_->set_node_lost(watch_.lost);
  return hold;
}

void PlantSide::finish(std::uint32_t periods, KvFile& kv) {
  progress_.end();
  if (interrupted()) {
    periods = exchanged_;
    kv.ok = false;
    kv.headline = "interrupted by signal " + std::to_string(sim::process::stop_requested()) + " after " +
                  std::to_string(periods) + " periods";
    kv.values["interrupted"] = 1;
    kv.values["sim_time_s"] = static_cast<double>(periods) * cfg_.dt;
  }
  bus_->finish(periods);
  const double sim_s = static_cast<double>(periods) * cfg_.dt;
  kv.values["can_frames_tx"] = static_cast<double>(bus_->frames_tx());
  kv.values["can_frames_rx"] = static_cast<double>(bus_->frames_rx());
  kv.values["can_frames"] = static_cast<double>(bus_->frames_tx() + bus_->frames_rx());
  kv.values["bus_load_pct"] = sim_s > 0 ? 100.0 * static_cast<double>(bus_->bits_tx_rx()) / (sim_s * 1e6) : 0.0;
  kv.values["missed_periods"] = bus_->missed();
  kv.values["late_frames"] = bus_->late();
  kv.values["bad_commands"] = bus_->bad_commands();
  kv.values["status_frames"] = bus_->status_frames();
  kv.values["status_rejected"] = bus_->rejected_status();
  kv.values["faults_injected"] = inj_->injected();
  kv.values["sensor_unencodable"] = sensor_unencodable();
  kv.values["periods"] = periods;
  kv.values["node_lost_events"] = watch_.lost_events;
  kv.values["node_lost_first_period"] = watch_.lost_first;
  kv.values["node_lost_last_period"] = watch_.lost_last;
  kv.values["node_last_answer_before_loss"] = watch_.last_answer_before_loss;
  kv.values["node_rejoined_period"] = watch_.rejoined;
  kv.values["node_last_answer"] = watch_.last_answer;
  kv.values["node_missing_periods"] = watch_.missing_periods;  // periods without all commands
  kv.values["node_zero_periods"] = watch_.zero_periods;        // of them: actuators zeroed
  kv.values["node_lost_at_end"] = watch_.lost ? 1 : 0;
  kv.values["plant_t0_mono_s"] = 1e-9 * static_cast<double>(bus_->t0_ns());
  if (watch_.lost && !interrupted()) {
    // A node that never came back fails the run, whatever the plant's state says.
    kv.ok = false;
    char b[160];
    std::snprintf(b, sizeof b, "node lost in period %.0f, not back by the end of the run (%u periods; last answer %.0f): ",
                  watch_.lost_last, periods, watch_.last_answer);
    kv.headline = b + kv.headline;
  }
  for (int e = 1; e < hal::can::kNumErrors; ++e)
    kv.values[std::string("plant_rx_") + hal::can::to_string(static_cast<hal::can::Error>(e))] =
        bus_->rx_counts().n[e];
  prof_.write(kv.values, "plant_prof", static_cast<double>(periods));
  if (periods > 0) kv.values["plant_prof_syscalls"] = static_cast<double>(port_.syscalls()) / periods;
  kv.values["plant_wait_spin"] = port_.wait() == hal::linux_can::SocketCan::Wait::kSpin ? 1 : 0;
  kv.save(a_.out + "/result.txt");
}

// ---- node side -------------------------------------------------------------------------
NodeSide::NodeSide(const CanArgs& a, hal::can::Node node, double dt) : a_(a) {
  cfg_.node = node;
  cfg_.status_every = static_cast<std::uint32_t>(std::max(1L, std::lround(0.01 / dt)));
  cfg_.timing_every = static_cast<std::uint32_t>(std::max(1L, std::lround(0.1 / dt)));
  const int tick_ms = a.tick_timeout_ms > 0 ? a.tick_timeout_ms : (a.realtime() ? 3 : 1000);
  cfg_.tick_timeout_us = tick_ms * 1000;
  cfg_.idle_exit_us = 20000000;
}

bool NodeSide::start() {
  fs::create_directories(a_.out);
  port_.set_wait(lockstep_scheduling(a_.realtime(), a_.wait, Side::kNode));
  open_mono_ = mono_s();
  const hal::linux_can::Filter flt{hal::can::NodeBus::rx_id(cfg_.node), hal::can::NodeBus::kRxMask};
  if (!port_.open(a_.ifname, &flt, 1)) {
    std::fprintf(stderr, "can_node: %s\n", port_.error().c_str());
    return false;
  }
  bus_ = std::make_unique<hal::can::NodeBus>(port_, cfg_);
  fw::app::bus_boot(*bus_);
  start_mono_ = mono_s();
  return true;
}

namespace {
const char* node_name(hal::can::Node n) {
  switch (n) {
    case hal::can::Node::kRobot: return "robot_node";
    case hal::can::Node::kWing: return "wing_node";
    case hal::can::Node::kUuv: return "uuv_node";
    case hal::can::Node::kFixture: return "fixture_node";
  }
  return "node";
}
}  // namespace

void NodeSide::finish_impl(sim::NodeTiming t) {
  t.node = node_name(cfg_.node);
  t.has_wall = true;
  t.wall = sim::PhaseFigures::of(wall_);
  t.safe_periods = safe_;
  t.counters = {{"periods", periods_},
                {"free_run_ticks", bus_->free_run_ticks()},
                {"frames_sent", bus_->frames_sent()},
                {"send_failures", bus_->send_failures()},
                {"command_rejects", bus_->command_rejects()}};
  for (int e = 0; e < hal::can::kNumErrors; ++e)
    t.rx.emplace_back(hal::can::to_string(static_cast<hal::can::Error>(e)), bus_->rx_counts().n[e]);
  const sim::PhaseFigures total = t.phase[fw::app::kPhaseTotal];
  sim::TimingReport rep;
  rep.add_node(std::move(t));
  std::string err;
  if (!sim::write_file_atomic(a_.out + "/timing.json", rep.text(), &err)) std::fprintf(stderr, "can_node: %s\n", err.c_str());
  KvFile kv;
  kv.ok = true;
  kv.values["node_periods"] = periods_;
  kv.values["node_open_mono_s"] = open_mono_;
  kv.values["node_start_mono_s"] = start_mono_;
  kv.values["node_first_period"] = periods_ > 0 ? static_cast<double>(first_period_) : -1.0;
  // the last SYNC'd period and the first free-run tick after it (the plant dead or silent)
  kv.values["node_last_sync_period"] = last_sync_k_;
  kv.values["node_last_sync_mono_s"] = last_sync_mono_;
  kv.values["node_free_run_period"] = free_k_;
  kv.values["node_free_run_mono_s"] = free_mono_;
  kv.values["node_free_run_safe"] = free_safe_;
  kv.values["node_free_run_after_sync_ms"] = free_k_ >= 0 ? 1e3 * (free_mono_ - last_sync_mono_) : -1;
  kv.values["node_ticks_after_sync"] = ticks_after_sync_;
  kv.values["node_safe_after_sync"] = safe_after_sync_;
  kv.values["node_safe_periods"] = safe_;
  kv.values["node_free_run"] = bus_->free_run_ticks();
  kv.values["node_frames_sent"] = bus_->frames_sent();
  kv.values["node_send_failures"] = bus_->send_failures();
  kv.values["node_command_rejects"] = bus_->command_rejects();
  kv.values["loop_wall_max_us"] = wall_.max() / 1000.0;
  kv.values["loop_wall_mean_us"] = wall_.mean() / 1000.0;
  kv.values["loop_wall_p99_us"] = wall_.p99() / 1000.0;
  kv.values["loop_max_us"] = total.max / 1000.0;
  kv.values["loop_overruns"] = total.overruns;
  for (int e = 1; e < hal::can::kNumErrors; ++e)
    kv.values[std::string("node_rx_") + hal::can::to_string(static_cast<hal::can::Error>(e))] = bus_->rx_counts().n[e];
  prof_.write(kv.values, "node_prof", static_cast<double>(periods_));
  if (periods_ > 0) kv.values["node_prof_syscalls"] = static_cast<double>(port_.syscalls()) / periods_;
  kv.values["node_wait_spin"] = port_.wait() == hal::linux_can::SocketCan::Wait::kSpin ? 1 : 0;
  kv.save(a_.out + "/node_result.txt");
}

double NodeSide::mono_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void NodeSide::note_tick(std::uint32_t k, double mono, bool free_run, bool safe) {
  if (!free_run) {
    last_sync_k_ = k;
    last_sync_mono_ = mono;
    free_k_ = free_mono_ = free_safe_ = -1;
    safe_after_sync_ = ticks_after_sync_ = 0;
    return;
  }
  if (free_k_ < 0) {
    free_k_ = k;
    free_mono_ = mono;
    free_safe_ = safe ? 1 : 0;
  }
  ++ticks_after_sync_;
  if (safe) ++safe_after_sync_;
}

// ---- registry --------------------------------------------------------------------------
std::vector<CanScenario>& can_scenarios() {
  static std::vector<CanScenario> v;
  return v;
}
const CanScenario* find_can_scenario(const std::string& name) {
  for (const auto& s : can_scenarios())
    if (s.name == name) return &s;
  return nullptr;
}

// ---- orchestration ---------------------------------------------------------------------
namespace {
std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

std::string resolve_auto(const std::string& ifname, std::string* why) {
  if (hal::linux_can::SocketCan::is_can_interface(ifname)) {
    if (why) *why = "native vcan: interface " + ifname + " exists";
    return "vcan:" + ifname;
  }
  std::string err;
  if (process::run({"modprobe", "vcan"}, 30.0, "/dev/null", "/dev/null") == 0 || true) {
    if (hal::linux_can::SocketCan::create_vcan(ifname, &err)) {
      if (why) *why = "native vcan: created " + ifname;
      return "vcan:" + ifname;
    }
  }
  if (why) *why = "VM: this kernel has no vcan (" + (err.empty() ? std::string("no CAN support") : err) + ")";
  return "vm";
}

// ---- processor-in-the-loop -----------------------------------------------------------
namespace {
/// The outputs of a VM run (its guest's /out/run and the VM's own logs) from `tmp` into `out`;
/// `tmp` is removed.
void collect_vm_outputs(const std::string& tmp, const std::string& out) {
  if (fs::exists(tmp + "/run")) {
    for (const auto& e : fs::directory_iterator(tmp + "/run"))
      fs::copy(e.path(), out + "/" + e.path().filename().string(), fs::copy_options::overwrite_existing | fs::copy_options::recursive);
  }
  for (const char* f : {"guest.log", "vm-console.txt", "vm-accel.txt", "vm.log"})
    if (fs::exists(tmp + "/" + f)) fs::copy_file(tmp + "/" + f, out + "/" + f, fs::copy_options::overwrite_existing);
  fs::remove_all(tmp);
}

/// The flash image of a scenario: firmware/images/<sys>_node.elf of the board build (M4F
/// float, or the M3 fixed-point build for --scalar fixed).
std::string default_image(const CanArgs& a) {
  const std::string board = a.scalar == "fixed" ? "cortex-m3" : "cortex-m4f";
  std::string img = a.scenario == "robot-nf"       ? "robot_nf_node"
                    : a.scenario == "wing-u15-lco" ? "wing_lco_node"
                                                   : a.scenario.substr(0, a.scenario.find('-')) + "_node";
  return std::string(SIM_SOURCE_DIR) + "/build/" + board + "/firmware/images/" + img + ".elf";
}

/// "PIL <group> [word] key value ..." lines of the image's end report (firmware/images/
/// node_image.hpp) into kv as pil_<group>[_<phase>]_<key> (the node line's word is its name).
void parse_image_report(const std::string& log, KvFile& kv) {
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    if (w.size() < 2 || w[0] != "PIL") continue;
    std::string prefix = "pil_" + w[1];
    std::size_t i = 2;
    if (w[1] == "node" && w.size() > 2) kv.text["pil_node_name"] = w[i++];  // the image's scenario name
    else if (w[1] == "phase" && w.size() > 2) prefix += "_" + w[i++];
    for (; i + 1 < w.size(); i += 2) {
      char* end = nullptr;
      const double v = std::strtod(w[i + 1].c_str(), &end);
      if (end != w[i + 1].c_str()) kv.values[prefix + "_" + w[i]] = v;
    }
  }
}

/// timing.json of a PIL run: the loop phases as the image measured them in closed loop, in
/// instructions (its SysTick ns under -icount shift=0), from its end report.
void write_image_timing(const std::string& path, const KvFile& kv, const std::string& board) {
  auto v = [&](const std::string& k) {
    const auto it = kv.values.find(k);
    return it == kv.values.end() ? sim::PhaseFigures::kUnknown : it->second;
  };
  sim::NodeTiming t;
  t.node = "image";
  t.clock = "image SysTick under qemu-system-arm -icount shift=0: 1 ns = 1 instruction, resolution 40";
  t.mode = "pil";
  t.unit = "instructions";
  t.info = {{"board", board}};
  t.safe_periods = v("pil_node_safe");
  for (int i = 0; i < fw::app::kPhaseCount; ++i) {
    const std::string p = std::string("pil_phase_") + sim::phase_name(i) + "_";
    sim::PhaseFigures& f = t.phase[i];
    f.count = v(p + "count");
    f.min = v(p + "min");
    f.max = v(p + "max");
    f.mean = v(p + "mean");
    f.p99_upper = v(p + "p99");
  }
  t.counters = {{"periods", v("pil_node_periods")},         {"free_run_ticks", v("pil_node_free_run")},
                {"frames_sent", v("pil_node_frames_sent")}, {"send_failures", v("pil_node_send_failures")},
                {"uart_rx_bytes", v("pil_uart_rx_bytes")},  {"uart_tx_bytes", v("pil_uart_tx_bytes")},
                {"uart_overruns", v("pil_uart_overruns")},  {"slcan_rejected_lines", v("pil_uart_rejected")}};
  sim::TimingReport rep;
  rep.add_node(std::move(t));
  std::string err;
  if (!sim::write_file_atomic(path, rep.text(), &err)) std::fprintf(stderr, "can_hil: %s\n", err.c_str());
}
}  // namespace

/// --bus pil: the flash image under qemu-system-arm (-icount shift=0), its UART0 wired to a
/// serial port of the CAN VM, where the kernel's slcan line discipline makes it a CAN
/// interface; the plant runs unchanged on that interface inside the VM (the node is external:
/// the image). Start order: the arm QEMU first, as a client that reconnects until the VM's
/// socket server exists (VM_SLCAN_SOCK); then the VM. Both are bounded (QEMU_TIMEOUT, the VM's
/// own phases); the image ends at the plant's end-of-run SYNC and prints its figures.
KvFile run_pil(const CanArgs& a, const std::string& self_exe) {
  KvFile kv;
  const std::string image = a.image.empty() ? default_image(a) : a.image;
  if (!fs::exists(image)) {
    kv.headline = "no flash image " + image + " (cmake --preset " + std::string(a.scalar == "fixed" ? "cortex-m3" : "cortex-m4f") +
                  " && cmake --build --preset " + (a.scalar == "fixed" ? "cortex-m3" : "cortex-m4f") + ")";
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  if (std::string(SIM_SLCAN_GUEST).empty()) {
    kv.headline = "--bus pil needs the static slcan_guest, which a sanitizer build does not have";
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  const std::string board = a.scalar == "fixed" ? "mps2-an385" : "mps2-an386";
  const std::string sock = "/tmp/hil-pil-" + std::to_string(::getpid()) + ".sock";  // < 108 bytes (sun_path)
  fs::remove(sock);
  ::setenv("VM_SLCAN_SOCK", sock.c_str(), 1);
  process::install_stop_handlers();
  const std::string image_log = a.out + "/image.log";
  std::vector<std::string> qemu = {std::string(SIM_SOURCE_DIR) + "/toolchain/qemu-pil.sh", board, image,
                                   "socket,path=" + sock + ",reconnect=1"};
  std::string err;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t q = process::spawn(qemu, image_log, a.out + "/image.stderr", &err);
  if (q <= 0) {
    ::unsetenv("VM_SLCAN_SOCK");
    kv.headline = "cannot start the image under QEMU: " + err;
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  // The PIL fault: the image dies (SIGTERM to its emulator: no last frame, no report) and a
  // fresh one starts on the same line, as a node reset would; the plant must report the node
  // lost and zero its actuators, and the new image must rejoin at the next SYNC.
  pid_t q_last = q;
  std::thread restarter;
  if (!a.pil_restart.empty()) {
    const double kill_p = std::strtod(a.pil_restart.c_str(), nullptr);
    const double down_s = std::strtod(a.pil_restart.substr(a.pil_restart.find(':') + 1).c_str(), nullptr);
    restarter = std::thread([&, kill_p, down_s] {
      auto sleep_s = [](double s) {
        for (double t = 0; t < s && process::stop_requested() == 0; t += 0.05)
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
      };
      // The image's progress lines (QEMU's stderr) say how many periods it has served; the
      // wait is bounded by the run itself (the VM's own bounds, then QEMU_TIMEOUT).
      const std::string progress = a.out + "/image.stderr";
      for (;;) {
        siginfo_t si{};
        if (process::stop_requested() != 0) return;
        if (::waitid(P_PID, static_cast<id_t>(q), &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid == q)
          return;  // the image ended by itself (left for the final wait to reap)
        std::istringstream in(slurp(progress));
        double served = 0;
        for (std::string l; std::getline(in, l);)
          if (l.rfind("PIL progress periods ", 0) == 0) served = std::strtod(l.c_str() + 21, nullptr);
        if (served >= kill_p) break;
        sleep_s(0.05);
      }
      ::kill(q, SIGTERM);
      kv.values["pil_killed_rc"] = process::wait_for(q, 10.0);
      kv.values["pil_killed_at_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      sleep_s(down_s);
      if (process::stop_requested() != 0) return;
      std::string e;
      q_last = process::spawn(qemu, a.out + "/image-restart.log", a.out + "/image-restart.stderr", &e);
      kv.values["pil_restarted_at_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
  }
  // The guest runs the plant alone on the slcan interface the guest init reports.
  CanArgs g = a;
  g.bus = "vm";
  g.out = "/out/run";
  g.plots = false;
  g.external_node = true;
  g.image.clear();
  std::string line = "exec can_hil run";
  for (const auto& w : g.to_argv()) line += " " + sh_quote(w);
  line += " --bus \"vcan:$PIL_CAN_IF\"";
  const std::string tmp = a.out + "/.vm";
  fs::remove_all(tmp);
  const bool ok = run_in_vm({{"sh", "-c", line}}, tmp, self_exe, &err, {SIM_SLCAN_GUEST});
  ::unsetenv("VM_SLCAN_SOCK");
  if (restarter.joinable()) restarter.join();
  const int rq = process::wait_for(q_last, 30.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  collect_vm_outputs(tmp, a.out);
  const double killed_at = kv.values.count("pil_killed_at_s") ? kv.values["pil_killed_at_s"] : -1;
  const double restarted_at = kv.values.count("pil_restarted_at_s") ? kv.values["pil_restarted_at_s"] : -1;
  const double killed_rc = kv.values.count("pil_killed_rc") ? kv.values["pil_killed_rc"] : 0;
  kv.load(a.out + "/summary_can.txt");
  // QEMU's semihosting console is its stderr; both files are read (of the image that ran to
  // the end: the restarted one after a PIL restart fault).
  const std::string last = a.pil_restart.empty() ? "/image" : "/image-restart";
  parse_image_report(slurp(a.out + last + ".log") + "\n" + slurp(a.out + last + ".stderr"), kv);
  if (!a.pil_restart.empty()) {
    kv.values["pil_killed_at_s"] = killed_at;
    kv.values["pil_restarted_at_s"] = restarted_at;
    kv.values["pil_killed_rc"] = killed_rc;
  }
  write_image_timing(a.out + "/timing.json", kv, board);
  kv.text["pil_image"] = image;
  kv.text["pil_board"] = board;
  kv.values["pil_wall_s"] = wall;
  kv.values["pil_image_rc"] = rq;
  kv.values.erase("bus_vcan");
  kv.values["bus_pil"] = 1;
  if (!kv.values.count("pil_node_periods")) {
    kv.ok = false;
    if (kv.headline.empty() || ok) kv.headline = "the image printed no end report (image.log, image.stderr)";
  }
  if (!ok) {
    kv.ok = false;
    if (kv.headline.empty()) kv.headline = "PIL VM run failed: " + err;
  }
  if (rq != 0) kv.ok = false;
  kv.save(a.out + "/summary_can.txt");
  return kv;
}

namespace {
double mono_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Waits (at most timeout_s; a stop signal ends the wait) for the child `pid` to stop itself
/// at its kill point (SIGSTOP, --stop-at-period), then SIGKILLs and reaps it. Returns its
/// status as process::wait_for does (128 + 9 after the kill); *killed_at is the
/// CLOCK_MONOTONIC time of the kill, or -1 when the child ended before its kill point.
int kill_at_stop(pid_t pid, double timeout_s, double* killed_at) {
  *killed_at = -1.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int st = 0;
    const pid_t r = ::waitpid(pid, &st, WNOHANG | WUNTRACED);
    if (r == pid && WIFSTOPPED(st)) {
      ::kill(pid, SIGKILL);
      *killed_at = mono_now();
      while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
      return WIFSIGNALED(st) ? 128 + WTERMSIG(st) : WEXITSTATUS(st);
    }
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    if (r < 0 && errno != EINTR) return process::kNotStarted;
    const bool late = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s;
    if (process::stop_requested() != 0 || late) {
      ::kill(pid, SIGKILL);  // a stopped child takes no SIGTERM
      while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
      return late ? process::kTimedOut : process::kInterrupted;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

/// A restarted node's node.csv after the killed node's rows (node.0.csv: every complete row
/// it wrote before the kill), so the merge sees both; written whole or not at all.
void join_node_csv(const std::string& dir) {
  std::ifstream a(dir + "/node.0.csv"), b(dir + "/node.csv");
  std::string head, line;
  if (!std::getline(a, head)) return;
  const auto width = std::count(head.begin(), head.end(), ',');
  std::ofstream o(dir + "/node.csv.tmp");
  o << head << '\n';
  const std::string all = slurp(dir + "/node.0.csv");
  std::istringstream in(all.substr(head.size() + 1));
  while (std::getline(in, line))
    if (!in.eof() && std::count(line.begin(), line.end(), ',') == width) o << line << '\n';  // the torn last one is not
  if (std::getline(b, line) && line == head)
    while (std::getline(b, line)) o << line << '\n';
  o.close();
  if (o) fs::rename(dir + "/node.csv.tmp", dir + "/node.csv");
  else fs::remove(dir + "/node.csv.tmp");
}

/// a.bus, with "auto" resolved (and the choice printed, with its reason).
std::string resolved_bus(const CanArgs& a) {
  if (a.bus != "auto") return a.bus;
  std::string why;
  const std::string bus = resolve_auto(a.ifname, &why);
  std::printf("hil: --bus auto -> %s (%s)\n", bus.c_str(), why.c_str());
  std::fflush(stdout);
  return bus;
}

/// run_vm.sh's vm-accel.txt into kv: accel and reason as text (vm_accel, vm_reason), every
/// other line that starts with a number as vm_<key> (vm_smp, vm_boot_s, ...). false when the
/// file is missing.
bool read_vm_accel(const std::string& path, KvFile& kv) {
  std::ifstream acc(path);
  if (!acc) return false;
  for (std::string line; std::getline(acc, line);) {
    const std::size_t sp = line.find(' ');
    if (sp == std::string::npos) continue;
    const std::string k = line.substr(0, sp), v = line.substr(sp + 1);
    if (k == "accel" || k == "reason") {
      kv.text["vm_" + k] = v;
    } else {
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end != v.c_str()) kv.values["vm_" + k] = d;
    }
  }
  return true;
}

/// The guest's command line for a run of `a` on the VM's vcan0, its outputs in `guest_out`.
std::vector<std::string> guest_run_command(const CanArgs& a, const std::string& guest_out) {
  CanArgs g = a;
  g.bus = "vcan:vcan0";
  g.ifname = "vcan0";
  g.out = guest_out;
  g.plots = false;
  std::vector<std::string> cmd = {"can_hil", "run"};
  for (const auto& w : g.to_argv()) cmd.push_back(w);
  cmd.insert(cmd.end(), {"--bus", "vcan:vcan0"});
  return cmd;
}
}  // namespace

KvFile run(const CanArgs& a0, const std::string& self_exe) {
  CanArgs a = a0;
  KvFile kv;
  const CanScenario* sc = find_can_scenario(a.scenario);
  if (sc == nullptr) {
    kv.headline = "no CAN backend for scenario " + a.scenario;
    fs::create_directories(a.out);
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  fs::create_directories(a.out);
  const std::string bus = resolved_bus(a);
  if (bus == "pil") return run_pil(a, self_exe);
  if (bus == "vm") {
    const std::vector<std::string> cmd = guest_run_command(a, "/out/run");
    std::string err;
    const std::string tmp = a.out + "/.vm";
    fs::remove_all(tmp);
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = run_in_vm({cmd}, tmp, self_exe, &err);
    const double vm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    collect_vm_outputs(tmp, a.out);
    kv.load(a.out + "/summary_can.txt");
    kv.values["vm_wall_s"] = vm_s;
    // Which accelerator ran the VM and why (run_vm.sh's boot watchdog), for summary.json.
    if (read_vm_accel(a.out + "/vm-accel.txt", kv)) {
      std::printf("hil: VM accelerator %s (%s)\n", kv.text["vm_accel"].c_str(), kv.text["vm_reason"].c_str());
      std::fflush(stdout);
    }
    kv.values.erase("bus_vcan");
    kv.values["bus_vm"] = 1;
    if (!ok && kv.headline.empty()) kv.headline = "VM run failed: " + err;
    if (!ok) kv.ok = false;
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  if (bus.rfind("vcan:", 0) != 0) {
    kv.headline = "unknown --bus " + bus;
    return kv;
  }
  a.ifname = bus.substr(5);
  if (!hal::linux_can::SocketCan::is_can_interface(a.ifname)) {
    kv.headline = "no CAN interface " + a.ifname + " (sim_host/can/vcan-up.sh " + a.ifname + ")";
    return kv;
  }
  // Every output of this run is written anew or absent: nothing of an earlier run survives.
  for (const char* f : {"result.txt", "node_result.txt", "trace.csv", "plant.csv", "node.csv", "can.log", "timing.json",
                        "plant.stderr", "node.stderr", "node.0.csv", "node.0.stderr"})
    fs::remove(a.out + "/" + f);
  process::install_stop_handlers();
  // On a terminal the plant redraws its progress line there (its stderr is a file).
  if (::isatty(STDERR_FILENO) != 0) ::setenv("SIM_PROGRESS", "tty:/dev/tty", 0);
  // A process fault: the victim stops itself at period kill_p (--stop-at-period) and is
  // SIGKILLed there; a node restart starts a fresh node down_s seconds after the kill.
  const bool plant_victim = a.plant_kill >= 0;
  long kill_p = plant_victim ? a.plant_kill : a.node_kill;
  double down_s = -1.0;
  if (!a.node_restart.empty()) {
    kill_p = std::strtol(a.node_restart.c_str(), nullptr, 10);
    down_s = std::strtod(a.node_restart.c_str() + a.node_restart.find(':') + 1, nullptr);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto argv_of = [&](const char* role, long stop_at) {
    CanArgs c = a;
    c.node_kill = c.plant_kill = -1;
    c.node_restart.clear();
    c.stop_at = stop_at;
    std::vector<std::string> v = {self_exe, role};
    for (const auto& w : c.to_argv()) v.push_back(w);
    return v;
  };
  std::string spawn_err;
  // An external node (the flash image under PIL) is already on the bus: only the plant runs.
  const long node_stop = kill_p >= 0 && !plant_victim ? kill_p : -1;
  pid_t node = a.external_node ? 0 : process::spawn(argv_of("node", node_stop), {}, a.out + "/node.stderr", &spawn_err);
  const pid_t plant = (node > 0 || a.external_node)
                          ? process::spawn(argv_of("plant", plant_victim ? kill_p : -1), {}, a.out + "/plant.stderr", &spawn_err)
                          : -1;
  if ((node <= 0 && !a.external_node) || plant <= 0) {
    if (node > 0) process::wait_for(node, 0.0);  // kills and reaps the node started alone
    kv.headline = "cannot start the " + std::string(node > 0 ? "plant" : "node") + " process: " + spawn_err;
    kv.save(a.out + "/summary_can.txt");
    return kv;
  }
  int rp = -1, rn = 0;
  double killed_at = -1.0;
  if (kill_p >= 0) {
    const int rk = kill_at_stop(plant_victim ? plant : node, 1800.0, &killed_at);
    kv.values[plant_victim ? "plant_killed_rc" : "node_killed_rc"] = rk;
    kv.values[plant_victim ? "plant_killed_period" : "node_killed_period"] = killed_at >= 0 ? static_cast<double>(kill_p) : -1.0;
    kv.values["killed_mono_s"] = killed_at;
    if (plant_victim) {
      rp = rk;
      // The node, without SYNC, free-runs on its tick timeout (safe at its first free-run
      // tick); it is watched for 3 tick timeouts + 2 s, then ended (SIGTERM: its outputs are
      // written), unless it ended by itself.
      const int tick_ms = a.tick_timeout_ms > 0 ? a.tick_timeout_ms : (a.realtime() ? 3 : 1000);
      rn = process::wait_for(node, 3e-3 * tick_ms + 2.0);
      kv.values["node_stopped_by_runner"] = rn == process::kTimedOut ? 1 : 0;
      if (rn == process::kTimedOut) rn = 0;
    } else {
      node = 0;
      if (killed_at < 0) rn = rk;  // the node ended before its kill point: its own status counts
      if (killed_at >= 0 && down_s >= 0) {
        for (double t = 0; t < down_s && process::stop_requested() == 0; t += 0.01)
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::error_code ec;
        fs::rename(a.out + "/node.csv", a.out + "/node.0.csv", ec);
        fs::rename(a.out + "/node.stderr", a.out + "/node.0.stderr", ec);
        if (process::stop_requested() == 0) {
          kv.values["node_restarted_mono_s"] = mono_now();
          node = process::spawn(argv_of("node", -1), {}, a.out + "/node.stderr", &spawn_err);
        }
      }
    }
  }
  if (!plant_victim) {
    rp = process::wait_for(plant, 1800.0);
    if (node > 0) rn = process::wait_for(node, rp == 0 ? 30.0 : 5.0);
  }
  kv.values["plant_rc"] = rp;
  kv.values["node_rc"] = rn;
  // A plant killed inside an ifdown window cannot bring the interface back up itself.
  if (std::string link_err; FaultSpec::parse(a.fault).ifdown.on() &&
                            !hal::linux_can::SocketCan::set_link(a.ifname, true, &link_err))
    std::fprintf(stderr, "can_hil: could not bring %s back up: %s\n", a.ifname.c_str(), link_err.c_str());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    // the runner's own figures above survive the plant's result.txt
    const auto mine = kv.values;
    kv.load(a.out + "/result.txt");
    for (const auto& [k, v] : mine) kv.values[k] = v;
  }
  KvFile nk;
  nk.load(a.out + "/node_result.txt");
  for (const auto& [k, v] : nk.values) kv.values[k] = v;
  if (plant_victim && killed_at >= 0 && kv.values.count("node_free_run_mono_s") && kv.values["node_free_run_period"] >= 0)
    kv.values["node_safe_after_kill_ms"] = 1e3 * (kv.values["node_free_run_mono_s"] - killed_at);
  std::string err;
  if (fs::exists(a.out + "/node.0.csv")) join_node_csv(a.out);
  const bool merged = merge_trace(a.out, *sc, a, &err);
  const double sim_s = kv.values.count("sim_time_s") ? kv.values["sim_time_s"] : 0.0;
  kv.values["wall_s"] = wall;
  kv.values["x_realtime"] = wall > 0 ? sim_s / wall : 0.0;
  if (merged && !err.empty()) kv.text["trace_note"] = err;
  if (rp != 0 || rn != 0 || !merged) {
    kv.ok = false;
    std::string what = "CAN run failed";
    if (plant_victim && killed_at >= 0) what = "plant killed (SIGKILL) at period " + std::to_string(kill_p);
    kv.headline = what + " (plant rc " + std::to_string(rp) + ", node rc " + std::to_string(rn) + (err.empty() ? "" : ", " + err) +
                  "): " + slurp(a.out + "/plant.stderr").substr(0, 300) + slurp(a.out + "/node.stderr").substr(0, 300);
  }
  kv.values["bus_vcan"] = 1;
  kv.save(a.out + "/summary_can.txt");
  return kv;
}

std::vector<KvFile> run_batch(const CanArgs& a, const std::vector<std::string>& scenarios, const std::string& self_exe) {
  std::vector<KvFile> out(scenarios.size());
  fs::create_directories(a.out);
  const std::string bus = resolved_bus(a);
  if (bus != "vm") {  // native vcan: one run after the other on the same interface
    for (std::size_t i = 0; i < scenarios.size() && process::stop_requested() == 0; ++i) {
      CanArgs s = a;
      s.scenario = scenarios[i];
      s.bus = bus;
      s.out = a.out + "/" + scenarios[i];
      out[i] = run(s, self_exe);
    }
    return out;
  }
  // One VM boot, the guest runs the scenarios one after the other on vcan0, each into
  // /out/<scenario>, which unpacks into a.out/.vm/<scenario>.
  // After each run the same VM measures the raw round trip of that system's period frames
  // (can_hil rtt: no plant, node, codec or logs), the floor its lockstep period stands on.
  std::vector<std::vector<std::string>> cmds;
  for (const auto& name : scenarios) {
    CanArgs g = a;
    g.scenario = name;
    cmds.push_back(guest_run_command(g, "/out/" + name));
    if (const CanScenario* sc = find_can_scenario(name); sc != nullptr)
      cmds.push_back({"can_hil", "rtt", "--if", "vcan0", "--system", sc->system, "--periods", "1000", "--out",
                      "/out/" + name + "/rtt.txt"});
  }
  const std::string tmp = a.out + "/.vm";
  fs::remove_all(tmp);
  std::string err;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = run_in_vm(cmds, tmp, self_exe, &err);
  const double vm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  KvFile accel;
  read_vm_accel(tmp + "/vm-accel.txt", accel);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const std::string dst = a.out + "/" + scenarios[i];
    fs::remove_all(dst);
    fs::create_directories(dst);
    if (fs::exists(tmp + "/" + scenarios[i])) {
      for (const auto& e : fs::directory_iterator(tmp + "/" + scenarios[i]))
        fs::copy(e.path(), dst + "/" + e.path().filename().string(), fs::copy_options::overwrite_existing | fs::copy_options::recursive);
    }
    for (const char* f : {"guest.log", "vm-accel.txt", "vm.log"})
      if (fs::exists(tmp + "/" + f)) fs::copy_file(tmp + "/" + f, dst + "/" + f, fs::copy_options::overwrite_existing);
    KvFile& kv = out[i];
    if (!kv.load(dst + "/summary_can.txt")) kv.headline = "no result from the VM" + (err.empty() ? "" : ": " + err.substr(0, 300));
    {
      std::ifstream rt(dst + "/rtt.txt");
      for (std::string line; std::getline(rt, line);) {
        const std::size_t sp = line.find(' ');
        if (sp == std::string::npos) continue;
        char* end = nullptr;
        const double v = std::strtod(line.c_str() + sp + 1, &end);
        if (end != line.c_str() + sp + 1 && *end == '\0') kv.values[line.substr(0, sp)] = v;
      }
    }
    kv.values["vm_wall_s"] = vm_s;
    for (const auto& [k, v] : accel.text) kv.text[k] = v;
    for (const auto& [k, v] : accel.values) kv.values[k] = v;
    kv.values.erase("bus_vcan");
    kv.values["bus_vm"] = 1;
    if (!ok) kv.ok = false;
    kv.save(dst + "/summary_can.txt");
  }
  if (fs::exists(tmp + "/vm-console.txt")) fs::copy_file(tmp + "/vm-console.txt", a.out + "/vm-console.txt", fs::copy_options::overwrite_existing);
  fs::remove_all(tmp);
  return out;
}

std::string sh_quote(const std::string& w) {
  std::string q = "'";
  for (char ch : w) {
    if (ch == '\'') q += "'\\''";
    else q += ch;
  }
  return q + "'";
}

bool run_in_vm(const std::vector<std::vector<std::string>>& guest_cmds, const std::string& out_dir,
               const std::string& self_exe, std::string* err, const std::vector<std::string>& extra_payload) {
  fs::create_directories(out_dir);
  const std::string script = out_dir + "/guest.sh";
  {
    std::ofstream s(script);
    // The plant's progress lines go to the guest console, which run_vm.sh reads live.
    s << "set -u\nrc=0\nexport SIM_PROGRESS=lines:/dev/ttyS0\n";
    if (const char* p = std::getenv("SIM_PROFILE"); p != nullptr && p[0] == '1') s << "export SIM_PROFILE=1\n";
    for (std::size_t i = 0; i < guest_cmds.size(); ++i) {
      for (const auto& w : guest_cmds[i]) s << sh_quote(w) << ' ';
      s << "|| rc=1\n";
    }
    s << "exit $rc\n";
  }
  // run_vm.sh prints its progress (accelerator, boot, what it waits for) on stderr as it goes
  // and keeps a copy in OUT/vm.log. Its own phases are bounded (docs/can.md, "Accelerator");
  // the backstop here is VM_TIMEOUT plus the boot, ready and kernel-cache bounds.
  const char* vt = std::getenv("VM_TIMEOUT");
  const double backstop_s = (vt != nullptr ? std::strtod(vt, nullptr) : 900.0) + 1200.0;
  std::vector<std::string> argv = {std::string(SIM_SOURCE_DIR) + "/sim_host/vm/run_vm.sh", SIM_VM_CACHE, out_dir, script,
                                   self_exe};
  argv.insert(argv.end(), extra_payload.begin(), extra_payload.end());
  const int rc = process::run(argv, backstop_s);
  if (rc != 0 && err) *err = "run_vm.sh failed (" + std::to_string(rc) + "): " + slurp(out_dir + "/vm.log");
  return rc == 0;
}

}  // namespace sim::can
