// The robot controllers for the host's scalars, compiled once (fw/core/core_instances.hpp).
#include "fw/control/robot/adaptive_navigation.hpp"
#include "fw/control/robot/adaptive_velocity_field.hpp"

namespace fw::robot {
FW_CORE_INSTANCES(AdaptiveVelocityField, RobotFixed);
FW_CORE_INSTANCES(AdaptiveNavigation, RobotFixed);
}  // namespace fw::robot
