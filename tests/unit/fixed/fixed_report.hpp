// Error report line for the fixed-point accuracy tests, printed on host (stdout) and on the
// target (semihosting) so the QEMU log carries the same table as the host log.
#pragma once

#ifdef FWTEST_TARGET
#include "fwtest/mini.hpp"
#else
#include <cstdio>
#endif

namespace fixedtest {

inline void report(const char* fmt_name, const char* fn, double lo, double hi, double max_abs,
                   double max_rel, double lsb) {
#ifdef FWTEST_TARGET
  fwtest::write("[fixed-accuracy] ");
  fwtest::write(fmt_name);
  fwtest::write(" ");
  fwtest::write(fn);
  fwtest::write(" range [");
  fwtest::write_double(lo);
  fwtest::write(", ");
  fwtest::write_double(hi);
  fwtest::write("] max_abs ");
  fwtest::write_double(max_abs);
  fwtest::write(" (");
  fwtest::write_double(max_abs / lsb);
  fwtest::write(" LSB) max_rel ");
  fwtest::write_double(max_rel);
  fwtest::write("\n");
#else
  std::printf("[fixed-accuracy] %s %s range [%g, %g] max_abs %.3e (%.2f LSB) max_rel %.3e\n",
              fmt_name, fn, lo, hi, max_abs, max_abs / lsb, max_rel);
#endif
}

}  // namespace fixedtest
