// How the controller cores are compiled: on the target inline in the node's translation unit,
// on the host once per scalar.
//
// Each core is a class template over its scalar. Its step(), configure() and the other large
// members are defined below the class, marked FW_CORE_INLINE:
//  - on the target (FW_CORES_EXPLICIT not defined) FW_CORE_INLINE is `inline`, so a member
//    defined below the class is exactly what a member defined inside it is, and every image's
//    code (its instruction counts, its float results) does not depend on where a body is
//    written;
//  - on the host (the build defines FW_CORES_EXPLICIT for every unit that uses a core) the
//    members are not inline, each core's header declares the instantiations for the host's
//    scalars `extern template` (FW_CORE_EXTERN_INSTANCES), and one source file per system
//    defines them (FW_CORE_INSTANCES). A test, scenario or tool that steps a core calls the one
//    compiled copy instead of instantiating and optimising the core again: the host tree's
//    compile time is spent once per core and scalar, not once per unit that uses it.
// A scalar outside the list (fw::Counted<double>, the flop counter) is instantiated implicitly
// where it is used, as any template; the results are the same either way (the host's double and
// float arithmetic does not depend on inlining).
#pragma once

#include "fw/core/fixed_formats.hpp"

#if defined(FW_CORES_EXPLICIT)
#define FW_CORE_INLINE
#else
#define FW_CORE_INLINE inline
#endif

#if defined(FW_CORES_EXPLICIT)
// CORE names a class template and FIXED a type in a template argument list: neither can be
// parenthesised there.
// NOLINTBEGIN(bugprone-macro-parentheses)
/// The host's scalars of a core whose fixed-point format is FIXED (fw::RobotFixed, ...).
#define FW_CORE_EXTERN_INSTANCES(CORE, FIXED) \
  extern template class CORE<double>;         \
  extern template class CORE<float>;          \
  extern template class CORE<FIXED>
#define FW_CORE_INSTANCES(CORE, FIXED) \
  template class CORE<double>;         \
  template class CORE<float>;          \
  template class CORE<FIXED>
// NOLINTEND(bugprone-macro-parentheses)
#else
#define FW_CORE_EXTERN_INSTANCES(CORE, FIXED) static_assert(true, "")
#endif
