#include "sim/can/hil_bridge.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/can/runtime.hpp"
#include "sim/can/systems.hpp"

#ifndef SIM_CAN_HIL_EXE
#define SIM_CAN_HIL_EXE "can_hil"
#endif
#ifndef SIM_SOURCE_DIR
#define SIM_SOURCE_DIR "."
#endif
#ifndef SIM_PYTHON
#define SIM_PYTHON "/usr/bin/python3"
#endif

namespace sim::can {

namespace fs = std::filesystem;

namespace {
/// 0 if identical, else the 1-based line of the first difference (-1: a file is missing).
long first_difference(const std::string& a, const std::string& b) {
  std::ifstream fa(a), fb(b);
  if (!fa || !fb) return -1;
  std::string la, lb;
  long line = 0;
  for (;;) {
    ++line;
    const bool ea = !std::getline(fa, la), eb = !std::getline(fb, lb);
    if (ea && eb) return 0;
    if (ea != eb || la != lb) return line;
  }
}
}  // namespace

sim::hil::RunResult run_hil(const sim::hil::Scenario& s, const sim::hil::RunOptions& o) {
  CanArgs a;
  a.scenario = s.name;
  a.out = o.out_dir;
  a.bus = o.bus;
  if (a.bus.rfind("vcan:", 0) == 0) a.ifname = a.bus.substr(5);
  a.mode = o.mode;
  a.scalar = o.scalar;
  a.fault = o.fault;
  a.duration = o.duration_s;
  a.plots = false;
  a.extra = o.extra;
  // can_hil runs both processes (natively or in the VM) and merges the trace.
  std::string cmd = std::string("'") + SIM_CAN_HIL_EXE + "' run";
  for (const auto& w : a.to_argv()) cmd += " '" + w + "'";
  cmd += " --bus '" + a.bus + "'";
  fs::create_directories(a.out);
  fs::remove(a.out + "/summary_can.txt");
  const int rc = std::system(cmd.c_str());
  KvFile kv;
  if (!kv.load(a.out + "/summary_can.txt")) kv.headline = "can_hil run failed (" + std::to_string(rc) + ")";
  sim::hil::RunResult r;
  r.ok = kv.ok;
  r.headline = kv.headline;
  r.metrics = kv.values;
  if (!kv.ok) return r;

  // The same scenario in-process: scenario.json, the reference trace and the headline.
  sim::hil::RunOptions io = o;
  io.bus = "inproc";
  io.fault.clear();
  io.mode = "lockstep";
  io.plots = false;
  io.out_dir = o.out_dir + "/inproc";
  fs::create_directories(io.out_dir);
  const sim::hil::RunResult ri = s.run(io);
  if (fs::exists(io.out_dir + "/scenario.json"))
    fs::copy_file(io.out_dir + "/scenario.json", o.out_dir + "/scenario.json", fs::copy_options::overwrite_existing);
  const long diff = first_difference(o.out_dir + "/trace.csv", io.out_dir + "/trace.csv");
  r.metrics["trace_identical"] = diff == 0 ? 1.0 : 0.0;
  r.metrics["trace_first_difference_line"] = static_cast<double>(diff);
  const bool clean = o.fault.empty() && o.mode == "lockstep";
  char buf[256];
  if (clean) {
    r.ok = ri.ok && diff == 0;
    for (const auto& [k, v] : ri.metrics) r.metrics.emplace(k, v);
    std::snprintf(buf, sizeof buf, " [CAN trace %s inproc%s]", diff == 0 ? "==" : "!=",
                  diff == 0 ? "" : (", first difference line " + std::to_string(diff)).c_str());
    r.headline = ri.headline + buf;
  } else {
    const double bad = kv.values.count("bad_commands") ? kv.values.at("bad_commands") : -1;
    const double safe = kv.values.count("node_safe_periods") ? kv.values.at("node_safe_periods") : -1;
    r.ok = bad == 0.0;
    std::snprintf(buf, sizeof buf, "%s%s: safe periods %.0f, invalid commands on the bus %.0f, missed %.0f; in-process: ",
                  o.mode.c_str(), o.fault.empty() ? "" : (" fault " + o.fault).c_str(), safe, bad,
                  kv.values.count("missed_periods") ? kv.values.at("missed_periods") : -1.0);
    r.headline = buf + ri.headline;
  }
  // Plots from the merged trace, on the host (the VM has no python).
  const std::string script = std::string(SIM_SOURCE_DIR) + "/sim_host/plots/plot_" + s.system + ".py";
  if (o.plots && fs::exists(script) && fs::exists(SIM_PYTHON)) {
    const std::string plot = std::string(SIM_PYTHON) + " '" + script + "' '" + o.out_dir + "' >/dev/null 2>&1";
    if (std::system(plot.c_str()) != 0) std::fprintf(stderr, "hil: plot script %s failed on the CAN trace\n", script.c_str());
  }
  return r;
}

}  // namespace sim::can
