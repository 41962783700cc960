// The UUV node's configuration is the firmware's (fw/app/uuv_config.hpp): the controller
// parameters the simulator derives for uuv-track from its configuration and plant
// (sim::uuv::controller_params(scenario_config())) must equal uuv_config::track_params,
// bit for bit in double, float and the UUV's fixed-point format, and the scenario's loop
// rate must be the firmware's.
#include <gtest/gtest.h>

#include <cstring>

#include "fw/app/uuv_config.hpp"
#include "fw/core/fixed_formats.hpp"
#include "sim/uuv/track.hpp"

namespace uc = fw::app::uuv_config;

namespace {

template <typename S>
bool same(S a, S b) {
  return std::memcmp(&a, &b, sizeof(S)) == 0;
}

template <typename S>
void expect_same_params(const typename fw::uuv::RobustTracking<S>::Params& a,
                        const typename fw::uuv::RobustTracking<S>::Params& b) {
#define UUV_CFG_EQ(f) EXPECT_TRUE(same<S>(a.f, b.f)) << #f << ": " << static_cast<double>(a.f) << " vs " << static_cast<double>(b.f)
  UUV_CFG_EQ(kr);
  UUV_CFG_EQ(kz);
  UUV_CFG_EQ(mu);
  UUV_CFG_EQ(delta1);
  UUV_CFG_EQ(eps);
  UUV_CFG_EQ(eps1);
  UUV_CFG_EQ(eps2);
  for (int i = 0; i < 3; ++i) {
    UUV_CFG_EQ(m[i]);
    UUV_CFG_EQ(j[i]);
    UUV_CFG_EQ(rho1_c[i]);
    UUV_CFG_EQ(u2_max[i]);
  }
  for (int i = 0; i < 6; ++i) UUV_CFG_EQ(th1_hat[i]);
  for (int i = 0; i < 9; ++i) UUV_CFG_EQ(th2_hat[i]);
  for (int i = 0; i < 4; ++i) UUV_CFG_EQ(rho2_c[i]);
  UUV_CFG_EQ(rho2_ud);
  UUV_CFG_EQ(tau_v);
  UUV_CFG_EQ(tau_w);
  UUV_CFG_EQ(tau_p);
  UUV_CFG_EQ(g1_max);
  UUV_CFG_EQ(g2_max);
  UUV_CFG_EQ(u1_max);
  UUV_CFG_EQ(dt);
#undef UUV_CFG_EQ
}

}  // namespace

TEST(UuvConfig, ScenarioRunsAtTheFirmwareRate) {
  const sim::uuv::TrackConfig c = sim::uuv::scenario_config();
  EXPECT_EQ(c.rate_hz, uc::kRateHz);
  EXPECT_EQ(1.0 / c.rate_hz, uc::kDt);
  EXPECT_EQ(uc::kPeriodUs, 2500U);
  EXPECT_EQ(uc::kStepBudgetNs, 1250000U);
}

TEST(UuvConfig, SimulatorParametersEqualTheFirmwares) {
  const sim::uuv::TrackConfig c = sim::uuv::scenario_config();
  {
    SCOPED_TRACE("double");
    expect_same_params<double>(sim::uuv::controller_params<double>(c), uc::track_params<double>());
  }
  {
    SCOPED_TRACE("float");
    expect_same_params<float>(sim::uuv::controller_params<float>(c), uc::track_params<float>());
  }
  {
    SCOPED_TRACE("fixed");
    expect_same_params<fw::UuvFixed>(sim::uuv::controller_params<fw::UuvFixed>(c), uc::track_params<fw::UuvFixed>());
  }
}
