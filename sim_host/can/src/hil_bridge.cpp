#include "sim/can/hil_bridge.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>
#include <algorithm>

#include "sim/can/runtime.hpp"
#include "sim/can/systems.hpp"
#include "sim/process.hpp"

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

/// Byte comparison of the two traces, line by line. Columns that are nan in every row of the
/// CAN trace (quantities a run cannot reproduce across the process split, e.g. the node's
/// internals when the node is a flash image) are excluded and listed in `skipped`. Returns 0 if identical, else the 1-based line of
/// the first difference (-1: a file is missing or the headers differ).
long first_difference(const std::string& a, const std::string& b, std::string& skipped) {
  std::ifstream fa(a), fb(b);
  if (!fa || !fb) return -1;
  std::vector<std::vector<std::string>> ra, rb;
  std::string l;
  while (std::getline(fa, l)) ra.push_back(split(l));
  while (std::getline(fb, l)) rb.push_back(split(l));
  if (ra.empty() || rb.empty() || ra[0] != rb[0]) return -1;
  const std::size_t nc = ra[0].size();
  std::vector<bool> skip(nc, ra.size() > 1);
  for (std::size_t i = 1; i < ra.size(); ++i)
    for (std::size_t c = 0; c < nc && c < ra[i].size(); ++c)
      if (ra[i][c] != "nan") skip[c] = false;
  for (std::size_t c = 0; c < nc; ++c)
    if (skip[c]) skipped += (skipped.empty() ? "" : ",") + ra[0][c];
  const std::size_t n = std::max(ra.size(), rb.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (i >= ra.size() || i >= rb.size() || ra[i].size() != rb[i].size()) return static_cast<long>(i + 1);
    for (std::size_t c = 0; c < ra[i].size(); ++c)
      if (!skip[c] && ra[i][c] != rb[i][c]) return static_cast<long>(i + 1);
  }
  return 0;
}
/// Largest |a - b| over the rows and the columns both traces fill with numbers (nan columns,
/// the node's internals in a PIL trace, skipped); `where` names its column and row.
double max_difference(const std::string& a, const std::string& b, std::string& where) {
  Table ta, tb;
  std::string err, note;
  if (!load_table(a, ta, &err, &note) || !load_table(b, tb, &err, &note)) {
    where = err;
    return std::nan("");
  }
  double worst = 0.0;
  const std::size_t n = std::min(ta.rows.size(), tb.rows.size());
  for (std::size_t c = 0; c < ta.cols.size(); ++c) {
    const int cb = tb.col(ta.cols[c]);
    if (cb < 0) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = std::strtod(ta.rows[i][c].c_str(), nullptr);
      const double y = std::strtod(tb.rows[i][static_cast<std::size_t>(cb)].c_str(), nullptr);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      if (std::fabs(x - y) > worst) {
        worst = std::fabs(x - y);
        where = ta.cols[c] + " row " + std::to_string(i + 1);
      }
    }
  }
  return worst;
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
  // can_hil runs both processes (natively or in the VM) and merges the trace. Its own waits
  // are bounded (plant 1800 s, the VM by run_vm.sh); this is the backstop.
  std::vector<std::string> argv = {SIM_CAN_HIL_EXE, "run"};
  for (const auto& w : a.to_argv()) argv.push_back(w);
  argv.insert(argv.end(), {"--bus", a.bus});
  argv.insert(argv.end(), o.can_options.begin(), o.can_options.end());
  fs::create_directories(a.out);
  fs::remove(a.out + "/summary_can.txt");
  std::string err;
  process::install_stop_handlers();  // a stop signal is passed on to can_hil (SIGTERM), which stops its children
  const int rc = process::run(argv, 4 * 3600.0, {}, {}, &err);
  KvFile kv;
  if (!kv.load(a.out + "/summary_can.txt")) kv.headline = "can_hil run failed (" + std::to_string(rc) + (err.empty() ? "" : ": " + err) + ")";
  sim::hil::RunResult r;
  if (kv.headline.rfind("no CAN backend", 0) == 0) {
    // e.g. uuv-sweep (an analysis of several runs): stays in-process, and says so
    sim::hil::RunOptions io = o;
    io.bus = "inproc";
    r = s.run(io);
    r.headline = "(in-process: no CAN backend) " + r.headline;
    return r;
  }
  r.ok = kv.ok;
  r.headline = kv.headline;
  r.metrics = kv.values;
  r.info = kv.text;
  if (process::stop_requested() != 0) {
    r.ok = false;
    r.headline = "interrupted (signal " + std::to_string(process::stop_requested()) + "): " + r.headline;
  }
  if (!r.ok) return r;

  // The same scenario in-process: scenario.json, the reference trace and the headline. Under
  // PIL the reference has the image's scalar (float on the M4F image, fixed on the M3 one).
  const bool pil = a.bus == "pil";
  sim::hil::RunOptions io = o;
  if (pil && io.scalar != "fixed") io.scalar = "float";
  io.bus = "inproc";
  io.fault.clear();
  io.mode = "lockstep";
  io.plots = false;
  io.out_dir = o.out_dir + "/inproc";
  fs::create_directories(io.out_dir);
  const sim::hil::RunResult ri = s.run(io);
  if (fs::exists(io.out_dir + "/scenario.json"))
    fs::copy_file(io.out_dir + "/scenario.json", o.out_dir + "/scenario.json", fs::copy_options::overwrite_existing);
  std::string skipped;
  const long diff = first_difference(o.out_dir + "/trace.csv", io.out_dir + "/trace.csv", skipped);
  r.metrics["trace_identical"] = diff == 0 ? 1.0 : 0.0;
  r.metrics["trace_first_difference_line"] = static_cast<double>(diff);
  const bool clean = o.fault.empty() && o.mode == "lockstep";
  char buf[512];
  if (pil) {
    // The image computes with its own libm and FMA (float) or the same integers (fixed): the
    // differences are reported here, and gated with stated tolerances by tests/hil/pil_suite.py.
    std::string where;
    const double d = max_difference(o.out_dir + "/trace.csv", io.out_dir + "/trace.csv", where);
    const double safe = kv.values.count("pil_node_safe") ? kv.values.at("pil_node_safe") : -1;
    const double missed = kv.values.count("missed_periods") ? kv.values.at("missed_periods") : -1;
    r.metrics["pil_max_abs_diff_vs_inproc"] = d;
    r.ok = safe == 0.0 && missed == 0.0;
    std::snprintf(buf, sizeof buf,
                  "processor in the loop (%s image): %.0f periods, safe %.0f, missed %.0f, worst step %.0f instructions; "
                  "vs in-process %s: max |d| %.3g (%s); in-process: ",
                  kv.text.count("pil_board") ? kv.text.at("pil_board").c_str() : "?",
                  kv.values.count("pil_node_periods") ? kv.values.at("pil_node_periods") : -1.0, safe, missed,
                  kv.values.count("pil_phase_step_max") ? kv.values.at("pil_phase_step_max") : -1.0, io.scalar.c_str(), d,
                  where.c_str());
    r.headline = buf + ri.headline;
  } else if (clean) {
    r.ok = ri.ok && diff == 0;
    for (const auto& [k, v] : ri.metrics) r.metrics.emplace(k, v);
    std::snprintf(buf, sizeof buf, " [CAN trace %s inproc%s%s]", diff == 0 ? "==" : "!=",
                  diff == 0 ? "" : (", first difference line " + std::to_string(diff)).c_str(),
                  skipped.empty() ? "" : (", not over CAN: " + skipped).c_str());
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
    if (process::run({SIM_PYTHON, script, o.out_dir}, 600.0, "/dev/null", "/dev/null") != 0)
      std::fprintf(stderr, "hil: plot script %s failed on the CAN trace\n", script.c_str());
  }
  return r;
}

}  // namespace sim::can
