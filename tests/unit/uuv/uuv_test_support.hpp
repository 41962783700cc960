// Shared helpers of the UUV unit tests: a plant state along a closed-loop run of the thesis
// scenario, and the flow of the plant with held inputs (forwards and backwards), so that
// time derivatives of controller signals can be checked by central differences.
#pragma once

#include <vector>

#include "fw/control/uuv/robust_tracking.hpp"
#include "sim/uuv/plant.hpp"
#include "sim/uuv/track.hpp"

namespace uuvtest {

using Ctl = fw::uuv::RobustTracking<double>;

/// Controller parameters matching a TrackConfig (as the scenario builds them).
inline Ctl::Params params_of(const sim::uuv::TrackConfig& c) {
  Ctl::Params p;
  p.dt = 1.0 / c.rate_hz;
  p.kr = c.kr;
  p.kz = c.kz;
  p.mu = c.mu;
  p.delta1 = c.delta1;
  for (int i = 0; i < 6; ++i) {
    p.th1_hat[i] = c.guess * c.plant.h[i];
    p.th2_hat[i] = c.guess * c.plant.g[i];
  }
  for (int i = 0; i < 3; ++i) p.th2_hat[6 + i] = c.guess * c.plant.j[i];
  p.u1_max = c.plant.u1_max;
  for (int i = 0; i < 3; ++i) p.u2_max[i] = c.plant.u2_max[i];
  return p;
}

/// Plant states sampled from a closed-loop run (the default scenario) at the given times.
inline std::vector<sim::uuv::TrackRow> closed_loop_samples(const sim::uuv::TrackConfig& c,
                                                            const std::vector<double>& times) {
  std::vector<sim::uuv::TrackRow> rows;
  sim::uuv::TrackConfig cc = c;
  double tmax = 0.0;
  for (double t : times) tmax = t > tmax ? t : tmax;
  cc.duration_s = tmax + 2.0 / c.rate_hz;
  sim::uuv::run_track(cc, "", &rows);
  std::vector<sim::uuv::TrackRow> out;
  for (double t : times) {
    const auto k = static_cast<std::size_t>(t * c.rate_hz + 0.5);
    if (k < rows.size()) out.push_back(rows[k]);
  }
  return out;
}

inline Ctl::Input input_of(const sim::uuv::PlantState& x, double t) {
  Ctl::Input in;
  in.p = x.p;
  in.v = x.v;
  in.w = x.w;
  in.q = x.q;
  in.ref = fw::uuv::SoftStartSine<double>{}.at(t);
  return in;
}

}  // namespace uuvtest
