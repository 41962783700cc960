// Scenarios timing_record can record: one record_/replay_ pair per scenario, defined in
// fixture_record.cpp and <sys>_record.cpp (built when the system is configured).
#pragma once

#include "sim/timing/recording.hpp"

namespace sim::timing {
Recording record_fixture(std::size_t steps);
HostReplay replay_fixture(const Recording& r);
#ifdef SIM_TIMING_HAS_ROBOT
Recording record_robot_vfc(std::size_t steps);
Recording record_robot_nf(std::size_t steps);
HostReplay replay_robot_vfc(const Recording& r);
HostReplay replay_robot_nf(const Recording& r);
#endif
#ifdef SIM_TIMING_HAS_WING
Recording record_wing_u20(std::size_t steps);
Recording record_wing_u15_lco(std::size_t steps);
HostReplay replay_wing(const Recording& r);
#endif
#ifdef SIM_TIMING_HAS_UUV
Recording record_uuv_track(std::size_t steps);
HostReplay replay_uuv(const Recording& r);
}  // namespace sim::timing
#include "../../tests/target/common/replay/uuv_rig.hpp"
namespace sim::timing {
replay::UuvParamsD uuv_params();
#endif
}  // namespace sim::timing
