#include "sim/uuv/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "fw/app/loop.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/timing/host_clock.hpp"
#include "sim/json.hpp"
#include "sim/timing_json.hpp"
#include "sim/trace.hpp"
#include "sim/uuv/inproc.hpp"

namespace sim::uuv {

namespace {


const std::vector<std::string>& trace_columns() {
  static const std::vector<std::string> cols = {
      "t", "px", "py", "pz", "pdx", "pdy", "pdz", "q0", "q1", "q2", "q3", "vx", "vy", "vz", "wx", "wy", "wz",
      "u1", "tx", "ty", "tz", "ep_norm", "epx", "epy", "epz", "rx", "ry", "rz", "zx", "zy", "zz", "V", "rho1",
      "rho2", "u1_cmd", "tx_cmd", "ty_cmd", "tz_cmd", "ub1", "ub2", "ub3", "ubd1", "ubd2", "ubd3", "sat_u1",
      "sat_u2", "plant_limited", "safe", "safe_reason"};
  return cols;
}

void write_scenario_json(const TrackConfig& c, const std::string& path) {
  Json j;
  j.begin_object();
  j.kv("scenario", c.name).kv("thesis", "Lonkar 2004, ch. 4, (4.47)-(4.49), fig. 4.1");
  j.kv("scalar", c.scalar).kv("rate_hz", c.rate_hz).kv("dt_s", 1.0 / c.rate_hz).kv("duration_s", c.duration_s);
  j.begin_object("controller");
  j.kv("kr", c.kr).kv("kz", c.kz).kv("mu", c.mu).kv("delta1", c.delta1).kv("eps", c.eps).kv("eps1", c.eps1);
  j.kv("eps2", c.eps2).kv("guess_fraction", c.guess);
  {
    const auto p = controller_params<double>(c);
    j.kv("g1_max", p.g1_max).kv("g2_max", p.g2_max);
  }
  j.kv_vec("rho1_c", c.rho1_c, 3).kv_vec("rho2_c", c.rho2_c, 4).kv("rho2_ud", c.rho2_ud);
  j.kv("tau_v_s", c.tau_v).kv("tau_w_s", c.tau_w).kv("tau_p_s", c.tau_p);
  j.kv("rho1", "c0 + c1 |v| + c2 |v|^2").kv("rho2", "c0 + c1 |w| + c2 |w|^2 + c3 |Bz ubar1_dot|");
  j.end_object();
  j.begin_object("plant");
  j.kv_vec("m", c.plant.m, 3).kv_vec("J", c.plant.j, 3).kv_vec("h", c.plant.h, 6).kv_vec("g", c.plant.g, 6);
  j.kv("u1_max_N", c.plant.u1_max).kv_vec("u2_max_Nm", c.plant.u2_max, 3).kv("rk4_substeps", c.plant.substeps);
  j.end_object();
  j.begin_object("navigation");
  j.kv("lsb_p_m", 1e-5).kv("lsb_v_mps", 1e-5).kv("lsb_w_radps", 1e-5).kv("lsb_q", 1.0 / 1073741824.0);
  j.kv("sigma_p_m", c.plant.sigma_p).kv("sigma_v_mps", c.plant.sigma_v).kv("sigma_w_radps", c.plant.sigma_w);
  j.kv("sigma_q", c.plant.sigma_q).kv("seed", static_cast<unsigned>(c.plant.seed));
  j.kv_vec("bias_p_m", c.plant.bias_p, 3).kv_vec("bias_v_mps", c.plant.bias_v, 3);
  j.kv_vec("bias_w_radps", c.plant.bias_w, 3).kv_vec("bias_att_rad", c.plant.bias_att, 3);
  j.kv("fix_rate_hz", c.plant.fix_rate_hz).kv("sigma_fix_m", c.plant.sigma_fix);
  j.end_object();
  j.begin_object("initial");
  j.kv_vec("q", c.q0, 4).kv_vec("p", c.p0, 3).kv("v", "0").kv("w", "0");
  j.end_object();
  j.begin_object("reference");
  j.kv("pd", "sin(0.1 t) (1 - exp(-0.01 t^2)) [1 1 1] m");
  j.end_object();
  j.begin_object("metrics");
  j.kv("ball_m", c.ball_m).kv("settle_s", c.settle_s);
  j.end_object();
  j.end_object();
  j.save(path);
}

template <typename S>
TrackSummary run_impl(const TrackConfig& c, const std::string& out_dir, std::vector<TrackRow>* rows) {
  const double dt = 1.0 / c.rate_hz;
  PlantState x0;
  x0.q = fw::Quat<double>::from(c.q0[0], c.q0[1], c.q0[2], c.q0[3]);
  x0.p = fw::Vec3<double>(c.p0[0], c.p0[1], c.p0[2]);
  Plant plant(c.plant, x0);
  InprocNav nav;
  InprocThrusters thr;
  fw::app::UuvNode<S> node(nav, thr, controller_params<S>(c), S(dt), fw::uuv::SoftStartSine<S>{}, dt);
  fw::timing::HostClock clock;  // wall time per phase -> timing.json (measured, not enforced)
  fw::app::LoopConfig lc;
  lc.enforce_budget = false;  // lockstep: the plant waits; keeps the trace deterministic
  lc.period_ns = static_cast<std::uint32_t>(std::lround(dt * 1e9));
  lc.step_budget_ns = lc.period_ns / 2U;
  fw::app::ControlLoop<fw::app::UuvNode<S>> loop(node, clock, lc);
  const fw::uuv::SoftStartSine<double> traj;

  TraceWriter tw;
  if (!out_dir.empty()) {
    tw.open(out_dir + "/trace.csv", trace_columns());
    write_scenario_json(c, out_dir + "/scenario.json");
  }
  TrackSummary s;
  s.ball_m = c.ball_m;
  const long n = std::lround(c.duration_s * c.rate_hz);
  double last_outside = -1.0;
  double prev_v = -1.0;
  bool prev_outside = false;
  double ss_sum = 0.0;
  double u2_sq = 0.0, u1_sq = 0.0, w_sq = 0.0;
  long sign_changes[3] = {0, 0, 0};
  long reversals[3] = {0, 0, 0};
  int rev_state[3] = {0, 0, 0};  // last side (+1 / -1) beyond +-1 N m
  double prev_u2[3] = {0.0, 0.0, 0.0};
  long ss_n = 0;
  std::vector<double> row;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    nav.set(plant.sense());
    const fw::app::LoopReport rep = loop.run_once(static_cast<std::uint32_t>(k));
    plant.actuate(thr.msg());
    const PlantState& x = plant.state();
    const auto& o = node.last_output();
    const fw::uuv::Reference<double> ref = traj.at(t);
    const fw::Mat3<double> rt = fw::rotation_transpose(x.q);
    const fw::Vec3<double> ep = rt * (x.p - ref.pd);  // true error (trace), not the quantised one
    const double epn = ep.norm();
    TrackRow tr{};
    tr.t = t;
    tr.x = x;
    for (int i = 0; i < 3; ++i) {
      tr.pd[i] = ref.pd(i);
      tr.u2[i] = plant.u2()(i);
      tr.ep[i] = ep(i);
      tr.r[i] = static_cast<double>(o.r(i));
      tr.z[i] = static_cast<double>(o.z(i));
      tr.u2_cmd[i] = static_cast<double>(o.u2_raw(i));
      tr.ubar1[i] = static_cast<double>(o.ubar1(i));
      tr.ubar1_dot[i] = static_cast<double>(o.ubar1_dot(i));
    }
    tr.u1 = plant.u1();
    tr.ep_norm = epn;
    tr.V = static_cast<double>(o.V);
    tr.rho1 = static_cast<double>(o.rho1);
    tr.rho2 = static_cast<double>(o.rho2);
    tr.u1_cmd = static_cast<double>(o.u1_raw);
    tr.sat_u1 = o.sat_u1;
    tr.sat_u2 = o.sat_u2;
    tr.plant_limited = plant.limited_u1() || plant.limited_u2();
    tr.safe = rep.safe;
    tr.reason = static_cast<int>(rep.reason);

    // Summary figures.
    const bool finite = x.pack().allFinite() && std::isfinite(tr.V);
    if (!finite) s.finite = false;
    s.max_ep = std::max(s.max_ep, epn);
    if (epn > c.ball_m) last_outside = t;
    if (t >= c.settle_s) {
      s.ss_max_ep = std::max(s.ss_max_ep, epn);
      ss_sum += epn * epn;
      ++ss_n;
      fw::Vec3<double> mi;
      for (int i = 0; i < 3; ++i) mi(i) = c.plant.m[i] - 1.0;
      const fw::Vec3<double> bias = mi.asDiagonal() * (rt * ref.pd1);
      const double pred = bias.norm() / c.mu;
      s.predicted_ep = std::max(s.predicted_ep, pred);
      const fw::Vec3<double> with_delta = bias + fw::Vec3<double>(c.delta1, 0.0, 0.0);
      s.predicted_ep_delta = std::max(s.predicted_ep_delta, with_delta.norm() / c.mu);
      u1_sq += tr.u1 * tr.u1;
      w_sq += x.w.squaredNorm();
      s.ss_max_w = std::max(s.ss_max_w, x.w.norm());
      for (int i = 0; i < 3; ++i) {
        const double u = plant.u2()(i);
        if ((u > 0.0 && prev_u2[i] < 0.0) || (u < 0.0 && prev_u2[i] > 0.0)) ++sign_changes[i];
        const int side = u >= 1.0 ? 1 : (u <= -1.0 ? -1 : 0);
        if (side != 0) {
          if (rev_state[i] != 0 && side != rev_state[i]) ++reversals[i];
          rev_state[i] = side;
        }
      }
      if (o.sat_u2) s.ss_sat_u2_s += dt;
      s.ss_max_u1 = std::max(s.ss_max_u1, std::fabs(tr.u1));
      s.ss_max_u2 = std::max(s.ss_max_u2, plant.u2().cwiseAbs().maxCoeff());
    }
    s.max_u1 = std::max(s.max_u1, std::fabs(tr.u1));
    s.max_u2 = std::max(s.max_u2, plant.u2().cwiseAbs().maxCoeff());
    s.max_u1_cmd = std::max(s.max_u1_cmd, std::fabs(tr.u1_cmd));
    s.max_u2_cmd = std::max(s.max_u2_cmd, std::max({std::fabs(tr.u2_cmd[0]), std::fabs(tr.u2_cmd[1]), std::fabs(tr.u2_cmd[2])}));
    {
      const double a = plant.u2().cwiseAbs().maxCoeff();
      if (t >= c.settle_s) {
        u2_sq += plant.u2().squaredNorm();
        if (a > 100.0) s.ss_u2_over100_s += dt;
      }
    }
    for (int i = 0; i < 3; ++i) {
      const double u = plant.u2()(i);
      if (u != 0.0) prev_u2[i] = u;  // a zero command does not end a sign
    }
    if (o.sat_u1) s.sat_u1_s += dt;
    if (o.sat_u2) s.sat_u2_s += dt;
    if (o.sat_u1 || o.sat_u2) s.last_sat_s = t;
    s.max_v = std::max(s.max_v, x.v.norm());
    s.max_w = std::max(s.max_w, x.w.norm());
    if (prev_v >= 0.0 && prev_outside && t >= 1.0) s.v_increase_outside = std::max(s.v_increase_outside, tr.V - prev_v);
    prev_v = tr.V;
    prev_outside = epn > c.ball_m;
    if (rep.safe) ++s.safe_periods;

    if (!out_dir.empty()) {
      row.assign({t, x.p(0), x.p(1), x.p(2), ref.pd(0), ref.pd(1), ref.pd(2), x.q.w, x.q.v(0), x.q.v(1), x.q.v(2),
                  x.v(0), x.v(1), x.v(2), x.w(0), x.w(1), x.w(2), tr.u1, tr.u2[0], tr.u2[1], tr.u2[2], epn, ep(0),
                  ep(1), ep(2), tr.r[0], tr.r[1], tr.r[2], tr.z[0], tr.z[1], tr.z[2], tr.V, tr.rho1, tr.rho2, tr.u1_cmd,
                  tr.u2_cmd[0], tr.u2_cmd[1], tr.u2_cmd[2], tr.ubar1[0], tr.ubar1[1], tr.ubar1[2], tr.ubar1_dot[0],
                  tr.ubar1_dot[1], tr.ubar1_dot[2], tr.sat_u1 ? 1.0 : 0.0, tr.sat_u2 ? 1.0 : 0.0,
                  tr.plant_limited ? 1.0 : 0.0, tr.safe ? 1.0 : 0.0, static_cast<double>(tr.reason)});
      tw.row(row);
    }
    if (rows != nullptr) rows->push_back(tr);
    plant.advance(dt);
    ++s.periods;
    if (!finite) break;
  }
  if (!out_dir.empty()) sim::write_timing_json(out_dir + "/timing.json", "uuv_node", loop);
  s.entry_s = last_outside < 0.0 ? 0.0 : last_outside + dt;
  if (last_outside >= c.duration_s - 2.0 * dt) s.entry_s = -1.0;
  s.ss_rms_u2 = ss_n > 0 ? std::sqrt(u2_sq / static_cast<double>(ss_n)) : 0.0;
  s.ss_rms_ep = ss_n > 0 ? std::sqrt(ss_sum / static_cast<double>(ss_n)) : 0.0;
  s.ss_rms_u1 = ss_n > 0 ? std::sqrt(u1_sq / static_cast<double>(ss_n)) : 0.0;
  s.ss_rms_w = ss_n > 0 ? std::sqrt(w_sq / static_cast<double>(ss_n)) : 0.0;
  if (ss_n > 0) {
    const long sc = std::max({sign_changes[0], sign_changes[1], sign_changes[2]});
    s.ss_sign_changes_hz = static_cast<double>(sc) / (static_cast<double>(ss_n) * dt);
    const long rv = std::max({reversals[0], reversals[1], reversals[2]});
    s.ss_reversals_hz = static_cast<double>(rv) / (static_cast<double>(ss_n) * dt);
  }
  return s;
}

double num(const std::string& key, const std::string& v) {
  try {
    std::size_t pos = 0;
    const double d = std::stod(v, &pos);
    if (pos != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    throw std::runtime_error("uuv: bad value for --" + key + ": '" + v + "'");
  }
}

}  // namespace

TrackSummary run_track(const TrackConfig& cfg, const std::string& out_dir, std::vector<TrackRow>* rows) {
  if (cfg.scalar == "double") return run_impl<double>(cfg, out_dir, rows);
  if (cfg.scalar == "float") return run_impl<float>(cfg, out_dir, rows);
  if (cfg.scalar == "fixed") return run_impl<fw::UuvFixed>(cfg, out_dir, rows);
  throw std::runtime_error("uuv: --scalar " + cfg.scalar + " not supported (double|float)");
}

void apply_options(TrackConfig& c, const std::vector<std::string>& kvs) {
  for (const auto& kv : kvs) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq);
    const std::string v = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (k == "rate") c.rate_hz = num(k, v);
    else if (k == "mu") c.mu = num(k, v);
    else if (k == "kr") c.kr = num(k, v);
    else if (k == "kz") c.kz = num(k, v);
    else if (k == "delta1") c.delta1 = num(k, v);
    else if (k == "eps1") c.eps1 = num(k, v);
    else if (k == "eps") c.eps = num(k, v);
    else if (k == "rho2ud") c.rho2_ud = num(k, v);
    else if (k == "tauv") c.tau_v = num(k, v);
    else if (k == "tauw") c.tau_w = num(k, v);
    else if (k == "taup") c.tau_p = num(k, v);
    else if (k == "sigp") c.plant.sigma_p = num(k, v);
    else if (k == "sigv") c.plant.sigma_v = num(k, v);
    else if (k == "sigw") c.plant.sigma_w = num(k, v);
    else if (k == "sigq") c.plant.sigma_q = num(k, v);
    else if (k == "g1rule") c.g1_max = -1.0;
    else if (k == "fixhz") c.plant.fix_rate_hz = num(k, v);
    else if (k == "duration") c.duration_s = num(k, v);
    else if (k == "nav") {
      if (v == "dvl") set_dvl_ins_noise(c.plant);
      else if (v == "fix") set_position_fixes(c.plant, 2.0);
      else if (v != "clean") throw std::runtime_error("uuv: --nav=clean|dvl|fix");
    }
    else if (k == "eps2") c.eps2 = num(k, v);
    else if (k == "guess") c.guess = num(k, v);
    else if (k == "p0x") c.p0[0] = num(k, v);
    else if (k == "p0y") c.p0[1] = num(k, v);
    else if (k == "p0z") c.p0[2] = num(k, v);
    else if (k == "g1max") c.g1_max = num(k, v);
    else if (k == "g2max") c.g2_max = num(k, v);
    else if (k == "ball") c.ball_m = num(k, v);
    else if (k == "settle") c.settle_s = num(k, v);
    else if (k == "u1max") c.plant.u1_max = num(k, v);
    else if (k == "u2max") {
      for (double& u : c.plant.u2_max) u = num(k, v);
    } else if (k == "substeps") c.plant.substeps = static_cast<int>(num(k, v));
    else if (k == "rho1scale") {
      for (double& r : c.rho1_c) r *= num(k, v);
    } else if (k == "rho2scale") {
      for (double& r : c.rho2_c) r *= num(k, v);
    } else if (k == "noise") {
      if (num(k, v) != 0.0) {
        c.plant.sigma_p = 1e-4;
        c.plant.sigma_v = 1e-4;
        c.plant.sigma_w = 1e-4;
        c.plant.sigma_q = 1e-6;
      }
    } else if (k == "seed") c.plant.seed = static_cast<std::uint32_t>(num(k, v));
    else throw std::runtime_error("uuv: unknown option --" + kv);
  }
}

}  // namespace sim::uuv
