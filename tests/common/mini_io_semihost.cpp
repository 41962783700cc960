// fwtest output sink on target: the semihosting console.
#include "board/semihosting.hpp"
#include "fwtest/mini.hpp"

namespace fwtest {
void write(const char* s) { board::semihost_write(s); }
}  // namespace fwtest
