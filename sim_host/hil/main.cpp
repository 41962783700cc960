// hil: scenario runner.
//   hil list
//   hil run <scenario> --out DIR [--bus auto|inproc|vcan:IF|vm] [--mode lockstep|realtime]
//           (default --bus auto: native vcan when the kernel has it, else a VM; inproc = one process)
//           [--scalar double|float|fixed] [--duration S] [--fault SPEC] [--no-plots] [--key=value ...]
//   hil demo --out DIR        every scenario, then a summary table
//   hil analyze <system> [args...]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "registry.hpp"
#include "sim/cli.hpp"
#ifdef SIM_HAS_CAN
#include "sim/can/fault.hpp"
#endif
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
               "usage: hil list\n"
               "       hil run <scenario> --out DIR [--bus inproc|vcan:IF|vm|auto] [--mode lockstep|realtime]\n"
               "               [--scalar double|float|fixed] [--duration S] [--fault SPEC] [--no-plots]\n"
               "       hil demo --out DIR [same options]\n"
               "       hil analyze <system> [args...]\n");
}

bool parse_options(const std::vector<std::string>& a, std::size_t i, sim::hil::RunOptions& o) {
  for (; i < a.size(); ++i) {
    const std::string& k = a[i];
    auto need = [&](const char* what) -> const std::string& {
      if (i + 1 >= a.size()) throw sim::cli::BadArgument(std::string("missing value for ") + what);
      return a[++i];
    };
    if (k == "--out") o.out_dir = need("--out");
    else if (k == "--bus") o.bus = sim::cli::parse_bus(need("--bus"), true);
    else if (k == "--mode") o.mode = sim::cli::parse_mode(need("--mode"));
    else if (k == "--scalar") o.scalar = sim::cli::parse_scalar(need("--scalar"));
    else if (k == "--fault") {
      o.fault = need("--fault");
#ifdef SIM_HAS_CAN
      sim::can::FaultSpec::parse(o.fault);  // refused here, with the parser's message
#endif
    }
    else if (k == "--duration") o.duration_s = sim::cli::parse_duration(need("--duration"));
    else if (k == "--no-plots") o.plots = false;
    else if (k.rfind("--", 0) == 0 && k.find('=') != std::string::npos) o.extra.push_back(k.substr(2));
    else {
      std::fprintf(stderr, "hil: unknown option '%s'\n", k.c_str());
      return false;
    }
  }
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
    if (a[0] == "list") {
      for (const auto& s : reg.scenarios()) std::printf("%-16s %-6s %s\n", s.name.c_str(), s.system.c_str(), s.description.c_str());
      return 0;
    }
    if (a[0] == "run" && a.size() >= 2) {
      const auto* s = reg.find(a[1]);
      if (s == nullptr) {
        std::fprintf(stderr, "hil: unknown scenario '%s' (hil list)\n", a[1].c_str());
        return 2;
      }
      sim::hil::RunOptions o;
      o.bus = "auto";  // DESIGN.md / issue 6: real SocketCAN by default (native vcan, else the VM)
      o.out_dir = "out/" + s->name;
      if (!parse_options(a, 2, o)) return 2;
      const auto r = sim::hil::run_one(*s, o);
      return r.ok ? 0 : 1;
    }
    if (a[0] == "demo") {
      sim::hil::RunOptions o;
      o.bus = "auto";
      o.out_dir = "out/demo";
      if (!parse_options(a, 1, o)) return 2;
      return sim::hil::run_demo(reg, o);
    }
    if (a[0] == "analyze" && a.size() >= 2) {
      const auto* fn = reg.analysis(a[1]);
      if (fn == nullptr) {
        std::fprintf(stderr, "hil: no analysis for '%s'\n", a[1].c_str());
        return 2;
      }
      return (*fn)(std::vector<std::string>(a.begin() + 2, a.end()));
    }
  } catch (const sim::cli::BadArgument& e) {  // a bad command-line value: one line, exit 2
    std::fprintf(stderr, "hil: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil: %s\n", e.what());
    return 1;
  }
  usage();
  return 2;
}
