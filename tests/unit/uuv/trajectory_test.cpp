// p_d(t) of (4.47) and its derivatives: each one against a central difference of the one
// before, over the whole 120 s run.
#include <gtest/gtest.h>

#include "fw/control/uuv/trajectory.hpp"

TEST(UuvTrajectory, DerivativesMatchFiniteDifferences) {
  const fw::uuv::SoftStartSine<double> tr;
  const double h = 1e-4;
  double worst = 0.0;
  for (double t = 0.0; t <= 120.0; t += 0.37) {
    const auto a = tr.at(t + h);
    const auto b = tr.at(t - h);
    const auto c = tr.at(t);
    worst = std::max(worst, ((a.pd - b.pd) / (2 * h) - c.pd1).cwiseAbs().maxCoeff());
    worst = std::max(worst, ((a.pd1 - b.pd1) / (2 * h) - c.pd2).cwiseAbs().maxCoeff());
    worst = std::max(worst, ((a.pd2 - b.pd2) / (2 * h) - c.pd3).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-8);
  const auto r0 = tr.at(0.0);
  EXPECT_EQ(r0.pd.norm(), 0.0);  // soft start: pd(0) = pd'(0) = 0
  EXPECT_EQ(r0.pd1.norm(), 0.0);
  const auto r = tr.at(50.0);
  EXPECT_NEAR(r.pd(0), std::sin(5.0) * (1.0 - std::exp(-25.0)), 1e-15);
  EXPECT_EQ(r.pd(0), r.pd(2));
}
