// timing_record <scenario> --steps N --out rec.cpp [--host-json rec.host.json]
// Runs the scenario's closed loop on the host (controller in double), writes the sensor and
// actuator words of every period as a C++ source for the target replay image, and (with
// --host-json) the host float replay's deviation and the flop counts per step.
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "record_registry.hpp"

namespace {
std::vector<sim::timing::Recorder> recorders() {
  using namespace sim::timing;
  std::vector<Recorder> r;
  r.push_back({"fixture", record_fixture, replay_fixture});
#ifdef SIM_TIMING_HAS_ROBOT
  r.push_back({"robot-vfc", record_robot_vfc, replay_robot_vfc});
  r.push_back({"robot-nf", record_robot_nf, replay_robot_nf});
#endif
#ifdef SIM_TIMING_HAS_WING
  r.push_back({"wing-u20", record_wing_u20, replay_wing});
  r.push_back({"wing-u15-lco", record_wing_u15_lco, replay_wing});
#endif
#ifdef SIM_TIMING_HAS_UUV
  r.push_back({"uuv-track", record_uuv_track, replay_uuv});
#endif
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: timing_record <scenario|--list> --steps N --out rec.cpp [--host-json f]\n");
    return 2;
  }
  const std::string name = argv[1];
  std::size_t steps = 2000;
  std::string out, host_json;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--steps")) steps = std::stoul(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--host-json")) host_json = argv[i + 1];
  }
  for (const auto& r : recorders()) {
    if (name == "--list") {
      std::printf("%s\n", r.name.c_str());
      continue;
    }
    if (r.name != name) continue;
    try {
      const auto rec = r.record(steps);
      const auto host = r.replay(rec);
      if (!out.empty()) sim::timing::write_recording_cpp(rec, host.float_out, out);
      if (!host_json.empty()) sim::timing::write_host_json(rec, host, host_json);
      std::printf("timing_record: %s, %zu periods -> %s\n", name.c_str(), rec.steps(), out.c_str());
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "timing_record: %s\n", e.what());
      return 1;
    }
  }
  if (name == "--list") return 0;
  std::fprintf(stderr, "timing_record: unknown scenario %s\n", name.c_str());
  return 2;
}
