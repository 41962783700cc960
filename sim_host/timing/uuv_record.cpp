// Recording of uuv-track: the scenario's plant and initial state (sim::uuv::TrackConfig
// defaults) in closed loop with the replay rig (fw::app::UuvNode<double> behind the CAN codec).
// The controller parameters are those of sim_host/scenarios/uuv/track.cpp controller_params()
// (reproduced here: it is file-local there) and go to the target as generated code.
// fw::Counted first: qualified fw::sin(x) calls in templates see only earlier overloads.
#include "fw/core/counting_scalar.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "../../tests/target/common/replay/uuv_rig.hpp"
#include "record_registry.hpp"
#include "sim/uuv/plant.hpp"
#include "sim/uuv/track.hpp"

namespace sim::timing {

namespace {

replay::UuvParamsD params_of(const uuv::TrackConfig& c) {
  replay::UuvParamsD p;
  p.kr = c.kr;
  p.kz = c.kz;
  p.mu = c.mu;
  p.delta1 = c.delta1;
  p.eps = c.eps;
  p.eps1 = c.eps1;
  p.eps2 = c.eps2;
  for (int i = 0; i < 3; ++i) {
    p.m[i] = c.plant.m[i];
    p.j[i] = c.plant.j[i];
    p.u2_max[i] = c.plant.u2_max[i];
  }
  p.u1_max = c.plant.u1_max;
  for (int i = 0; i < 6; ++i) {
    p.th1_hat[i] = c.guess * c.plant.h[i];
    p.th2_hat[i] = c.guess * c.plant.g[i];
  }
  for (int i = 0; i < 3; ++i) p.th2_hat[6 + i] = c.guess * c.plant.j[i];
  const double jmin = std::min({c.plant.j[0], c.plant.j[1], c.plant.j[2]});
  p.g1_max = c.g1_max >= 0.0 ? c.g1_max : std::max(0.0, 0.8 * c.rate_hz - c.kr);
  p.g2_max = c.g2_max >= 0.0 ? c.g2_max : std::max(0.0, 0.5 * jmin * c.rate_hz - c.kz);
  for (int i = 0; i < 3; ++i) p.rho1_c[i] = c.rho1_c[i];
  for (int i = 0; i < 4; ++i) p.rho2_c[i] = c.rho2_c[i];
  return p;
}

std::string config_cpp(const replay::UuvParamsD& p) {
  std::ostringstream o;
  char b[64];
  auto hx = [&](double v) {
    std::snprintf(b, sizeof b, "%a", v);
    return std::string(b);
  };
  o << "#include \"fw/control/uuv/robust_tracking.hpp\"\nnamespace replay {\n"
    << "void replay_config(fw::uuv::RobustTracking<double>::Params& p) {\n";
  auto d = [&](const char* n, double v) { o << "  p." << n << " = " << hx(v) << ";\n"; };
  auto a = [&](const char* n, const double* v, int cnt) {
    for (int i = 0; i < cnt; ++i) o << "  p." << n << "[" << i << "] = " << hx(v[i]) << ";\n";
  };
  d("kr", p.kr); d("kz", p.kz); d("mu", p.mu); d("delta1", p.delta1); d("eps", p.eps); d("eps1", p.eps1);
  d("eps2", p.eps2); a("m", p.m, 3); a("j", p.j, 3); a("th1_hat", p.th1_hat, 6); a("th2_hat", p.th2_hat, 9);
  a("rho1_c", p.rho1_c, 3); a("rho2_c", p.rho2_c, 4); d("g1_max", p.g1_max); d("g2_max", p.g2_max);
  d("u1_max", p.u1_max); a("u2_max", p.u2_max, 3);
  o << "}\n}  // namespace replay\n";
  return o.str();
}

}  // namespace

Recording record_uuv_track(std::size_t steps) {
  const uuv::TrackConfig c;
  const replay::UuvParamsD p = params_of(c);
  const double dt = 1.0 / c.rate_hz;
  uuv::PlantState x0;
  x0.q = fw::Quat<double>::from(c.q0[0], c.q0[1], c.q0[2], c.q0[3]);
  x0.p = fw::Vec3<double>(c.p0[0], c.p0[1], c.p0[2]);
  uuv::Plant plant(c.plant, x0);
  Recording rec = record_closed_loop<replay::UuvTrackRig>(
      "uuv-track", steps, p,
      [&](std::size_t k, std::int32_t* w) {
        const hal::UuvSensorMsg m = plant.sense();
        const auto kk = static_cast<std::uint32_t>(k);
        // as sim::uuv::Definition::Plant::sensor()
        const auto& n = m.nav;
        const std::int32_t v[4] = {n.v[0], n.v[1], n.v[2], 0};
        const std::int32_t om[4] = {n.w[0], n.w[1], static_cast<std::int32_t>(m.valid), 0};
        const std::int32_t q0[3] = {n.q[0], n.p[0], 0};
        const std::int32_t q1[3] = {n.q[1], n.p[1], 0};
        const std::int32_t q2[3] = {n.q[2], n.p[2], 0};
        const std::int32_t q3[3] = {n.q[3], n.w[2], 0};
        const std::int32_t* raws[6] = {v, om, q0, q1, q2, q3};
        for (int i = 0; i < 6; ++i) encode_or_throw(hal::can::Node::kUuv, i, raws[i], kk, w + i * replay::kWordsPerFrame);
        if (std::getenv("TIMING_RECORD_DEBUG") != nullptr && k < 5) {
          std::fprintf(stderr, "k %zu: v %d %d %d w %d %d %d q %d %d %d %d p %d %d %d valid %d\n", k, m.nav.v[0], m.nav.v[1],
                       m.nav.v[2], m.nav.w[0], m.nav.w[1], m.nav.w[2], m.nav.q[0], m.nav.q[1], m.nav.q[2], m.nav.q[3],
                       m.nav.p[0], m.nav.p[1], m.nav.p[2], m.valid);
        }
      },
      [&](std::size_t, const std::int32_t* u) {
        hal::UuvActuatorMsg a;
        a.cmd.thrust_dN = u[0];
        for (int i = 0; i < 3; ++i) a.cmd.torque_cNm[i] = u[1 + i];
        plant.actuate(a);
        plant.advance(dt);
      });
  rec.config_cpp = config_cpp(p);
  return rec;
}

replay::UuvParamsD uuv_params() { return params_of(uuv::TrackConfig{}); }

HostReplay replay_uuv(const Recording& r) { return host_replay<replay::UuvTrackRig>(r, params_of(uuv::TrackConfig{})); }

}  // namespace sim::timing
