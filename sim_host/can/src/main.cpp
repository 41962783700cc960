// can_hil: the CAN side of the host-in-the-loop (statically linked so it runs in the VM too).
//   can_hil list
//   can_hil run   <scenario> --bus vcan:IF|vm|auto --out DIR [--mode lockstep|realtime] [--fault SPEC] ...
//                 [--node-kill P | --node-restart P:DOWN_S | --plant-kill P]   process faults (docs/can.md)
//                 [--wait auto|block|spin]   receive waits (sim/can/rtt.hpp, choose_wait)
//   can_hil batch <s1,s2,...> --bus vcan:IF|vm|auto --out DIR ...  several runs, one VM boot (DIR/<s>)
//   can_hil plant <scenario> --if IF --out DIR ...      (started by run)
//   can_hil node  <scenario> --if IF --out DIR ...      (started by run)
//   can_hil inproc <scenario> --out DIR                 (fixture's in-process runner)
//   can_hil dbc                                         DBC of the protocol on stdout
//   can_hil mkvcan IF                                   create + bring up a vcan (rtnetlink)
//   can_hil rtt --if IF --system S [--periods N] [--wait W]  raw round trip of S's period frames
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/linux/socketcan.hpp"
#include "sim/can/dbc.hpp"
#include "sim/can/rtt.hpp"
#include "sim/can/runtime.hpp"
#include "sim/process.hpp"
#include "sim/can/systems.hpp"
#include "sim/cli.hpp"

namespace {
std::string self_exe() {
  char b[4096];
  const ssize_t n = readlink("/proc/self/exe", b, sizeof b - 1);
  if (n <= 0) return "can_hil";
  b[n] = 0;
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty()) {
    std::fprintf(stderr, "usage: can_hil list|run|batch|plant|node|inproc|dbc|mkvcan|rtt ...\n");
    return 2;
  }
  sim::can::register_all();
  try {
    const std::string& cmd = a[0];
    if (cmd == "dbc") {
      std::fputs(sim::can::dbc_text().c_str(), stdout);
      return 0;
    }
    if (cmd == "mkvcan" && a.size() >= 2) {
      std::string err;
      if (hal::linux_can::SocketCan::is_can_interface(a[1])) return hal::linux_can::SocketCan::set_link(a[1], true, &err) ? 0 : 1;
      if (!hal::linux_can::SocketCan::create_vcan(a[1], &err)) {
        std::fprintf(stderr, "can_hil mkvcan %s: %s\n", a[1].c_str(), err.c_str());
        return 1;
      }
      return 0;
    }
    if (cmd == "rtt") return sim::can::rtt_main(a);
    if (cmd == "list") {
      for (const auto& s : sim::can::can_scenarios()) std::printf("%-16s %s\n", s.name.c_str(), s.system.c_str());
      return 0;
    }
    const sim::can::CanArgs args = sim::can::CanArgs::parse(a, 1);
    // Bad scenario options (--key=value) are refused before any VM or process starts.
    auto check = [&](const std::string& name) {
      const sim::can::CanScenario* sc = sim::can::find_can_scenario(name);
      const std::string why = sc != nullptr && sc->check ? sc->check(args) : std::string();
      if (!why.empty()) throw sim::cli::BadArgument(name + ": " + why);
    };
    if (cmd == "run") {
      check(args.scenario);  // run() itself reports a scenario without a CAN backend (summary_can.txt)
      const sim::can::KvFile kv = sim::can::run(args, self_exe());
      std::printf("[%s] %s over %s: %s\n", kv.ok ? "PASS" : "FAIL", args.scenario.c_str(), args.bus.c_str(),
                  kv.headline.c_str());
      return kv.ok ? 0 : 1;
    }
    if (cmd == "batch") {  // the scenario word is a comma-separated list
      std::vector<std::string> names;
      for (std::size_t p = 0; p <= args.scenario.size();) {
        const std::size_t q = std::min(args.scenario.find(',', p), args.scenario.size());
        if (q > p) names.push_back(args.scenario.substr(p, q - p));
        p = q + 1;
      }
      for (const std::string& n : names) check(n);
      sim::process::install_stop_handlers();  // a stop signal ends the VM through its own traps
      const auto kvs = sim::can::run_batch(args, names, self_exe());
      bool all = !kvs.empty();
      for (std::size_t i = 0; i < kvs.size(); ++i) {
        std::printf("[%s] %s over %s: %s\n", kvs[i].ok ? "PASS" : "FAIL", names[i].c_str(), args.bus.c_str(),
                    kvs[i].headline.c_str());
        all = all && kvs[i].ok;
      }
      return all ? 0 : 1;
    }
    const sim::can::CanScenario* s = sim::can::find_can_scenario(args.scenario);
    if (s == nullptr) {
      std::fprintf(stderr, "can_hil: no CAN scenario '%s' (can_hil list)\n", args.scenario.c_str());
      return 2;
    }
    if (cmd == "plant" || cmd == "node") {
      sim::process::install_stop_handlers();  // a stop signal ends the run through finish()
      return cmd == "plant" ? s->plant(args) : s->node(args);
    }
    if (cmd == "inproc") {
      if (!s->inproc) return 2;
      std::filesystem::create_directories(args.out);
      return s->inproc(args);
    }
  } catch (const sim::cli::BadArgument& e) {  // a bad command-line value: one line, exit 2
    std::fprintf(stderr, "can_hil: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "can_hil: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "can_hil: unknown command %s\n", a[0].c_str());
  return 2;
}
