// Status of a robot controller step: the common fw::StepStatus (fw/core/step_status.hpp). A
// step that cannot produce a meaningful torque returns a non-kOk status and a zero torque
// (never NaN) and leaves the controller state as it was; the node turns that into its safe
// state. Robot reasons: kBadPeriod (Params::dt not > 0 or not finite), kBadInput (non-finite
// q or q̇), kSingularJacobian, kFieldSingular, kOutsideFreeSpace, kNonFinite.
#pragma once

#include "fw/core/step_status.hpp"

namespace fw::robot {

using Status = fw::StepStatus;
using fw::to_string;

}  // namespace fw::robot
