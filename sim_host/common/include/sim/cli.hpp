// Command-line values of the host runners (hil, can_hil), checked once: every bad value is
// a BadArgument whose message is the one line the runner prints before exiting 2.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "hal/linux/ifname.hpp"

namespace sim::cli {

/// A command-line value the runner refuses (exit status 2, the message on one line).
class BadArgument : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A finite number, the whole string. `what` names the option in the message.
inline double parse_number(const std::string& what, const std::string& v) {
  const char* s = v.c_str();
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(s, &end);
  if (v.empty() || end != s + v.size() || errno == ERANGE || !std::isfinite(d))
    throw BadArgument(what + " '" + v + "': expected a finite number");
  return d;
}

/// A whole number in [lo, hi], the whole string.
inline long long parse_integer(const std::string& what, const std::string& v, long long lo, long long hi) {
  const char* s = v.c_str();
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(s, &end, 10);
  if (v.empty() || end != s + v.size() || errno == ERANGE || n < lo || n > hi)
    throw BadArgument(what + " '" + v + "': expected a whole number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return n;
}

/// A finite number in [lo, hi] (open at lo when lo_open), the whole string.
inline double parse_in(const std::string& what, const std::string& v, double lo, double hi, bool lo_open = false) {
  const double d = parse_number(what, v);
  if ((lo_open ? !(d > lo) : !(d >= lo)) || !(d <= hi)) {
    char b[96];
    std::snprintf(b, sizeof b, "expected a number in %s%g, %g]", lo_open ? "(" : "[", lo, hi);
    throw BadArgument(what + " '" + v + "': " + b);
  }
  return d;
}

/// "0" or "1".
inline bool parse_flag(const std::string& what, const std::string& v) {
  if (v == "0") return false;
  if (v == "1") return true;
  throw BadArgument(what + " '" + v + "': expected 0|1");
}

/// Longest simulated run a runner accepts (one day): the period counters are 32-bit and the
/// outputs grow with it.
inline constexpr double kMaxDurationS = 86400.0;

/// --duration S: seconds of simulated time, 0 < S <= kMaxDurationS.
inline double parse_duration(const std::string& v) {
  const double d = parse_number("--duration", v);
  if (!(d > 0.0) || d > kMaxDurationS)
    throw BadArgument("--duration '" + v + "': expected seconds in (0, " + std::to_string(static_cast<int>(kMaxDurationS)) + "]");
  return d;
}

/// --tick-timeout-ms N: the node's free-run tick, 1 ms .. 60 s.
inline int parse_tick_timeout_ms(const std::string& v) {
  return static_cast<int>(parse_integer("--tick-timeout-ms", v, 1, 60000));
}

/// `v` must be one of `allowed`; the message lists them.
inline const std::string& one_of(const std::string& what, const std::string& v, std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return v;
    list += (list.empty() ? "" : "|") + std::string(a);
  }
  throw BadArgument(what + " '" + v + "': expected " + list);
}

inline const std::string& parse_scalar(const std::string& v) { return one_of("--scalar", v, {"double", "float", "fixed"}); }
inline const std::string& parse_mode(const std::string& v) { return one_of("--mode", v, {"lockstep", "realtime"}); }
inline const std::string& parse_wait(const std::string& v) { return one_of("--wait", v, {"auto", "block", "spin"}); }

/// --bus inproc|auto|vm|vcan:IF (IF a Linux interface name: 1..15 characters, no '/' or space).
inline const std::string& parse_bus(const std::string& v, bool allow_inproc) {
  if (v == "auto" || v == "vm" || v == "pil" || (allow_inproc && v == "inproc")) return v;
  if (v.rfind("vcan:", 0) == 0) {
    const char* why = hal::linux_can::ifname_problem(v.substr(5));
    if (why == nullptr) return v;
    throw BadArgument("--bus '" + v + "': the interface name " + why);
  }
  throw BadArgument("--bus '" + v + "': expected " + std::string(allow_inproc ? "inproc|" : "") + "auto|vm|pil|vcan:IF");
}

}  // namespace sim::cli
