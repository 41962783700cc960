// The replay fixture in closed loop with a two-joint pendulum (double, Euler substeps: the
// fixture checks the machinery, not the physics).
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include <cmath>
#include <memory>

#include "../../tests/target/common/replay/fixture_rig.hpp"
#include "record_registry.hpp"

namespace sim::timing {

Recording record_fixture(std::size_t steps) {
  double q[2] = {0.2, -0.1}, dq[2] = {0.0, 0.0};
  return record_closed_loop<replay::FixtureRig>(
      "fixture", steps, replay::FixtureRig::Config{},
      [&](std::size_t, std::int32_t* w) {
        for (int i = 0; i < 2; ++i) w[i] = static_cast<std::int32_t>(std::lround(q[i] / (2.0 * M_PI) * 4096.0));
      },
      [&](std::size_t, const std::int32_t* u) {
        for (int sub = 0; sub < 10; ++sub) {
          for (int i = 0; i < 2; ++i) {
            const double tau = 1e-3 * u[i];
            const double ddq = (tau - 0.05 * dq[i] - 9.81 * 0.3 * 0.5 * std::cos(q[i])) / 0.1;
            dq[i] += 1e-4 * ddq;
            q[i] += 1e-4 * dq[i];
          }
        }
      });
}

HostReplay replay_fixture(const Recording& r) { return host_replay<replay::FixtureRig>(r, replay::FixtureRig::Config{}); }

}  // namespace sim::timing
