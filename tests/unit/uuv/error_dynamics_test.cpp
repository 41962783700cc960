// The open-loop error dynamics (4.8), (4.10), (4.12) and the closed loops (4.23), (4.31)
// match the plant: central differences of ep, ev, r, z along the plant's flow (inputs held)
// against the formulas, at states of a closed-loop run of the thesis scenario.
#include <gtest/gtest.h>

#include <cmath>

#include "uuv_test_support.hpp"

namespace {

using sim::uuv::Plant;
using sim::uuv::PlantState;
using uuvtest::Ctl;
using V3 = fw::Vec3<double>;
using M3 = fw::Mat3<double>;

struct Flow {
  sim::uuv::PlantParams pp;
  Ctl::Params P;
  double t;
  PlantState x;
  double u1;
  V3 u2;
  Ctl::Terms<double> at(double s) const {
    const PlantState y = Plant::integrate(pp, x, u1, u2, s, 4);
    const Ctl::Input in = uuvtest::input_of(y, t + s);
    return Ctl::ubar1_terms<double>(P, y.q, in.p, in.v, in.ref.pd, in.ref.pd1, in.ref.pd2);
  }
  PlantState state_at(double s) const { return Plant::integrate(pp, x, u1, u2, s, 4); }
};

double rel(const V3& fd, const V3& f) { return (fd - f).norm() / (1.0 + f.norm()); }

const std::vector<double> kTimes = {0.001, 0.05, 0.4, 2.0, 17.4, 33.0, 90.0};

}  // namespace

TEST(UuvErrorDynamics, OpenLoopMatchesPlant_4_8_4_10_4_12) {
  sim::uuv::TrackConfig cfg;
  const auto rows = uuvtest::closed_loop_samples(cfg, kTimes);
  ASSERT_EQ(rows.size(), kTimes.size());
  const double h = 1e-5;
  for (const auto& row : rows) {
    Flow f{cfg.plant, uuvtest::params_of(cfg), row.t, row.x, row.u1, V3(row.u2[0], row.u2[1], row.u2[2])};
    const auto tp = f.at(h), tm = f.at(-h), t0 = f.at(0.0);
    const V3 dep = (tp.ep - tm.ep) / (2 * h), dev = (tp.ev - tm.ev) / (2 * h), dr = (tp.r - tm.r) / (2 * h);
    const auto& x = row.x;
    const auto ref = fw::uuv::SoftStartSine<double>{}.at(row.t);
    const M3 rt = fw::rotation_transpose(x.q);
    const M3 sw = fw::skew(x.w);
    const V3 minv(1.0 / cfg.plant.m[0], 1.0 / cfg.plant.m[1], 1.0 / cfg.plant.m[2]);
    const M3 Mi = minv.asDiagonal();
    const M3 I = M3::Identity();
    const V3 h_v = Plant::h_of(cfg.plant, x.v);
    const V3 b1u1(row.u1, 0.0, 0.0);
    const V3 delta(cfg.delta1, 0.0, 0.0);
    const V3 ep_dot = -sw * t0.ep + Mi * t0.ev + (Mi - I) * rt * ref.pd1;                          // (4.8)
    const V3 ev_dot = -sw * t0.ev + h_v - rt * ref.pd2 + b1u1;                                       // (4.10)
    const V3 r_dot = -sw * t0.r + b1u1 + sw * delta + h_v + cfg.mu * Mi * t0.ev - rt * ref.pd2 +
                     cfg.mu * (Mi - I) * rt * ref.pd1;                                             // (4.12)
    EXPECT_LT(rel(dep, ep_dot), 1e-6) << "(4.8) t=" << row.t;
    EXPECT_LT(rel(dev, ev_dot), 1e-6) << "(4.10) t=" << row.t;
    EXPECT_LT(rel(dr, r_dot), 1e-6) << "(4.12) t=" << row.t;
    // A wrong sign of the rotation term is caught: the test can fail.
    const V3 ep_dot_wrong = sw * t0.ep + Mi * t0.ev + (Mi - I) * rt * ref.pd1;
    if (x.w.norm() * t0.ep.norm() > 1e-6) {
      EXPECT_GT(rel(dep, ep_dot_wrong), 1e-6);
    }
  }
}

// (4.23): with u1 = u_bar1(0) and z = w - Bz u_bar1, the r-dynamics close to
// r_dot = -kr r - S(w) r - M^-1 ep + Bd Bz z + Y1 th1_tilde - g1 r (g1: the capped robust gain).
// (4.31): with th2_hat = th2 (guess 1), J z_dot = -kz z - Bz' Bd' r - g2 z.
TEST(UuvErrorDynamics, ClosedLoop_4_23_4_31) {
  for (double guess : {0.5, 1.0}) {
    sim::uuv::TrackConfig cfg;
    cfg.guess = guess;
    const auto rows = uuvtest::closed_loop_samples(cfg, kTimes);
    ASSERT_EQ(rows.size(), kTimes.size());
    const double h = 2e-6;  // truncation of the central difference ~h^2 x''' dominates (4.31)
    for (const auto& row : rows) {
      Ctl::Params P = uuvtest::params_of(cfg);
      P.u1_max = 1e12;
      for (double& u : P.u2_max) u = 1e12;
      Ctl ctl(P);
      const Ctl::Output o = ctl.step(uuvtest::input_of(row.x, row.t));
      ASSERT_TRUE(o.status == fw::StepStatus::kOk);
      Flow f{cfg.plant, P, row.t, row.x, o.u1, o.u2};
      const auto tp = f.at(h), tm = f.at(-h);
      const V3 dr = (tp.r - tm.r) / (2 * h);
      const auto& x = row.x;
      const V3 minv(1.0 / cfg.plant.m[0], 1.0 / cfg.plant.m[1], 1.0 / cfg.plant.m[2]);
      M3 bdbz;
      bdbz << 0, 0, 0, 0, 0, cfg.delta1, 0, -cfg.delta1, 0;
      sim::uuv::PlantParams hat = cfg.plant;
      for (int i = 0; i < 6; ++i) hat.h[i] = guess * cfg.plant.h[i];
      const V3 y1th = Plant::h_of(cfg.plant, x.v) - Plant::h_of(hat, x.v);
      const double eps = P.eps;
      const double vs = std::sqrt(x.v.squaredNorm() + eps);
      const double rho_s = Ctl::rho1(P, vs), rho_m = Ctl::rho1(P, vs - std::sqrt(eps));
      const double rm = std::sqrt(o.r.squaredNorm() + eps) - std::sqrt(eps);
      const double g1 = std::min(rho_s * rho_s / (rho_m * rm + P.eps1), P.g1_max);
      const V3 r_dot = -P.kr * o.r - fw::skew(x.w) * o.r - minv.asDiagonal() * o.ep + bdbz * o.z + y1th - g1 * o.r;
      EXPECT_LT(rel(dr, r_dot), 1e-6) << "(4.23) guess " << guess << " t=" << row.t;
      if (guess == 1.0) {
        auto zf = [&](double s) {
          const PlantState y = f.state_at(s);
          const auto tt = f.at(s);
          V3 z = y.w;
          z(1) -= tt.ubar1(1);
          z(2) -= tt.ubar1(2);
          return z;
        };
        const V3 dz = (zf(h) - zf(-h)) / (2 * h);
        const V3 jdz(cfg.plant.j[0] * dz(0), cfg.plant.j[1] * dz(1), cfg.plant.j[2] * dz(2));
        const double ws = std::sqrt(x.w.squaredNorm() + eps);
        const double ud = std::hypot(o.ubar1_dot(1), o.ubar1_dot(2));
        const double r2s = Ctl::rho2(P, ws, ud), r2m = Ctl::rho2(P, ws - std::sqrt(eps), ud);
        const double zm = std::sqrt(o.z.squaredNorm() + eps) - std::sqrt(eps);
        const double g2 = std::min(r2s * r2s / (r2m * zm + P.eps2), P.g2_max);
        const V3 cross(0.0, -cfg.delta1 * o.r(2), cfg.delta1 * o.r(1));
        const V3 jz_dot = -P.kz * o.z - cross - g2 * o.z;
        EXPECT_LT((jdz - jz_dot).norm() / (1.0 + jz_dot.norm() + P.kz * o.z.norm()), 1e-5) << "(4.31) t=" << row.t;
      }
    }
  }
}
