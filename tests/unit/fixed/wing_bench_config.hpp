// Shared by the host replay test (wing_replay_test.cpp, which generates the tables) and the
// target bench (wing_bench_test.cpp): table ranges.
#pragma once

// wing-u20: periods 0..1999 (the first 2 s of the regulation from alpha = 0.1 rad).
#define WING_U20_FROM 0
#define WING_U20_PERIODS 2000
// wing-u15-lco: periods 13000..15999: 2 s of the open-loop LCO (the bench's node starts from
// zero filters here, the host's double node from t = 0; the difference decays as e^{-8t} t^3,
// ~1e-4 after 2 s), then the first second after the switch-on at 15000. The deviation is taken
// from period 15000 on.
#define WING_LCO_FROM 13000
#define WING_LCO_PERIODS 3000
#define WING_LCO_COMPARE_FROM 2000  ///< row of period 15000

// Host open-loop replay bounds (fixed_wing_replay_test), measured with margin (docs/fixed/wing.md).
#define WING_U20_MAX_DCMD_URAD 5000  ///< measured 2097 µrad (period 2199)
#define WING_U15_MAX_DE2 2.0         ///< measured 0.90 (a gate flip in the saturated switch-on)
#define WING_U15_LATE_MAX_DCMD_URAD 8000  ///< from t = 20 s: measured 2728 µrad (float 1)

// Bench bounds (fixed_wing_bench_test, host and target), measured with margin.
#define WING_BENCH_U20_MAX_URAD 5000  // measured 1887 µrad (host fixed; float 11)
#define WING_BENCH_LCO_MAX_URAD 20000  // measured 7725 µrad (host fixed; float 5012) in the first second after switch-on
