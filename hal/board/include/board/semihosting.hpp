// ARM semihosting (bkpt 0xAB) for the QEMU boards: console output and exit with status.
// QEMU maps SYS_EXIT with ADP_Stopped_ApplicationExit to exit status 0, any other reason to 1.
#pragma once

#include <cstdint>

namespace board {

inline int semihost_call(int op, const void* arg) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

inline void semihost_write(const char* s) { semihost_call(0x04, s); }  // SYS_WRITE0

[[noreturn]] inline void semihost_exit(int status) {
  constexpr std::uintptr_t kApplicationExit = 0x20026;
  constexpr std::uintptr_t kRunTimeErrorUnknown = 0x20023;
  semihost_call(0x18, reinterpret_cast<const void*>(status == 0 ? kApplicationExit : kRunTimeErrorUnknown));
  for (;;) {
  }
}

[[noreturn]] inline void semihost_fail(const char* why) {
  semihost_write("FATAL: ");
  semihost_write(why);
  semihost_write("\n");
  semihost_exit(1);
}

}  // namespace board
