// Shared machinery of `hil run` / `hil demo`: output directory, summary.json, plots,
// the demo summary table.
#pragma once

#include <string>

#include "registry.hpp"

namespace sim::hil {

/// Create opts.out_dir, run the scenario, write DIR/summary.json, print the headline.
RunResult run_one(const Scenario& s, const RunOptions& opts);

/// Every registered scenario into opts.out_dir/<name>, then a summary table.
int run_demo(const Registry& reg, const RunOptions& opts);

/// Run `/usr/bin/python3 sim_host/plots/<script> <dir>` if plots are wanted and python with
/// matplotlib is available; returns false (with a message) otherwise. Never fatal.
bool make_plots(const std::string& script, const std::string& dir, const RunOptions& opts);

}  // namespace sim::hil
