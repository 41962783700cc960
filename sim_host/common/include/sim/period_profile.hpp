// Where one period of a CAN run goes, per process: CPU time of named sections of the period
// loop (the thread's own CPU clock, so time the other process runs on a shared CPU is not
// counted), plus the process's user/system CPU and context switches over the run (getrusage).
// Set SIM_PROFILE=1 to enable the sections: each costs two clock_gettime(CLOCK_THREAD_CPUTIME_ID)
// system calls, which is why they are off by default. The run totals are always recorded.
// Results go into the process's result file under a prefix (us per period, counts per period).
#pragma once

#include <sys/resource.h>
#include <time.h>

#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

namespace sim {

class PeriodProfile {
 public:
  static constexpr int kMaxSections = 8;

  PeriodProfile() {
    const char* e = std::getenv("SIM_PROFILE");
    on_ = e != nullptr && e[0] == '1';
    ::getrusage(RUSAGE_SELF, &r0_);
  }
  bool on() const { return on_; }

  /// Thread CPU time [ns] (0 when the sections are off).
  std::uint64_t now() const {
    if (!on_) return 0;
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<std::uint64_t>(ts.tv_nsec);
  }
  /// Charge the CPU time since `since` (a now() value) to section `id`; returns now().
  std::uint64_t charge(int id, std::uint64_t since) {
    if (!on_) return 0;
    const std::uint64_t t = now();
    ns_[id] += t - since;
    return t;
  }
  void name(int id, const char* n) { names_[id] = n; }

  /// <prefix>_<section>_us (CPU per period), <prefix>_user_us / _sys_us (the whole process
  /// per period, start-up included), <prefix>_vcsw / _ivcsw (context switches per period).
  void write(std::map<std::string, double>& kv, const std::string& prefix, double periods) const {
    if (periods <= 0) return;
    rusage r{};
    ::getrusage(RUSAGE_SELF, &r);
    auto us = [](const timeval& a, const timeval& b) {
      return 1e6 * static_cast<double>(b.tv_sec - a.tv_sec) + static_cast<double>(b.tv_usec - a.tv_usec);
    };
    kv[prefix + "_periods"] = periods;
    kv[prefix + "_user_us"] = us(r0_.ru_utime, r.ru_utime) / periods;
    kv[prefix + "_sys_us"] = us(r0_.ru_stime, r.ru_stime) / periods;
    kv[prefix + "_vcsw"] = static_cast<double>(r.ru_nvcsw - r0_.ru_nvcsw) / periods;
    kv[prefix + "_ivcsw"] = static_cast<double>(r.ru_nivcsw - r0_.ru_nivcsw) / periods;
    if (!on_) return;
    for (int i = 0; i < kMaxSections; ++i)
      if (names_[i] != nullptr) kv[prefix + "_" + names_[i] + "_us"] = 1e-3 * static_cast<double>(ns_[i]) / periods;
  }

 private:
  bool on_ = false;
  rusage r0_{};
  std::uint64_t ns_[kMaxSections] = {};
  const char* names_[kMaxSections] = {};
};

}  // namespace sim
