// Result of one controller step, the same type for every controller core (robot, wing, UUV)
// and their nodes. kOk: the output is valid and the core's state advanced. Any other value:
// the step was refused, the output is the core's safe output (zero commands, never NaN) and
// the core's state is exactly what it was before the step. The value says why.
// The numeric values are part of the trace format (the robot trace's "status" column): new
// reasons are appended, existing values never change.
#pragma once

#include <cstdint>

namespace fw {

enum class StepStatus : std::uint8_t {
  kOk = 0,
  kBadInput = 1,          ///< a non-finite input
  kSingularJacobian = 2,  ///< robot: |det J| below Params::min_abs_det (arm stretched/folded)
  kFieldSingular = 3,     ///< robot: velocity field undefined (end effector at the contour centre)
  kOutsideFreeSpace = 4,  ///< robot: navigation function undefined (inside an obstacle / outside the workspace)
  kNonFinite = 5,         ///< finite input, but the output or the new state was not finite
  kBadAttitude = 6,       ///< UUV: the attitude quaternion cannot be normalised (norm ~ 0)
  kBadPeriod = 7,         ///< the configured control period Params::dt is not > 0 or not finite
  kImplausible = 8,       ///< node: a measurement outside its plausibility range (wing)
};

inline const char* to_string(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kBadInput: return "bad_input";
    case StepStatus::kSingularJacobian: return "singular_jacobian";
    case StepStatus::kFieldSingular: return "field_singular";
    case StepStatus::kOutsideFreeSpace: return "outside_free_space";
    case StepStatus::kNonFinite: return "non_finite";
    case StepStatus::kBadAttitude: return "bad_attitude";
    case StepStatus::kBadPeriod: return "bad_period";
    case StepStatus::kImplausible: return "implausible";
  }
  return "?";
}

}  // namespace fw
