// The UUV controller for the host's scalars, compiled once (fw/core/core_instances.hpp).
#include "fw/control/uuv/robust_tracking.hpp"

namespace fw::uuv {
FW_CORE_INSTANCES(RobustTracking, UuvFixed);
}  // namespace fw::uuv
