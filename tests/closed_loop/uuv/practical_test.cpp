// The practical configuration (fw/control/uuv/practical.hpp, sim::uuv::practical_config())
// on the real vehicle's actuator limits, double and fixed point, over the first 40 s of the
// thesis trajectory (start-up, the first velocity reversal at 15.7 s and the flip that
// follows it at ~27 s): no command on its limit, the body-rate bound, the |ep| ball. The
// same checks applied to the thesis gains (4.49) fail, on the real vehicle and on the
// thesis's 2e5 N m limits alike (docs/uuv.md "Practical configuration").
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "fw/control/uuv/practical.hpp"
#include "sim/uuv/track.hpp"

namespace {

using sim::uuv::TrackConfig;
using sim::uuv::TrackSummary;
namespace pr = fw::uuv::practical;

constexpr double kDuration = 40.0;
constexpr double kSettle = 20.0;

TrackConfig bounded(TrackConfig c, const std::string& scalar) {
  c.scalar = scalar;
  c.duration_s = kDuration;
  c.settle_s = kSettle;
  return c;
}

/// The practical limits: what fails (empty = all hold).
std::vector<std::string> violations(const TrackSummary& s) {
  std::vector<std::string> v;
  if (!s.finite) v.push_back("non-finite");
  if (s.safe_periods != 0) v.push_back("safe periods");
  if (s.sat_u1_s > 0.0) v.push_back("thrust on its limit " + std::to_string(s.sat_u1_s) + " s");
  if (s.sat_u2_s > 0.0) v.push_back("torque on its limit " + std::to_string(s.sat_u2_s) + " s");
  if (s.max_u2 > pr::kTorqueMaxNm) v.push_back("torque " + std::to_string(s.max_u2) + " N m beyond the vehicle's");
  if (s.max_w > pr::kRateBoundRadps) v.push_back("body rate " + std::to_string(s.max_w) + " rad/s");
  if (s.ss_max_ep > pr::kBallM) v.push_back("steady |ep| " + std::to_string(s.ss_max_ep) + " m");
  return v;
}

void print(const char* what, const TrackSummary& s) {
  std::printf("[uuv-practical] %s: steady max |ep| %.1f mm, torque saturated %.2f s, max |u2| %.1f N m, "
              "max |w| %.3f rad/s, rms |u2| (t >= %.0f s) %.2f N m\n",
              what, 1e3 * s.ss_max_ep, s.sat_u2_s, s.max_u2, s.max_w, kSettle, s.ss_rms_u2);
}

}  // namespace

TEST(UuvPractical, DoubleWithinVehicleLimits) {
  const TrackSummary s = sim::uuv::run_track(bounded(sim::uuv::practical_config(), "double"), "");
  print("practical, double", s);
  EXPECT_EQ(s.periods, static_cast<long>(kDuration * 400.0));
  EXPECT_TRUE(violations(s).empty()) << violations(s).front();
  // The ball is the bias of the error argument (docs/uuv.md): within 10 % of its prediction.
  EXPECT_NEAR(s.ss_max_ep, s.predicted_ep_delta, 0.1 * s.predicted_ep_delta);
}

TEST(UuvPractical, FixedWithinVehicleLimits) {
  const TrackSummary s = sim::uuv::run_track(bounded(sim::uuv::practical_config(), "fixed"), "");
  const TrackSummary d = sim::uuv::run_track(bounded(sim::uuv::practical_config(), "double"), "");
  print("practical, fixed", s);
  EXPECT_TRUE(violations(s).empty()) << violations(s).front();
  EXPECT_NEAR(s.max_w, d.max_w, 0.1 * d.max_w);  // rates as in double
  EXPECT_NEAR(s.ss_max_ep, d.ss_max_ep, 0.05 * d.ss_max_ep);
}

// The same checks on the thesis gains: on the real vehicle the torque and thrust bind and
// |ep| leaves the ball; on the thesis's own limits (2e5 N m) the body rates are ~25 rad/s.
TEST(UuvPractical, ThesisGainsViolateTheLimits) {
  for (const char* scalar : {"double", "fixed"}) {
    TrackConfig real = sim::uuv::scenario_config();
    real.plant.u1_max = pr::kThrustMaxN;
    for (double& u : real.plant.u2_max) u = pr::kTorqueMaxNm;
    const TrackSummary a = sim::uuv::run_track(bounded(real, scalar), "");
    print((std::string("thesis gains, real vehicle, ") + scalar).c_str(), a);
    EXPECT_FALSE(violations(a).empty());
    EXPECT_GT(a.sat_u2_s, 1.0);
    const TrackSummary b = sim::uuv::run_track(bounded(sim::uuv::scenario_config(), scalar), "");
    print((std::string("thesis gains, thesis limits, ") + scalar).c_str(), b);
    EXPECT_FALSE(violations(b).empty());
    EXPECT_GT(b.max_w, 10.0 * pr::kRateBoundRadps);
  }
}
