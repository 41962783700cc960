// Scenarios timing_record can record. Each system adds one record_<scenario>() in its own
// <sys>_record.cpp, listed in record_main.cpp behind SIM_TIMING_HAS_<SYS>.
#pragma once

#include "sim/timing/recording.hpp"

namespace sim::timing {
Recording record_fixture(std::size_t steps);
}  // namespace sim::timing
