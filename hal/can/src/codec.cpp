// Compile-time checks of the protocol table (ids, DLCs, counters, field bounds).
#include "hal/can/codec.hpp"

namespace hal::can {
namespace {

constexpr bool table_ok() {
  for (int i = 0; i < kNumMessages; ++i) {
    const MessageDef& m = kMessages[i];
    if (m.id > 0x7FFU || m.dlc > 8U || m.n_signals > kMaxSignals || m.counter >= m.n_signals) return false;
    const SignalDef& c = m.signals[m.counter];
    if (c.length != 4U || c.start != m.dlc * 8U - 4U) return false;  // counter = top nibble of the last byte
    for (int s = 0; s < m.n_signals; ++s) {
      const SignalDef& sg = m.signals[s];
      if (sg.start + sg.length > m.dlc * 8U || sg.length > 32U || sg.length == 0U) return false;
      for (int t = 0; t < s; ++t) {  // no overlap
        const SignalDef& o = m.signals[t];
        if (sg.start < o.start + o.length && o.start < sg.start + sg.length) return false;
      }
    }
    for (int j = 0; j < i; ++j) {
      if (kMessages[j].id == m.id) return false;
    }
  }
  return true;
}
static_assert(table_ok(), "hal/can protocol table inconsistent (id, dlc, counter position, overlap)");
static_assert(worst_case_bits(8) == 135U, "worst-case stuffed 8-byte frame is 135 bits");

}  // namespace

const char* protocol_name() { return "lonkar-can-1"; }

}  // namespace hal::can
