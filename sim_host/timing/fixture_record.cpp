// The replay fixture in closed loop with a two-joint pendulum (double, RK4-free Euler
// substeps: the fixture checks the machinery, not the physics).
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include <cmath>
#include <memory>

#include "../../tests/target/common/replay/fixture_rig.hpp"
#include "record_registry.hpp"

namespace sim::timing {

Recording record_fixture(std::size_t steps) {
  Recording rec;
  rec.name = "fixture";
  rec.n_in = replay::FixtureRig::kIn;
  rec.n_out = replay::FixtureRig::kOut;
  fw::timing::NullClock clk;
  auto rig = std::make_unique<replay::FixtureRig::Rig<double>>(clk);
  double q[2] = {0.2, -0.1}, dq[2] = {0.0, 0.0};
  std::int32_t w[2], u[2];
  for (std::size_t k = 0; k < steps; ++k) {
    for (int i = 0; i < 2; ++i) w[i] = static_cast<std::int32_t>(std::lround(q[i] / (2.0 * M_PI) * 4096.0));
    rig->set_input(w);
    rig->run(static_cast<std::uint32_t>(k));
    rig->output(u);
    rec.in.insert(rec.in.end(), w, w + 2);
    rec.out.insert(rec.out.end(), u, u + 2);
    for (int sub = 0; sub < 10; ++sub) {
      for (int i = 0; i < 2; ++i) {
        const double tau = 1e-3 * u[i];
        const double ddq = (tau - 0.05 * dq[i] - 9.81 * 0.3 * 0.5 * std::cos(q[i])) / 0.1;
        dq[i] += 1e-4 * ddq;
        q[i] += 1e-4 * dq[i];
      }
    }
  }
  return rec;
}

}  // namespace sim::timing
