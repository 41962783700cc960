// The fixed-point format of each system's controller on the Cortex-M3, chosen from
// the ranges measured in the host scenarios (docs/fixed_point.md, "Q formats"). Named here, in
// core, so that a scenario's `--scalar fixed` dispatch is one line
// (`if (scalar == "fixed") return run<fw::UuvFixed>(...)`) and the M3 images and the host runs
// use the same type. Each can be overridden at configure time (-DFW_<SYS>_FIXED_FRAC=n) to
// explore other formats without touching the sources.
#pragma once

#ifndef FW_ROBOT_FIXED_FRAC
#define FW_ROBOT_FIXED_FRAC 16
#endif
#ifndef FW_WING_FIXED_FRAC
#define FW_WING_FIXED_FRAC 16
#endif
#ifndef FW_UUV_FIXED_FRAC
#define FW_UUV_FIXED_FRAC 13
#endif

namespace fw {
template <int F>
class Fixed;
using RobotFixed = Fixed<FW_ROBOT_FIXED_FRAC>;
using WingFixed = Fixed<FW_WING_FIXED_FRAC>;
using UuvFixed = Fixed<FW_UUV_FIXED_FRAC>;
}  // namespace fw
