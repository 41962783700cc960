// `hil run/demo --bus vcan:IF|vm|auto`: the CAN path behind the hil runner. Runs the scenario
// as two processes (can_hil plant + can_hil node) over SocketCAN, natively or in the VM, and
// returns the scenario's result plus the bus figures as metrics:
//   can_frames, bus_load_pct, loop_wall_max_us, missed_periods, x_realtime, bus_vm / bus_vcan.
#pragma once

#include <string>

#include "registry.hpp"

namespace sim::can {
/// Also runs the scenario in-process (into DIR/inproc, no plots) and compares the traces byte
/// for byte: in a fault-free lockstep run the headline and metrics are the in-process run's
/// and ok requires trace_identical; with faults or in realtime the headline is the CAN run's
/// own safety summary.
sim::hil::RunResult run_hil(const sim::hil::Scenario& s, const sim::hil::RunOptions& opts);
}  // namespace sim::can
