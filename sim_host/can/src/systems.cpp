#include "sim/can/systems.hpp"

namespace sim::can {
void register_all() {
  static bool done = false;
  if (done) return;
  done = true;
  register_fixture();
#ifdef SIM_CAN_HAS_ROBOT
  register_robot();
#endif
#ifdef SIM_CAN_HAS_WING
  register_wing();
#endif
#ifdef SIM_CAN_HAS_UUV
  register_uuv();
#endif
}
}  // namespace sim::can
