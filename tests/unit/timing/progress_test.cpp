// sim::Progress, the live progress of long runs: the text (simulated time, x real time, ETA),
// the sink chosen by SIM_PROGRESS (lines to a file, nothing when unset or malformed), and the
// rate limit (one line per second of wall time, however many periods pass).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "sim/progress.hpp"

namespace {
std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Progress, TextHasSimulatedTimeRealTimeFactorAndEta) {
  EXPECT_EQ(sim::progress_text("robot-vfc over vcan0", 12.0, 30.0, 24.0),
            "robot-vfc over vcan0: 12.0 / 30.0 s simulated, 0.5x real time, ETA 0:36");
  EXPECT_EQ(sim::progress_text("x", 10.0, 0.0, 5.0), "x: 10.0 s simulated, 2x real time");  // length unknown
  EXPECT_EQ(sim::progress_text("x", 0.0, 30.0, 0.0), "x: 0.0 s simulated, 0x real time");  // nothing run yet
}

TEST(Progress, LinesSinkIsRateLimitedToOneUpdatePerSecond) {
  const std::string path = "progress_test.txt";
  std::remove(path.c_str());
  ::setenv("SIM_PROGRESS", ("lines:" + path).c_str(), 1);
  {
    sim::Progress p;
    p.begin("s", 1e-3, 3.0);
    for (std::uint32_t k = 0; k < 640; ++k) p.update(k);  // well within the first second
    EXPECT_EQ(slurp(path), "");
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    for (std::uint32_t k = 640; k < 1280; ++k) p.update(k);  // one line, at the first k % 64 == 0
    const std::string s = slurp(path);
    EXPECT_EQ(s.rfind("hil-progress s: 0.6 / 3.0 s simulated, ", 0), 0U) << s;
    EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1);
  }
  ::unsetenv("SIM_PROGRESS");
  std::remove(path.c_str());
}

TEST(Progress, NoSinkWhenUnsetOrMalformed) {
  for (const char* spec : {"", "lines", "file:/tmp/x", "lines:"}) {
    if (*spec == '\0') ::unsetenv("SIM_PROGRESS");
    else ::setenv("SIM_PROGRESS", spec, 1);
    sim::Progress p;
    p.begin("s", 1e-3, 1.0);
    p.update(0);  // must not crash or write anywhere
  }
  ::unsetenv("SIM_PROGRESS");
}
