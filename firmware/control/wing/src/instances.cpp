// The wing controller for the host's scalars, compiled once (fw/core/core_instances.hpp).
#include "fw/control/wing/flutter_controller.hpp"

namespace fw::wing {
FW_CORE_INSTANCES(AdaptiveBackstepping, WingFixed);
FW_CORE_INSTANCES(FlutterController, WingFixed);
}  // namespace fw::wing
