// timing_jitter [--seconds S] [--out jitter.json] [--no-cyclictest]
// Wake-up latency of a 1 kHz loop on the host: clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)
// to each period's deadline, latency = wake time - deadline (fw::timing::HostClock), figures
// from fw::timing::Stats, missed deadlines (latency > one period) counted. In the same run,
// `cyclictest -t1 -i1000 -l<n> -q` (Debian rt-tests) measures the same thing with its own
// thread; both are printed and written to the JSON. Reported, never gated: wall time on a
// shared CI machine is not a deterministic number. (The realtime mode of the CAN nodes uses
// the same kind of 1 kHz timer; its own timing.json comes from sim::write_timing_json.)
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "fw/timing/host_clock.hpp"
#include "fw/timing/stats.hpp"
#include "sim/json.hpp"

namespace {

struct Cyclic {
  bool ran = false;
  long min_us = -1, avg_us = -1, max_us = -1;
  std::string line;
};

Cyclic run_cyclictest(long loops) {
  Cyclic c;
  const std::string cmd = "cyclictest -t1 -i1000 -l" + std::to_string(loops) + " -q 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return c;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    const char* m = std::strstr(buf, "Min:");
    if (m != nullptr) {
      c.line = buf;
      long act = 0;
      std::sscanf(m, "Min: %ld Act: %ld Avg: %ld Max: %ld", &c.min_us, &act, &c.avg_us, &c.max_us);
      c.ran = c.max_us >= 0;
    }
  }
  pclose(p);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 2.0;
  std::string out;
  bool cyclic = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) seconds = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--no-cyclictest")) cyclic = false;
  }
  const long n = static_cast<long>(seconds * 1000.0);
  Cyclic cy;
  std::thread ct;
  if (cyclic) ct = std::thread([&] { cy = run_cyclictest(n); });

  constexpr long kPeriodNs = 1000000;
  fw::timing::Stats lat(static_cast<std::uint32_t>(kPeriodNs));  // budget = one period: overrun = missed deadline
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 0; k < n; ++k) {
    next.tv_nsec += kPeriodNs;
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const long long d = (static_cast<long long>(now.tv_sec) - next.tv_sec) * 1000000000LL + (now.tv_nsec - next.tv_nsec);
    lat.add(d < 0 ? 0U : static_cast<std::uint32_t>(d > 0xFFFFFFFFLL ? 0xFFFFFFFFLL : d));
  }
  if (ct.joinable()) ct.join();

  std::printf("1 kHz clock_nanosleep loop, %ld periods: wake-up latency min %.1f us, mean %.1f us, p99 <= %.1f us, "
              "max %.1f us, missed deadlines %u\n",
              n, lat.min() / 1e3, lat.mean() / 1e3, lat.p99() / 1e3, lat.max() / 1e3, lat.overruns());
  if (cy.ran) {
    std::printf("cyclictest (same run, -t1 -i1000, no RT priority): min %ld us, avg %ld us, max %ld us\n", cy.min_us,
                cy.avg_us, cy.max_us);
  } else if (cyclic) {
    std::printf("cyclictest: not run or no result\n");
  }
  if (!out.empty()) {
    sim::Json j;
    j.begin_object();
    j.kv("note", "wall-clock jitter: reported, not gated");
    j.kv("periods", n);
    j.begin_object("loop_clock_nanosleep");
    j.kv("min_us", lat.min() / 1e3).kv("mean_us", lat.mean() / 1e3).kv("p99_us_upper", lat.p99() / 1e3);
    j.kv("max_us", lat.max() / 1e3).kv("stddev_us", std::sqrt(lat.variance()) / 1e3);
    j.kv("missed_deadlines", static_cast<unsigned>(lat.overruns()));
    j.end_object();
    j.begin_object("cyclictest");
    j.kv("ran", cy.ran).kv("min_us", static_cast<double>(cy.min_us)).kv("avg_us", static_cast<double>(cy.avg_us));
    j.kv("max_us", static_cast<double>(cy.max_us));
    j.end_object();
    j.end_object();
    j.save(out);
  }
  return 0;
}
