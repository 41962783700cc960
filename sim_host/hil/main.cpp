// hil: scenario runner.
//   hil list
//   hil run <scenario> --out DIR [--bus auto|inproc|vcan:IF|vm] [--mode lockstep|realtime]
//           (default --bus auto: native vcan when the kernel has it, else a VM; inproc = one process)
//           [--scalar double|float|fixed] [--duration S] [--fault SPEC] [--no-plots] [--key=value ...]
//   hil demo --out DIR [--bus B] [--duration S] [--can-window S] [--no-pil] [--jobs N] [--no-report]
//            every scenario in-process, each system's first seconds over CAN and under PIL,
//            a summary table and DIR/report.html
//   hil analyze <system> [args...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "registry.hpp"
#include "sim/cli.hpp"
#include "sim/can/runtime.hpp"
#include "run_support.hpp"

namespace sim {
#ifdef SIM_HAS_ROBOT
namespace robot { void register_scenarios(hil::Registry&); }
#endif
#ifdef SIM_HAS_WING
namespace wing { void register_scenarios(hil::Registry&); }
#endif
#ifdef SIM_HAS_UUV
namespace uuv { void register_scenarios(hil::Registry&); }
#endif
}  // namespace sim

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: hil list | run <scenario> [options] | demo [options] | analyze <system> [args] | help [verb]\n"
               "       (hil --help for the options and their defaults)\n");
}

const char* const kOptions =
    "options of run and demo [default]:\n"
    "  --out DIR      output directory [run: out/<scenario>, demo: out/demo]\n"
    "  --bus B        inproc | auto | vm | vcan:IF | pil [auto: native vcan when the kernel has it, else the VM;\n"
    "                 pil: the flash image under qemu-system-arm on serial CAN (docs/pil.md)]\n"
    "  --mode M       lockstep | realtime [lockstep]\n"
    "  --scalar S     double | float | fixed (the controller's scalar) [double]\n"
    "  --duration S   simulated seconds, 0 < S <= 86400 [the scenario's own]\n"
    "  --fault SPEC   plant-side CAN faults, e.g. drop=0.01,burst=100:5 (docs/can.md) [none]\n"
    "  --no-plots     skip the PNG plots [plots on]\n"
    "  --key=value    scenario options (docs/robot.md, docs/wing.md, docs/uuv.md)\n"
    "options of run over CAN (not with --bus inproc; the same parser as can_hil's):\n"
    "  --tick-timeout-ms MS     the node's free-run timeout [1000 lockstep, 3 realtime]\n"
    "  --wait W                 auto | block | spin: receive waits; spin busy-polls, plant and node pinned to\n"
    "                           a CPU each (lockstep, 2 CPUs) [auto: spin when it may, else block]\n"
    "  --image ELF              --bus pil: the flash image [the scenario's, build/cortex-m4f or -m3]\n"
    "  --pil-restart P:DOWN_S   --bus pil: kill the image after P periods, a fresh one DOWN_S s later\n"
    "  --node-kill P            SIGKILL the node at period P (docs/can.md, \"Process death\")\n"
    "  --node-restart P:DOWN_S  ... and start a fresh node DOWN_S s later\n"
    "  --plant-kill P           SIGKILL the plant at period P\n"
    "options of demo only:\n"
    "  --can-window S simulated seconds of robot-vfc, wing-u20, uuv-track over CAN (not with --bus inproc) [2]\n"
    "  --no-pil       skip the processor-in-the-loop run [run it when build/cortex-m4f has the robot image]\n"
    "  --image ELF    the flash image of that run [build/cortex-m4f/firmware/images/robot_node.elf]\n"
    "  --jobs N       runs at a time [2]\n"
    "  --no-report    skip DIR/report.html [written]\n"
    "environment: VM_ACCEL=auto|kvm|tcg [auto], VM_TIMEOUT=S [900] (docs/can.md, \"Accelerator\")\n"
    "outputs per run: trace.csv, scenario.json, summary.json, timing.json, can.log (CAN buses), PNG plots\n";

void help(const sim::hil::Registry& reg, const std::string& verb) {
  if (verb == "run" || verb == "demo") {
    std::printf("hil %s\n  %s\n\n%s", verb == "run" ? "run <scenario> [options]" : "demo [options]",
                verb == "run" ? "one scenario; prints [PASS]/[FAIL] <scenario>: <headline>; exit 0 when it passes"
                              : "every scenario in-process at full length, robot-vfc/wing-u20/uuv-track also in float and fixed\n"
                                "  and over CAN for --can-window s (rows checked equal to the in-process trace), one PIL run;\n"
                                "  a summary table, DIR/demo.json and DIR/report.html; exit 0 when all pass",
                kOptions);
    if (verb == "run") {
      std::printf("\nscenarios:\n");
      for (const auto& s : reg.scenarios()) std::printf("  %-20s %s\n", s.name.c_str(), s.description.c_str());
    }
    return;
  }
  if (verb == "analyze") {
    std::printf("hil analyze <system> [args]\n  offline analyses: wing (--U 20, --boundary, --sweep; docs/wing.md)\n");
    return;
  }
  std::printf(
      "hil: the scenario runner of lonkar-fw (the thesis controllers against simulated plants)\n\n"
      "usage: hil <verb> [options]\n"
      "  list                      the scenarios: name, system, what each shows\n"
      "  run <scenario> [options]  one scenario\n"
      "  demo [options]            every scenario, then a summary table\n"
      "  analyze <system> [args]   offline analyses\n"
      "  help [verb]               this text, or one verb's (also: hil <verb> --help)\n\n%s",
      kOptions);
}

bool wants_help(const std::vector<std::string>& a, std::size_t from) {
  for (std::size_t i = from; i < a.size(); ++i)
    if (a[i] == "--help" || a[i] == "-h") return true;
  return false;
}

/// The run options through the one parser (sim::can::CanArgs::parse_options, which can_hil
/// uses too), from o's defaults; a bad value throws cli::BadArgument (one line, exit 2).
bool parse_options(const std::vector<std::string>& a, std::size_t i, sim::hil::RunOptions& o) {
  sim::can::CanArgs c;
  c.out = o.out_dir;
  c.bus = o.bus;
  sim::can::CanArgs::parse_options(a, i, c, sim::can::CanArgs::Front::kHil);
  o.out_dir = c.out;
  o.bus = c.bus;
  o.mode = c.mode;
  o.scalar = c.scalar;
  o.fault = c.fault;
  o.duration_s = c.duration;
  o.plots = c.plots;
  o.extra = c.extra;
  o.can_options = c.transport_argv();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  sim::hil::Registry reg;
#ifdef SIM_HAS_ROBOT
  sim::robot::register_scenarios(reg);
#endif
#ifdef SIM_HAS_WING
  sim::wing::register_scenarios(reg);
#endif
#ifdef SIM_HAS_UUV
  sim::uuv::register_scenarios(reg);
#endif
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty()) {
    usage();
    return 2;
  }
  try {
    if (a[0] == "--help" || a[0] == "-h" || a[0] == "help") {
      help(reg, a.size() >= 2 ? a[1] : "");
      return 0;
    }
    if (wants_help(a, 1)) {
      help(reg, a[0]);
      return 0;
    }
    if (a[0] == "list") {
      int w = 8;
      for (const auto& s : reg.scenarios()) w = std::max(w, static_cast<int>(s.name.size()));
      // Header and notes start with '#': a script reads the scenario rows with awk '!/^#/'.
      std::printf("# %-*s %-6s %-10s %-4s %s\n", w - 2, "scenario", "system", "simulated", "CAN", "what it shows");
      for (const auto& s : reg.scenarios())
        std::printf("%-*s %-6s %-10s %-4s %s\n", w, s.name.c_str(), s.system.c_str(), s.length.c_str(),
                    s.over_can ? "yes" : "-", s.description.c_str());
      std::printf(
          "# wall time on a 2-core machine: in-process a few seconds per run (0.4-3.4 s each without plots;\n"
          "# the plots add 5-25 s); over the VM (TCG) 10-15 s of boot, then about 1x real time for the robot.\n"
          "# CAN yes: also over SocketCAN (--bus vcan:IF|vm; docs/pil.md: the ones with a flash image, --bus pil).\n");
      return 0;
    }
    if (a[0] == "run" && a.size() >= 2) {
      const auto* s = reg.find(a[1]);
      if (s == nullptr) {
        std::fprintf(stderr, "hil: unknown scenario '%s' (hil list)\n", a[1].c_str());
        return 2;
      }
      sim::hil::RunOptions o;
      o.bus = "auto";  // real SocketCAN by default (native vcan, else the VM)
      o.out_dir = "out/" + s->name;
      if (!parse_options(a, 2, o)) return 2;
      if (s->check) {
        const std::string why = s->check(o);
        if (!why.empty()) throw sim::cli::BadArgument(why);
      }
      const auto r = sim::hil::run_one(*s, o);
      return r.ok ? 0 : 1;
    }
    if (a[0] == "demo") {
      sim::hil::DemoOptions d;
      d.run.bus = "auto";
      d.run.out_dir = "out/demo";
      std::vector<std::string> rest = {a[0]};  // the options a run also has go to parse_options
      for (std::size_t i = 1; i < a.size(); ++i) {
        const std::string& k = a[i];
        auto need = [&]() -> const std::string& {
          if (i + 1 >= a.size()) throw sim::cli::BadArgument("missing value for " + k);
          return a[++i];
        };
        if (k == "--can-window") d.can_window_s = sim::cli::parse_duration(need());
        else if (k == "--no-pil") d.pil = false;
        else if (k == "--image") d.image = need();
        else if (k == "--jobs") {
          const std::string& v = need();
          char* end = nullptr;
          const long n = std::strtol(v.c_str(), &end, 10);
          if (end == v.c_str() || *end != '\0' || n < 1 || n > 64) throw sim::cli::BadArgument("--jobs: expected 1..64, got '" + v + "'");
          d.jobs = static_cast<int>(n);
        }
        else if (k == "--no-report") d.report = false;
        else rest.push_back(k);
      }
      if (!parse_options(rest, 1, d.run)) return 2;
      for (const auto& s : reg.scenarios()) {  // the demo passes its scenario options to every run
        const std::string why = s.check ? s.check(d.run) : std::string();
        if (!why.empty()) throw sim::cli::BadArgument(s.name + ": " + why);
      }
      return sim::hil::run_demo(reg, d);
    }
    if (a[0] == "analyze" && a.size() >= 2) {
      const auto* fn = reg.analysis(a[1]);
      if (fn == nullptr) {
        std::fprintf(stderr, "hil: no analysis for '%s'\n", a[1].c_str());
        return 2;
      }
      return (*fn)(std::vector<std::string>(a.begin() + 2, a.end()));
    }
    if (a[0] == "run" || a[0] == "analyze") {
      std::fprintf(stderr, "hil: %s needs a %s (hil %s --help)\n", a[0].c_str(), a[0] == "run" ? "scenario" : "system",
                   a[0].c_str());
      return 2;
    }
    std::fprintf(stderr, "hil: unknown verb '%s' (hil --help)\n", a[0].c_str());
    return 2;
  } catch (const sim::cli::BadArgument& e) {  // a bad command-line value: one line, exit 2
    std::fprintf(stderr, "hil: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil: %s\n", e.what());
    return 1;
  }
}
