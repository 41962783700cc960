// Registration of the CAN scenarios of every configured system: the fixture
// (sim_host/can/src/sys_fixture.cpp) and each system's scenario table
// (sim_host/scenarios/<sys>/register.cpp).
#pragma once

namespace sim::can {
void register_fixture();
void register_robot();
void register_wing();
void register_uuv();
/// All of the above that are compiled in (SIM_CAN_HAS_<SYS>).
void register_all();
}  // namespace sim::can
