// Output-feedback form of the wing model (3.7)-(3.9), (B.2): derived transformation proven
// against the physical model; beta's = transfer-function numerator; analysis numbers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "fw/control/wing/output_feedback_model.hpp"
#include "wing_analysis.hpp"
#include "wing_plant.hpp"

using fw::wing::WingParams;

// beta2..4 are the numerator of alpha(s)/u_beta(s) = c (sI - Az)^-1 bu, d1..d4 its denominator.
TEST(WingModel, BetasAreTransferFunctionNumerator) {
  for (double U : {10.0, 15.0, 20.0}) {
    const WingParams p;
    const auto lm = fw::wing::linearize(p, U);
    const auto of = fw::wing::derive_output_feedback(p, U);
    for (std::complex<double> s : {std::complex<double>(0.3, 1.0), std::complex<double>(-2.0, 7.0),
                                   std::complex<double>(5.0, -3.0)}) {
      const Eigen::Matrix4cd M = s * Eigen::Matrix4cd::Identity() - lm.Az.cast<std::complex<double>>();
      const Eigen::Vector4cd xs = M.partialPivLu().solve(lm.bu.cast<std::complex<double>>());
      const std::complex<double> g = xs(1);  // alpha component
      const std::complex<double> num = of.beta2() * s * s + of.beta3() * s + of.beta4();
      const std::complex<double> den = s * s * s * s + of.d(0) * s * s * s + of.d(1) * s * s + of.d(2) * s + of.d(3);
      EXPECT_LT(std::abs(g - num / den), 1e-10 * std::abs(g)) << "U=" << U;
    }
  }
}

// Appendix B: |beta2| = 0.1655 and |beta4| = 50.4645 reproduce; beta3 does not (see docs/wing.md).
TEST(WingModel, AppendixBComparison) {
  const auto of = fw::wing::derive_output_feedback(WingParams{}, 20.0);
  EXPECT_NEAR(std::fabs(of.beta2()), 0.1655, 5e-5);
  EXPECT_NEAR(std::fabs(of.beta4()), 50.4645, 5e-4);
  EXPECT_NEAR(of.beta3(), -1.0500, 5e-4);  // thesis: 0.6275
  // beta3 = b2 * (rho U b cla-type damping) depends on U; |beta3| = 0.6275 would need U ~ 12
  const auto zd = sim::wing::zero_dynamics(of.beta2(), of.beta3(), of.beta4());
  EXPECT_NEAR(zd[0].real(), -3.1717, 1e-3);
  EXPECT_NEAR(std::fabs(zd[0].imag()), 17.170, 1e-2);
  // the thesis's Re = -1.8958 is -0.6275 / (2 * 0.1655); its Im 5.7458 = sqrt(4 b2 b4 - b3^2) undivided
  EXPECT_NEAR(-0.6275 / (2 * 0.1655), -1.8958, 1e-4);
  EXPECT_NEAR(std::sqrt(4 * 0.1655 * 50.4645 - 0.6275 * 0.6275), 5.7458, 2e-3);
  EXPECT_NE(of.obs_det, 0.0);
}

TEST(WingModel, OpenLoopBoundaryIsDivergence) {
  const auto b = sim::wing::stability_boundary(WingParams{}, 0.5, 60.0);
  ASSERT_TRUE(b.found);
  EXPECT_EQ(b.kind, "divergence");
  EXPECT_NEAR(b.U, 14.18, 0.01);
  // static divergence of the pitch spring alone: kappa1 = rho U^2 b^2 cma
  const WingParams p;
  EXPECT_NEAR(b.U, std::sqrt(p.kappa[0] / (p.rho * p.b * p.b * p.cma())), 0.01);
}

// The transformed model (3.7) with W theta (B.2) reproduces the physical nonlinear model's
// y(t) = alpha(t) from x(0) = T z(0), with a flap input, at U = 15 and 20.
TEST(WingModel, TransformedModelReproducesPhysicalOutput) {
  for (double U : {15.0, 20.0}) {
    sim::wing::PlantConfig pc;
    pc.U = U;
    pc.servo = false;
    pc.alpha0 = 0.1;
    pc.substeps = 10;
    sim::wing::WingPlant plant(pc);
    const auto of = fw::wing::derive_output_feedback(pc.wing, U);
    fw::Vec4<double> z0;
    z0 << pc.h0, pc.alpha0, pc.hd0, pc.alphad0;
    fw::Vec4<double> x = of.T * z0;
    const double dt = 1e-3, h = dt / pc.substeps;
    double max_err = 0.0, max_y = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const double beta = 0.05 * std::sin(3.0 * k * dt);
      hal::WingActuatorMsg m;
      m.flap_cmd_urad = static_cast<std::int32_t>(std::lround(beta * 1e6));
      plant.actuate(m);
      const double ub = U * U * plant.command();
      for (int i = 0; i < pc.substeps; ++i) {
        auto f = [&](const fw::Vec4<double>& xx) { return fw::wing::output_feedback_rhs(of, xx, ub); };
        const fw::Vec4<double> k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
        x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      plant.advance(dt);
      max_err = std::max(max_err, std::fabs(plant.z()[1] - x(0)));
      max_y = std::max(max_y, std::fabs(plant.z()[1]));
    }
    EXPECT_GT(max_y, 0.1) << "the run must be nonlinear";
    EXPECT_LT(max_err, 1e-8) << "U=" << U << " max |alpha - x1| = " << max_err;
  }
}
