// Status of a robot controller step. A step that cannot produce a meaningful torque returns
// a non-kOk status and a zero torque (never NaN); the node turns that into its safe state.
#pragma once

#include <cstdint>

namespace fw::robot {

enum class Status : std::uint8_t {
  kOk = 0,
  kBadInput = 1,          ///< non-finite q, q̇ or dt <= 0
  kSingularJacobian = 2,  ///< |det J| below Params::min_abs_det (arm stretched/folded)
  kFieldSingular = 3,     ///< velocity field undefined (end effector at the contour centre)
  kOutsideFreeSpace = 4,  ///< navigation function undefined (inside an obstacle / outside workspace)
  kNonFinite = 5,         ///< an intermediate result was not finite (defensive)
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kBadInput: return "bad_input";
    case Status::kSingularJacobian: return "singular_jacobian";
    case Status::kFieldSingular: return "field_singular";
    case Status::kOutsideFreeSpace: return "outside_free_space";
    case Status::kNonFinite: return "non_finite";
  }
  return "?";
}

}  // namespace fw::robot
