// FlutterController<float> on the target, compared with the host double reference
// (wing_reference.inc, provenance: tests/unit/wing/target_reference_test.cpp). Tolerance:
// on the host the float controller tracks the double one on this sequence within 1e-3 of
// max |beta_d| (WingController.FloatTracksDouble); 2e-3 here.
#include "fwtest/fwtest.hpp"
#include "wing_reference_inputs.hpp"

namespace {
const double kRef[wing_ref::kNumRef][2] = {
#include "wing_reference.inc"
};
}  // namespace

TEST(WingTarget, FloatStepMatchesHostDoubleReference) {
  fw::wing::FlutterController<float> c(wing_ref::params());  // init: design in double, cast once
  double scale = 0.0;
  for (const auto& r : kRef) scale = scale < (r[0] < 0 ? -r[0] : r[0]) ? (r[0] < 0 ? -r[0] : r[0]) : scale;
  ASSERT_GT(scale, 1e-3);
  int n = 0;
  for (int k = 0; k < wing_ref::kSteps; ++k) {
    const auto o = c.step(wing_ref::input_at<float>(k), 1e-3f);
    ASSERT_TRUE(o.ok);
    if ((k + 1) % wing_ref::kEvery == 0) {
      EXPECT_NEAR(static_cast<double>(o.beta_d), kRef[n][0], 2e-3 * scale);
      EXPECT_NEAR(static_cast<double>(o.flap_cmd), kRef[n][1], 2e-3 * scale + 1e-4);
      ++n;
    }
  }
  EXPECT_EQ(n, wing_ref::kNumRef);
}
