// Heap-free test framework for the target (see fwtest.hpp). Tests register into a static
// table; fwtest_main() runs them and the board's semihosting exit returns the status.
#pragma once

#include <cstdint>

namespace fwtest {

using TestFn = void (*)();

struct Registrar {
  Registrar(const char* suite, const char* name, TestFn fn);
};

/// Output sink, implemented by the board support (semihosting SYS_WRITE0).
void write(const char* s);
void write_double(double v);
void write_int(long long v);

/// Collects an optional `<< message` after a failed check (string literals are kept and
/// printed after the failure line; other values are ignored on target).
struct Message {
  static constexpr int kMax = 4;
  const char* parts[kMax] = {};
  int n = 0;
  template <typename T>
  Message& operator<<(const T&) { return *this; }
  Message& operator<<(const char* s) {
    if (n < kMax) parts[n++] = s;
    return *this;
  }
};

/// Records a failure; `Reporter(...) = Message() << ...` returns void so that a fatal check
/// can be written `return Reporter(...) = Message() << ...` (the GoogleTest idiom).
struct Reporter {
  Reporter(const char* file, int line, const char* expr, bool has_values, double a, double b);
  // C++17 evaluates the right operand of = first, so the message is printed here.
  void operator=(const Message& m) const {
    for (int i = 0; i < m.n; ++i) {
      write(" | ");
      write(m.parts[i]);
    }
    write("\n");
  }
};

bool current_failed();
int run_all();

inline double as_double(double v) { return v; }
inline double as_double(float v) { return static_cast<double>(v); }
inline double as_double(long double v) { return static_cast<double>(v); }
inline double as_double(int v) { return static_cast<double>(v); }
inline double as_double(unsigned v) { return static_cast<double>(v); }
inline double as_double(long v) { return static_cast<double>(v); }
inline double as_double(unsigned long v) { return static_cast<double>(v); }
inline double as_double(long long v) { return static_cast<double>(v); }
inline double as_double(unsigned long long v) { return static_cast<double>(v); }
inline double as_double(bool v) { return v ? 1.0 : 0.0; }
template <typename T>
double as_double(const T&) {
  return 0.0;
}

}  // namespace fwtest

#define FWTEST_CAT_(a, b) a##b
#define FWTEST_CAT(a, b) FWTEST_CAT_(a, b)

#define TEST(suite, name)                                                      \
  static void FWTEST_CAT(fwtest_##suite##_, name)();                           \
  static const ::fwtest::Registrar FWTEST_CAT(fwtest_reg_##suite##_, name)(    \
      #suite, #name, &FWTEST_CAT(fwtest_##suite##_, name));                    \
  static void FWTEST_CAT(fwtest_##suite##_, name)()

#define FWTEST_FATAL_true return
#define FWTEST_FATAL_false

#define FWTEST_CHECK_(cond, text, fatal)                                       \
  if (cond) {                                                                  \
  } else                                                                       \
    FWTEST_FATAL_##fatal ::fwtest::Reporter(__FILE__, __LINE__, text, false, 0.0, 0.0) = \
        ::fwtest::Message()

#define FWTEST_CMP_(a, b, op, fatal)                                           \
  if ((a)op(b)) {                                                              \
  } else                                                                       \
    FWTEST_FATAL_##fatal ::fwtest::Reporter(__FILE__, __LINE__, #a " " #op " " #b, true, \
                                            ::fwtest::as_double(a), ::fwtest::as_double(b)) = \
        ::fwtest::Message()

#define EXPECT_TRUE(c) FWTEST_CHECK_(static_cast<bool>(c), #c, false)
#define EXPECT_FALSE(c) FWTEST_CHECK_(!static_cast<bool>(c), "!(" #c ")", false)
#define ASSERT_TRUE(c) FWTEST_CHECK_(static_cast<bool>(c), #c, true)
#define ASSERT_FALSE(c) FWTEST_CHECK_(!static_cast<bool>(c), "!(" #c ")", true)
#define EXPECT_EQ(a, b) FWTEST_CMP_(a, b, ==, false)
#define EXPECT_NE(a, b) FWTEST_CMP_(a, b, !=, false)
#define EXPECT_LT(a, b) FWTEST_CMP_(a, b, <, false)
#define EXPECT_LE(a, b) FWTEST_CMP_(a, b, <=, false)
#define EXPECT_GT(a, b) FWTEST_CMP_(a, b, >, false)
#define EXPECT_GE(a, b) FWTEST_CMP_(a, b, >=, false)
#define ASSERT_EQ(a, b) FWTEST_CMP_(a, b, ==, true)
#define ASSERT_NE(a, b) FWTEST_CMP_(a, b, !=, true)
#define ASSERT_LT(a, b) FWTEST_CMP_(a, b, <, true)
#define ASSERT_LE(a, b) FWTEST_CMP_(a, b, <=, true)
#define ASSERT_GT(a, b) FWTEST_CMP_(a, b, >, true)
#define ASSERT_GE(a, b) FWTEST_CMP_(a, b, >=, true)
#define EXPECT_NEAR(a, b, tol)                                                 \
  FWTEST_CHECK_(::fwtest::as_double((a) - (b)) <= ::fwtest::as_double(tol) &&  \
                    ::fwtest::as_double((b) - (a)) <= ::fwtest::as_double(tol),\
                "|" #a " - " #b "| <= " #tol, false)
#define ASSERT_NEAR(a, b, tol)                                                 \
  FWTEST_CHECK_(::fwtest::as_double((a) - (b)) <= ::fwtest::as_double(tol) &&  \
                    ::fwtest::as_double((b) - (a)) <= ::fwtest::as_double(tol),\
                "|" #a " - " #b "| <= " #tol, true)
