// DBC text of the protocol table (hal/can/protocol.hpp). hal/can/lonkar.dbc is this output;
// tests/unit/can checks the committed file is up to date.
#include "sim/can/dbc.hpp"

#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "hal/can/protocol.hpp"

namespace sim::can {

namespace {
std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.12g", v);
  if (std::strtod(b, nullptr) != v) std::snprintf(b, sizeof b, "%.17g", v);  // exact (2^-30)
  return b;
}
}  // namespace

std::string dbc_text() {
  using namespace hal::can;
  std::string o;
  o += "VERSION \"lonkar-can-1\"\n\n";
  o += "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tBA_DEF_DEF_\n\tVAL_\n\n";
  o += "BS_:\n\n";
  std::vector<std::string> nodes;
  std::set<std::string> seen;
  for (const auto& m : kMessages) {
    for (const char* n : {m.sender, m.receiver}) {
      if (seen.insert(n).second) nodes.emplace_back(n);
    }
  }
  o += "BU_:";
  for (const auto& n : nodes) o += " " + n;
  o += "\n\n";
  for (const auto& m : kMessages) {
    o += "BO_ " + std::to_string(m.id) + " " + m.name + ": " + std::to_string(m.dlc) + " " + m.sender + "\n";
    for (int i = 0; i < m.n_signals; ++i) {
      const SignalDef& s = m.signals[i];
      const double lo = s.min_raw * s.scale + s.offset, hi = s.max_raw * s.scale + s.offset;
      o += std::string(" SG_ ") + s.name + " : " + std::to_string(s.start) + "|" + std::to_string(s.length) + "@1" +
           (s.is_signed ? "-" : "+") + " (" + num(s.scale) + "," + num(s.offset) + ") [" + num(lo) + "|" + num(hi) +
           "] \"" + s.unit + "\" " + m.receiver + "\n";
    }
    o += "\n";
  }
  o += "CM_ \"Lonkar firmware CAN protocol: id = node << 5 | msg; node 1 robot, 2 wing, 3 uuv, 7 fixture. "
       "Generated from hal/can/include/hal/can/protocol.hpp by `can_hil dbc`; do not edit.\";\n";
  for (const auto& m : kMessages) o += "CM_ BO_ " + std::to_string(m.id) + " \"" + m.comment + "\";\n";
  for (const auto& m : kMessages) {
    for (int i = 0; i < m.n_signals; ++i) {
      const SignalDef& s = m.signals[i];
      if (i == m.counter)
        o += "CM_ SG_ " + std::to_string(m.id) + " " + s.name + " \"rolling counter (period mod 16 or per-message)\";\n";
      else if (s.na)
        o += "CM_ SG_ " + std::to_string(m.id) + " " + s.name + " \"raw " + std::to_string(na_raw(s)) +
             " = not available (NaN at the sender); accepted raw range " + std::to_string(s.min_raw) + ".." +
             std::to_string(s.max_raw) + "\";\n";
    }
  }
  o += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n";
  o += "BA_DEF_ BO_ \"GenMsgCycleTimeUs\" INT 0 10000000;\n";
  o += "BA_DEF_ BO_ \"GenMsgSendType\" STRING ;\n";
  o += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  o += "BA_DEF_DEF_ \"GenMsgCycleTimeUs\" 0;\n";
  o += "BA_DEF_DEF_ \"GenMsgSendType\" \"Cyclic\";\n";
  for (const auto& m : kMessages) {
    // GenMsgCycleTime is integer ms: rounded down (2.5 ms -> 2), so a tool that only reads it
    // over-estimates the load, never under-; GenMsgCycleTimeUs is exact (dbc_tool.py uses it).
    const unsigned ms = m.cycle_us >= 1000U ? m.cycle_us / 1000U : 1U;
    o += "BA_ \"GenMsgCycleTime\" BO_ " + std::to_string(m.id) + " " + std::to_string(ms) + ";\n";
    o += "BA_ \"GenMsgCycleTimeUs\" BO_ " + std::to_string(m.id) + " " + std::to_string(m.cycle_us) + ";\n";
  }
  for (const auto& m : kMessages) {
    if (msg_of(m.id) == kMsgStatus) {
      o += "VAL_ " + std::to_string(m.id) +
           " Reason 0 \"none\" 1 \"startup\" 2 \"sensor_stale\" 3 \"sensor_invalid\" 4 \"step_failed\" 5 \"overrun\" 6 "
           "\"actuator_fault\" ;\n";
    }
  }
  return o;
}

}  // namespace sim::can
