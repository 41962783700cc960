// hil demo: every scenario in-process at full length (the reference), the first seconds of one
// scenario per system over SocketCAN checked row for row against that reference, one
// processor-in-the-loop run when the flash image exists; the runs are child processes, at most
// `jobs` at a time, and never two VM runs at once. Then DIR/demo.json, the summary table and
// DIR/report.html (sim_host/plots/report.py).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_support.hpp"
#include "sim/json.hpp"
#include "sim/process.hpp"
#ifdef SIM_HAS_CAN
#include "hal/can/protocol.hpp"
#include "sim/can/text_files.hpp"
#endif

#ifndef SIM_SOURCE_DIR
#define SIM_SOURCE_DIR "."
#endif
#ifndef SIM_PYTHON
#define SIM_PYTHON "/usr/bin/python3"
#endif

namespace sim::hil {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string self_exe() {
  char b[4096];
  const ssize_t n = ::readlink("/proc/self/exe", b, sizeof b - 1);
  if (n <= 0) return "hil";
  b[n] = 0;
  return b;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> split_csv(const std::string& l) {
  std::vector<std::string> v;
  std::size_t p = 0;
  for (;;) {
    const std::size_t q = l.find(',', p);
    v.push_back(l.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) return v;
    p = q + 1;
  }
}

/// The first field (t) of the last row of a trace.csv: the simulated time the run reached.
double last_time(const std::string& trace) {
  std::ifstream f(trace, std::ios::ate | std::ios::binary);
  if (!f) return 0.0;
  const std::streamoff size = f.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 65536);
  f.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  f.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const std::size_t nl = tail.rfind('\n');
  const std::string last = nl == std::string::npos ? tail : tail.substr(nl + 1);
  char* end = nullptr;
  const double t = std::strtod(last.c_str(), &end);
  return end == last.c_str() ? 0.0 : t;
}

/// One child process of the demo.
struct Job {
  std::string label;            ///< what the progress lines call it
  std::vector<std::string> argv;
  std::string dir;              ///< its output directory
  std::string log;              ///< stdout (stderr beside it, .err)
  std::string vm_log;           ///< run_vm.sh's live log, for the progress line (VM jobs)
  bool vm = false;              ///< boots a VM: never at the same time as another VM job
  double expect_s = 5.0;        ///< expected wall time, for the ETA
  double timeout_s = 600.0;
  double sim_s = 0.0;           ///< simulated seconds it runs (progress, x real time)
  std::string trace;            ///< trace.csv whose last t is sim_s once it has run (in-process runs)
  pid_t pid = 0;
  Clock::time_point t0;
  double wall_s = 0.0;
  int rc = -1;
  bool done = false;
};

int exit_status(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

/// The `[PASS] name: headline (wall ...` line a `hil run` child prints, split.
bool parse_run_line(const std::string& log, bool& ok, std::string& headline) {
  std::istringstream in(log);
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("[PASS] ", 0) != 0 && l.rfind("[FAIL] ", 0) != 0) continue;
    ok = l[1] == 'P';
    const std::size_t c = l.find(": ");
    const std::size_t w = l.rfind(" (wall ");
    headline = c == std::string::npos ? l : l.substr(c + 2, (w == std::string::npos || w < c) ? std::string::npos : w - c - 2);
    return true;
  }
  return false;
}

std::string last_line(const std::string& path) {
  std::string s = slurp(path);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const std::size_t nl = s.rfind('\n');
  return nl == std::string::npos ? s : s.substr(nl + 1);
}

std::string mmss(double s) {
  char b[16];
  const int t = static_cast<int>(std::lround(std::max(0.0, s)));
  std::snprintf(b, sizeof b, "%d:%02d", t / 60, t % 60);
  return b;
}

/// Runs the jobs, at most `slots` at a time, a VM job only while no other VM job runs, in list
/// order otherwise. On a terminal one status line (running jobs, elapsed, ETA) is redrawn;
/// every finished job prints one line either way. A stop signal stops every child.
void run_jobs(std::vector<Job>& jobs, int slots) {
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  process::install_stop_handlers();
  const auto t_all = Clock::now();
  std::size_t finished = 0;
  auto last_draw = Clock::now() - std::chrono::seconds(1);
  bool drawn = false;
  auto clear_status = [&] {
    if (tty && drawn) std::printf("\r\033[K");
    drawn = false;
  };
  while (finished < jobs.size()) {
    int running = 0;
    bool vm_running = false;
    for (const auto& j : jobs)
      if (j.pid > 0 && !j.done) {
        ++running;
        vm_running = vm_running || j.vm;
      }
    for (auto& j : jobs) {
      if (running >= slots || process::stop_requested() != 0) break;
      if (j.pid != 0 || j.done || (j.vm && vm_running)) continue;
      fs::create_directories(fs::path(j.log).parent_path());
      std::string err;
      j.t0 = Clock::now();
      j.pid = process::spawn(j.argv, j.log, j.log + ".err", &err);
      if (j.pid <= 0) {
        j.done = true;
        j.rc = process::kNotStarted;
        ++finished;
        clear_status();
        std::printf("[FAIL] %s: not started: %s\n", j.label.c_str(), err.c_str());
        continue;
      }
      ++running;
      vm_running = vm_running || j.vm;
    }
    for (auto& j : jobs) {
      if (j.pid <= 0 || j.done) continue;
      int st = 0;
      const pid_t r = ::waitpid(j.pid, &st, WNOHANG);
      const bool over = since(j.t0) > j.timeout_s;
      if (r == j.pid || over || process::stop_requested() != 0) {
        if (r != j.pid) process::stop_child(j.pid);  // timed out or asked to stop: SIGTERM, then SIGKILL
        j.rc = r == j.pid ? exit_status(st) : (over ? process::kTimedOut : process::kInterrupted);
        j.wall_s = since(j.t0);
        j.done = true;
        ++finished;
        clear_status();
        if (!j.trace.empty()) j.sim_s = last_time(j.trace);
        char xr[64] = "";
        if (j.sim_s > 0 && j.wall_s > 0)
          std::snprintf(xr, sizeof xr, ", %.1f s simulated (%.2gx real time)", j.sim_s, j.sim_s / j.wall_s);
        std::printf("[%s] %-34s %6.1f s wall%s%s  [%zu/%zu, %s elapsed]\n", j.rc == 0 ? "done" : "FAIL", j.label.c_str(),
                    j.wall_s, xr, j.rc == 0 ? "" : (" (exit " + std::to_string(j.rc) + ", " + j.log + ")").c_str(),
                    finished, jobs.size(), mmss(since(t_all)).c_str());
        std::fflush(stdout);
      }
    }
    if (process::stop_requested() != 0) {
      for (auto& j : jobs)
        if (!j.done) {
          j.done = true;
          j.rc = process::kInterrupted;
          ++finished;
        }
      break;
    }
    if (tty && since(last_draw) >= 0.5 && finished < jobs.size()) {
      // ETA: the expected time of what has not run, the rest of what runs, over the slots.
      double left = 0;
      std::string now;
      for (const auto& j : jobs) {
        if (j.done) continue;
        if (j.pid <= 0) {
          left += j.expect_s;
          continue;
        }
        const double el = since(j.t0);
        left += std::max(0.0, j.expect_s - el);
        char b[160];
        std::string phase;
        if (!j.vm_log.empty()) {
          // While the guest runs, its plant's progress (simulated time, x real time, ETA);
          // before that, run_vm.sh's phase (boot, ready).
          const std::string prog = fs::path(j.vm_log).parent_path().string() + "/progress.txt";
          phase = fs::exists(prog) ? last_line(prog) : last_line(j.vm_log);
          if (phase.rfind("vm: ", 0) == 0) phase = phase.substr(4);
          if (phase.size() > 72) phase = phase.substr(0, 72) + "...";
        }
        std::snprintf(b, sizeof b, "%s %.0f s%s%s", j.label.c_str(), el, phase.empty() ? "" : ": ", phase.c_str());
        now += (now.empty() ? "" : " | ") + std::string(b);
      }
      std::string line = "[" + std::to_string(finished) + "/" + std::to_string(jobs.size()) + "] " + mmss(since(t_all)) +
                         " ETA " + mmss(left / slots) + "  " + now;
      if (line.size() > 160) line = line.substr(0, 157) + "...";
      std::printf("\r\033[K%s", line.c_str());
      std::fflush(stdout);
      drawn = true;
      last_draw = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  clear_status();
  std::fflush(stdout);
}

/// CAN window against the in-process reference: the CAN trace's rows must equal the first rows
/// of the in-process trace byte for byte, except the columns listed in `not_over_can` where the
/// CAN trace is nan in every row (quantities that need both processes' state; they must be real
/// in-process, else nothing would be compared there).
struct PrefixCheck {
  bool identical = false;
  long rows = 0;
  long first_difference = -1;  ///< 1-based line, 0 when identical, -1 when a file is unusable
  std::string skipped;
  std::string note;
};

PrefixCheck compare_prefix(const std::string& can_trace, const std::string& ref_trace, const std::set<std::string>& not_over_can) {
  PrefixCheck r;
  std::ifstream fa(can_trace), fb(ref_trace);
  std::string la, lb;
  if (!fa || !fb || !std::getline(fa, la) || !std::getline(fb, lb)) {
    r.note = "a trace is missing";
    return r;
  }
  if (la != lb) {
    r.first_difference = 1;
    r.note = "headers differ";
    return r;
  }
  const auto head = split_csv(la);
  std::vector<std::vector<std::string>> ca, cb;
  while (std::getline(fa, la)) {
    ca.push_back(split_csv(la));
    if (!std::getline(fb, lb)) break;
    cb.push_back(split_csv(lb));
  }
  r.rows = static_cast<long>(ca.size());
  if (ca.empty() || cb.size() != ca.size()) {
    r.first_difference = static_cast<long>(cb.size()) + 2;
    r.note = ca.empty() ? "the CAN trace has no rows" : "the in-process trace is shorter than the CAN window";
    return r;
  }
  std::vector<bool> skip(head.size(), false);
  for (std::size_t c = 0; c < head.size(); ++c) {
    if (!not_over_can.count(head[c])) continue;
    bool all_nan = true, ref_real = false;
    for (std::size_t i = 0; i < ca.size(); ++i) {
      all_nan = all_nan && c < ca[i].size() && ca[i][c] == "nan";
      ref_real = ref_real || (c < cb[i].size() && cb[i][c] != "nan");
    }
    skip[c] = all_nan && ref_real;
    if (skip[c]) r.skipped += (r.skipped.empty() ? "" : ",") + head[c];
  }
  for (std::size_t i = 0; i < ca.size(); ++i) {
    bool same = ca[i].size() == cb[i].size();
    for (std::size_t c = 0; same && c < ca[i].size(); ++c) same = skip[c] || ca[i][c] == cb[i][c];
    if (!same) {
      r.first_difference = static_cast<long>(i) + 2;
      return r;
    }
  }
  r.first_difference = 0;
  r.identical = true;
  return r;
}

/// The table of a CSV file by column name (numbers), at most `max_rows` rows.
std::map<std::string, std::vector<double>> read_columns(const std::string& path, std::size_t max_rows) {
  std::map<std::string, std::vector<double>> cols;
  std::ifstream f(path);
  std::string l;
  if (!std::getline(f, l)) return cols;
  const auto head = split_csv(l);
  for (std::size_t n = 0; n < max_rows && std::getline(f, l); ++n) {
    const auto v = split_csv(l);
    for (std::size_t c = 0; c < head.size() && c < v.size(); ++c) cols[head[c]].push_back(std::strtod(v[c].c_str(), nullptr));
  }
  return cols;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return a.size() == b.size() && !a.empty() ? m : NAN;
}

struct RunRow {
  std::string scenario, system, scalar, dir;
  bool ok = false;
  std::string headline;
  double sim_s = 0, wall_s = 0;
};

std::string system_of(const Registry& reg, const std::string& name) {
  const Scenario* s = reg.find(name);
  return s == nullptr ? name.substr(0, name.find('-')) : s->system;
}

}  // namespace

int run_demo(const Registry& reg, const DemoOptions& d) {
  const RunOptions& o = d.run;
  const std::string out = o.out_dir;
  fs::create_directories(out);
  const std::string hil = self_exe();
  // One scenario per system runs over CAN and in float and fixed besides double.
  const std::vector<std::string> headline_scenarios = {"robot-vfc", "wing-u20", "uuv-track"};
  const std::vector<std::string> scalars = {"float", "fixed"};
  std::vector<Job> jobs;
#ifdef SIM_HAS_CAN
  const bool can = o.bus != "inproc";
  const std::string image = d.image.empty() ? std::string(SIM_SOURCE_DIR) + "/build/cortex-m4f/firmware/images/robot_node.elf" : d.image;
  const bool pil = can && d.pil && fs::exists(image);
  const double window = o.duration_s > 0 ? std::min(o.duration_s, d.can_window_s) : d.can_window_s;
  std::string can_list;
  for (const auto& s : headline_scenarios)
    if (reg.find(s)) can_list += (can_list.empty() ? "" : ",") + s;
  if (can && !can_list.empty()) {
    Job j;
    j.label = "CAN windows (" + std::to_string(static_cast<int>(headline_scenarios.size())) + " x " +
              [&] { char b[16]; std::snprintf(b, sizeof b, "%g s", window); return std::string(b); }() + ", " + o.bus + ")";
    j.dir = out + "/can";
    j.argv = {SIM_CAN_HIL_EXE, "batch", can_list, "--bus", o.bus, "--duration", std::to_string(window), "--out", j.dir};
    for (const auto& e : o.extra) j.argv.push_back("--" + e);
    j.log = j.dir + ".log";
    j.vm_log = j.dir + "/.vm/vm.log";
    j.vm = true;
    j.expect_s = 15.0 + 12.0 * window * 3;
    j.timeout_s = 1800.0;
    j.sim_s = window * 3;
    jobs.push_back(j);
  }
  if (pil) {
    Job j;
    j.label = "PIL robot-vfc (float, mps2-an386)";
    j.dir = out + "/pil";
    j.argv = {SIM_CAN_HIL_EXE, "run", "robot-vfc", "--bus", "pil", "--scalar", "float", "--duration", std::to_string(window),
              "--out", j.dir, "--no-plots", "--image", image};
    j.log = j.dir + ".log";
    j.vm_log = j.dir + "/.vm/vm.log";
    j.vm = true;
    j.expect_s = 20.0 + 15.0 * window;
    j.timeout_s = 1800.0;
    j.sim_s = window;
    jobs.push_back(j);
  }
#else
  const bool can = false;
  const double window = 0;
#endif
  auto inproc_job = [&](const std::string& name, const std::string& scalar) {
    Job j;
    j.label = name + " (inproc " + scalar + ")";
    j.dir = out + "/" + name + (scalar == "double" ? "" : "-" + scalar);
    j.argv = {hil, "run", name, "--bus", "inproc", "--scalar", scalar, "--out", j.dir};
    if (o.duration_s > 0) j.argv.insert(j.argv.end(), {"--duration", std::to_string(o.duration_s)});
    if (!o.plots) j.argv.push_back("--no-plots");
    for (const auto& e : o.extra) j.argv.push_back("--" + e);
    j.log = j.dir + ".log";
    j.trace = j.dir + "/trace.csv";
    j.expect_s = o.plots ? 6.0 : 1.5;
    j.timeout_s = 900.0;
    jobs.push_back(j);
  };
  for (const auto& s : reg.scenarios()) inproc_job(s.name, "double");
  for (const auto& sc : scalars)
    for (const auto& s : headline_scenarios)
      if (reg.find(s)) inproc_job(s, sc);

  std::printf("hil demo: %zu runs, %d at a time -> %s\n", jobs.size(), std::max(1, d.jobs), out.c_str());
  if (!can) std::printf("hil demo: --bus inproc: no CAN window, no processor-in-the-loop run\n");
#ifdef SIM_HAS_CAN
  else if (!pil && d.pil)
    std::printf("hil demo: no processor-in-the-loop run: no flash image %s (cmake --preset cortex-m4f && cmake --build build/cortex-m4f --target robot_node)\n",
                image.c_str());
#endif
  std::fflush(stdout);
  const auto t0 = Clock::now();
  run_jobs(jobs, std::max(1, d.jobs));
  const double demo_wall = since(t0);

  // ---- results ------------------------------------------------------------------------
  int failures = 0;
  std::vector<RunRow> runs;
  for (const auto& j : jobs) {
    if (j.argv.size() < 2 || j.argv[1] != "run" || j.argv[0] != hil) continue;
    RunRow r;
    r.scenario = j.argv[2];
    r.system = system_of(reg, r.scenario);
    r.scalar = j.argv[6];
    r.dir = j.dir;
    r.wall_s = j.wall_s;
    if (!parse_run_line(slurp(j.log), r.ok, r.headline)) r.headline = "no result (exit " + std::to_string(j.rc) + ", " + j.log + ")";
    r.ok = r.ok && j.rc == 0;
    r.sim_s = last_time(j.dir + "/trace.csv");
    if (!r.ok) ++failures;
    runs.push_back(r);
  }

  Json js;
  js.begin_object();
  js.kv("schema", "lonkar-demo-1").kv("out", out).kv("bus", o.bus).kv("wall_s", demo_wall).kv("jobs", d.jobs);
  js.kv("duration_s", o.duration_s).kv("can_window_s", window);
  js.begin_array("runs");
  for (const auto& r : runs) {
    js.begin_object();
    js.kv("scenario", r.scenario).kv("system", r.system).kv("scalar", r.scalar).kv("bus", "inproc");
    js.kv("dir", fs::relative(r.dir, out).string()).kv("ok", r.ok).kv("headline", r.headline);
    js.kv("sim_s", r.sim_s).kv("wall_s", r.wall_s);
    js.end_object();
  }
  js.end_array();

  std::printf("\n%-18s %-6s %-7s %-6s %7s %7s  %s\n", "scenario", "scalar", "bus", "result", "sim s", "wall s", "headline");
  for (const auto& r : runs)
    std::printf("%-18s %-6s %-7s %-6s %7s %7.1f  %s\n", r.scenario.c_str(), r.scalar.c_str(), "inproc", r.ok ? "PASS" : "FAIL",
                r.sim_s > 0 ? std::to_string(r.sim_s).substr(0, std::to_string(r.sim_s).find('.') + 2).c_str() : "-",  // side-by-side runs: no top-level trace
                r.wall_s, r.headline.c_str());

  js.begin_array("can");
#ifdef SIM_HAS_CAN
  if (can && !can_list.empty()) {
    // Trace columns a system cannot carry across the bus (tests/hil/hil_suite.py NOT_OVER_CAN):
    // the wing's V2 and xtilde_norm need the plant's true state and the node's filters at once.
    const std::map<std::string, std::set<std::string>> not_over_can = {{"wing", {"V2", "xtilde_norm"}}};
    std::printf("\nover CAN (the first %g s of each, against the in-process trace):\n", window);
    std::printf("%-18s %-6s %-6s %6s %-9s %8s %7s %11s %8s  %s\n", "scenario", "bus", "result", "rows", "trace", "frames",
                "load %", "loop max us", "wall s", "not over CAN");
    for (const auto& s : headline_scenarios) {
      if (!reg.find(s)) continue;
      sim::can::KvFile kv;
      const std::string dir = out + "/can/" + s;
      const bool have = kv.load(dir + "/summary_can.txt");
      const std::string sys = system_of(reg, s);
      const auto it = not_over_can.find(sys);
      const PrefixCheck pc = compare_prefix(dir + "/trace.csv", out + "/" + s + "/trace.csv",
                                            it == not_over_can.end() ? std::set<std::string>{} : it->second);
      const bool ok = have && kv.ok && pc.identical;
      if (!ok) ++failures;
      auto v = [&](const char* k) { return kv.values.count(k) ? kv.values.at(k) : NAN; };
      const std::string bus = kv.values.count("bus_vm") ? "vm" : (kv.values.count("bus_vcan") ? "vcan" : o.bus);
      std::string trace = pc.identical ? "== inproc" : "line " + std::to_string(pc.first_difference);
      std::printf("%-18s %-6s %-6s %6ld %-9s %8.0f %7.1f %11.1f %8.1f  %s%s%s\n", s.c_str(), bus.c_str(), ok ? "PASS" : "FAIL",
                  pc.rows, trace.c_str(), v("can_frames"), v("bus_load_pct"), v("loop_wall_max_us"), v("wall_s"),
                  pc.skipped.empty() ? "-" : pc.skipped.c_str(),
                  have ? (kv.ok ? "" : ("  " + kv.headline).c_str()) : "  (no summary_can.txt)", pc.note.empty() ? "" : ("  " + pc.note).c_str());
      js.begin_object();
      js.kv("scenario", s).kv("system", sys).kv("bus", bus).kv("dir", "can/" + s).kv("ok", ok).kv("run_ok", have && kv.ok);
      js.kv("headline", kv.headline).kv("rows", pc.rows).kv("trace_identical", pc.identical);
      js.kv("first_difference_line", pc.first_difference).kv("not_over_can", pc.skipped).kv("note", pc.note);
      for (const char* k : {"can_frames", "bus_load_pct", "loop_wall_max_us", "loop_wall_mean_us", "missed_periods",
                            "bad_commands", "wall_s", "vm_wall_s", "sim_time_s"})
        js.kv(k, v(k));
      js.kv("vm_accel", kv.text.count("vm_accel") ? kv.text.at("vm_accel") : std::string("-"));
      js.end_object();
    }
  }
#endif
  js.end_array();

  js.begin_object("pil");
#ifdef SIM_HAS_CAN
  js.kv("ran", pil).kv("image", image);
  if (!pil) {
    js.kv("reason", !can ? std::string("--bus inproc") : (!d.pil ? std::string("--no-pil") : "no flash image " + image));
  } else {
    // The floor of tests/hil/pil_suite.py's float gate: the image (newlib libm, VFMA contraction)
    // and the host float build differ in last bits, so a command may cross a rounding boundary
    // of its LSB: commands within 5 LSB, plant state within 1e-4 rad (rad/s). The suite's own
    // tolerance is at least this.
    const hal::can::MessageDef* torque = &hal::can::kMessages[hal::can::message_named("ROBOT_TORQUE")];
    const auto t1 = hal::can::signal_named("ROBOT_TORQUE", "Tau1");
    const auto t2 = hal::can::signal_named("ROBOT_TORQUE", "Tau2");
    const double lsb1 = torque->signals[t1.sig].scale, lsb2 = torque->signals[t2.sig].scale;
    constexpr double kCmdTolLsb = 5.0, kStateTol = 1e-4;
    sim::can::KvFile kv;
    const bool have = kv.load(out + "/pil/summary_can.txt");
    auto v = [&](const char* k) { return kv.values.count(k) ? kv.values.at(k) : NAN; };
    const auto p = read_columns(out + "/pil/trace.csv", static_cast<std::size_t>(-1));
    const std::size_t n = p.count("t") ? p.at("t").size() : 0;
    const auto q = read_columns(out + "/robot-vfc-float/trace.csv", n);
    auto col = [](const std::map<std::string, std::vector<double>>& m, const char* c) {
      const auto it = m.find(c);
      return it == m.end() ? std::vector<double>{} : it->second;
    };
    const double d1 = max_abs_diff(col(p, "tau1"), col(q, "tau1")) / lsb1;
    const double d2 = max_abs_diff(col(p, "tau2"), col(q, "tau2")) / lsb2;
    double ds = 0;
    for (const char* c : {"q1", "q2", "qd1", "qd2"}) ds = std::max(ds, max_abs_diff(col(p, c), col(q, c)));
    for (const char* c : {"q1", "q2", "qd1", "qd2"}) if (std::isnan(max_abs_diff(col(p, c), col(q, c)))) ds = NAN;
    const bool clean = v("missed_periods") == 0 && v("bad_commands") == 0 && v("pil_node_safe") == 0 && v("pil_image_rc") == 0;
    const bool ok = have && kv.ok && clean && d1 <= kCmdTolLsb && d2 <= kCmdTolLsb && ds <= kStateTol;
    if (!ok) ++failures;
    std::printf("\nprocessor in the loop: robot-vfc, float image on mps2-an386 under QEMU, %g s: %s\n"
                "  %zu periods, max |tau - tau_inproc| %.0f / %.0f LSB (tolerance %.0f), max |state diff| %.2g (tolerance %g),"
                " safe periods %.0f, step max %.0f instructions, %.1f s wall%s\n",
                window, ok ? "PASS" : "FAIL", n, d1, d2, kCmdTolLsb, ds, kStateTol, v("pil_node_safe"), v("pil_phase_step_max"),
                v("pil_wall_s"), have ? (kv.ok ? "" : ("; " + kv.headline).c_str()) : "; no summary_can.txt");
    js.kv("ok", ok).kv("scenario", "robot-vfc").kv("scalar", "float").kv("board", "mps2-an386").kv("dir", "pil");
    js.kv("headline", kv.headline).kv("periods", static_cast<double>(n)).kv("tau1_max_lsb", d1).kv("tau2_max_lsb", d2);
    js.kv("state_max", ds).kv("cmd_tol_lsb", kCmdTolLsb).kv("state_tol", kStateTol);
    for (const char* k : {"pil_node_safe", "pil_phase_step_max", "pil_phase_step_mean", "pil_phase_total_max", "pil_wall_s",
                          "can_frames", "bus_load_pct", "missed_periods", "bad_commands", "sim_time_s"})
      js.kv(k, v(k));
  }
#else
  js.kv("ran", false).kv("reason", "this build has no CAN support");
#endif
  js.end_object();
  js.kv("failures", failures);
  js.end_object();
  js.save(out + "/demo.json");

  if (d.report) {
    const std::string script = std::string(SIM_SOURCE_DIR) + "/sim_host/plots/report.py";
    std::fflush(stdout);  // the table before the report script's own line on a shared pipe
    const int rc = fs::exists(SIM_PYTHON) ? process::run({SIM_PYTHON, script, out}, 300.0) : -1;
    if (rc != 0) {
      std::printf("report: %s failed (%d)\n", script.c_str(), rc);
      ++failures;
    } else {
      std::printf("\nreport: %s/report.html\n", out.c_str());
    }
  }
  std::printf("outputs: %s/<scenario>/{trace.csv,scenario.json,summary.json,timing.json,*.png}%s; %s/demo.json\n", out.c_str(),
              can ? ", can/<scenario>/ (with can.log), pil/" : "", out.c_str());
  std::printf("hil demo: %s in %s (%d failure%s)\n", failures == 0 ? "PASS" : "FAIL", mmss(demo_wall).c_str(), failures,
              failures == 1 ? "" : "s");
  return failures == 0 ? 0 : 1;
}

}  // namespace sim::hil
