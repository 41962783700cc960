// Target side of the dual test framework: registry, runner, number formatting.
// No heap, no stdio: output goes through fwtest::write (board semihosting).
#include <cstdint>

#include "fwtest/mini.hpp"

namespace fwtest {
namespace {
constexpr int kMaxTests = 256;
struct Entry {
  const char* suite;
  const char* name;
  TestFn fn;
};
Entry g_tests[kMaxTests];
int g_count = 0;
bool g_failed = false;
int g_failures = 0;
}  // namespace

Registrar::Registrar(const char* suite, const char* name, TestFn fn) {
  if (g_count < kMaxTests) g_tests[g_count++] = Entry{suite, name, fn};
}

void write_int(long long v) {
  char buf[24];
  int i = 23;
  buf[i] = '\0';
  const bool neg = v < 0;
  unsigned long long u = neg ? 0ULL - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
  do {
    buf[--i] = static_cast<char>('0' + static_cast<int>(u % 10U));
    u /= 10U;
  } while (u != 0U && i > 1);
  if (neg) buf[--i] = '-';
  write(&buf[i]);
}

void write_double(double v) {
  if (v != v) {
    write("nan");
    return;
  }
  if (v < 0) {
    write("-");
    v = -v;
  }
  if (v > 9.2e18) {
    write("inf-or-huge");
    return;
  }
  // Scientific with 9 significant digits.
  int e = 0;
  if (v != 0.0) {
    while (v >= 10.0) {
      v /= 10.0;
      ++e;
    }
    while (v < 1.0) {
      v *= 10.0;
      --e;
    }
  }
  const auto digits = static_cast<long long>(v * 1e8 + 0.5);
  write_int(digits / 100000000LL);
  write(".");
  char frac[9];
  long long f = digits % 100000000LL;
  for (int i = 7; i >= 0; --i) {
    frac[i] = static_cast<char>('0' + static_cast<int>(f % 10));
    f /= 10;
  }
  frac[8] = '\0';
  write(frac);
  write("e");
  write_int(e);
}

Reporter::Reporter(const char* file, int line, const char* expr, bool has_values, double a, double b) {
  g_failed = true;
  ++g_failures;
  write(file);
  write(":");
  write_int(line);
  write(": failure: ");
  write(expr);
  if (has_values) {
    write(" [");
    write_double(a);
    write(" vs ");
    write_double(b);
    write("]");
  }
}

bool current_failed() { return g_failed; }

int run_all() {
  int failed_tests = 0;
  write("[==========] Running ");
  write_int(g_count);
  write(" tests on target\n");
  for (int i = 0; i < g_count; ++i) {
    g_failed = false;
    write("[ RUN      ] ");
    write(g_tests[i].suite);
    write(".");
    write(g_tests[i].name);
    write("\n");
    g_tests[i].fn();
    write(g_failed ? "[  FAILED  ] " : "[       OK ] ");
    write(g_tests[i].suite);
    write(".");
    write(g_tests[i].name);
    write("\n");
    if (g_failed) ++failed_tests;
  }
  if (failed_tests == 0) {
    write("[  PASSED  ] ");
    write_int(g_count);
    write(" tests\n");
  } else {
    write("[  FAILED  ] ");
    write_int(failed_tests);
    write(" of ");
    write_int(g_count);
    write(" tests failed\n");
  }
  return failed_tests == 0 ? 0 : 1;
}

}  // namespace fwtest

// The board's startup calls main(); target test images have no other main.
int main() { return fwtest::run_all(); }
