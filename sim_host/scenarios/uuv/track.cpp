// The UUV's scenario definition (sim/uuv/definition.hpp) and its in-process runs.
#include "sim/uuv/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "sim/can/scenario.hpp"
#include "sim/cli.hpp"
#include "sim/json.hpp"
#include "sim/uuv/definition.hpp"

namespace sim::uuv {

namespace {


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

}  // namespace

const std::vector<ScenarioEntry>& scenario_table() {
  static const std::vector<ScenarioEntry> t = {
      {"uuv-track", "UUV robust 3-D position tracking, thesis fig. 4.1 (120 s)", scenario_config},
      {"uuv-practical", "UUV practical configuration on a real vehicle's limits (300 N, 100 N m), 400 Hz",
       practical_config},
      {"uuv-practical-nav", "uuv-practical on a DVL/INS navigation solution (white noise + biases)",
       [] {
         TrackConfig c = practical_config();
         c.name = "uuv-practical-nav";
         set_dvl_ins_noise(c.plant);
         c.gate_steady_only = true;
         return c;
       }},
      {"uuv-practical-fix", "uuv-practical with 2 Hz acoustic position fixes, dead reckoning between",
       [] {
         TrackConfig c = practical_config();
         c.name = "uuv-practical-fix";
         set_position_fixes(c.plant, 2.0);
         c.tau_p = fw::uuv::practical::kTauPFix;
         c.gate_steady_only = true;
         return c;
       }},
      {"uuv-sweep", "UUV gain sweep mu = 350/700/1400: Theorem 4 ball radius vs gain", nullptr},
  };
  return t;
}

bool Definition::config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& c,
                        std::string& err) {
  const ScenarioEntry* e = nullptr;
  for (const auto& s : scenario_table())
    if (name == s.name && s.config != nullptr) e = &s;
  if (e == nullptr) {
    err = "no single-run uuv scenario '" + name + "'";
    return false;
  }
  c = e->config();
  try {
    apply_options(c, extra);
  } catch (const sim::cli::BadArgument& ex) {
    err = ex.what();
    return false;
  }
  if (duration_s > 0.0) c.duration_s = duration_s;
  return true;
}

fw::app::LoopConfig Definition::loop_config(const Config& c) {
  fw::app::LoopConfig lc;
  lc.period_ns = static_cast<std::uint32_t>(std::lround(dt(c) * 1e9));
  lc.step_budget_ns = lc.period_ns / 2U;
  return lc;
}

std::vector<std::string> Definition::trace_columns() {
  return {"t",      "px",     "py",     "pz",     "pdx",     "pdy",    "pdz",    "q0",     "q1",   "q2",
          "q3",     "vx",     "vy",     "vz",     "wx",      "wy",     "wz",     "u1",     "tx",   "ty",
          "tz",     "ep_norm", "epx",   "epy",    "epz",     "rx",     "ry",     "rz",     "zx",   "zy",
          "zz",     "V",      "rho1",   "rho2",   "u1_cmd",  "tx_cmd", "ty_cmd", "tz_cmd", "ub1",  "ub2",
          "ub3",    "ubd1",   "ubd2",   "ubd3",   "sat_u1",  "sat_u2", "plant_limited", "safe", "safe_reason"};
}
std::vector<std::string> Definition::plant_columns() {
  return {"t",  "px", "py", "pz", "pdx", "pdy", "pdz", "q0", "q1", "q2", "q3",  "vx",  "vy",  "vz",
          "wx", "wy", "wz", "u1", "tx",  "ty",  "tz",  "ep_norm", "epx", "epy", "epz", "plant_limited"};
}
std::vector<std::string> Definition::node_columns() {
  return {"rx",   "ry",   "rz",   "zx",   "zy",   "zz",   "V",      "rho1",   "rho2",  "u1_cmd",     "tx_cmd", "ty_cmd",
          "tz_cmd", "ub1", "ub2", "ub3", "ubd1", "ubd2", "ubd3", "sat_u1", "sat_u2", "safe", "safe_reason"};
}

void Definition::write_json(const Config& c, const std::string& scalar, const std::string& path) {
  TrackConfig named = c;
  named.scalar = scalar;  // the scalar the run's controller has
  write_scenario_json(named, path);
}

// ---- plant adapter ----
Definition::Plant::Plant(const Config& c)
    : c_(c), plant_(c.plant, [&c] {
        PlantState x0;
        x0.q = fw::Quat<double>::from(c.q0[0], c.q0[1], c.q0[2], c.q0[3]);
        x0.p = fw::Vec3<double>(c.p0[0], c.p0[1], c.p0[2]);
        return x0;
      }()) {}

void Definition::Plant::sensor(std::uint32_t k, std::vector<hal::can::Frame>& f) {
  auto msg = [](std::uint8_t m) -> const hal::can::MessageDef& {
    return *hal::can::find_message(hal::can::make_id(kNode, m));
  };
  const hal::UuvSensorMsg s = plant_.sense();
  const auto c = static_cast<std::uint8_t>(k % 16U);
  f.resize(6);
  const auto& n = s.nav;
  const std::int32_t v[4] = {n.v[0], n.v[1], n.v[2], 0};
  const std::int32_t w[4] = {n.w[0], n.w[1], static_cast<std::int32_t>(s.valid), 0};
  const std::int32_t q0[3] = {n.q[0], n.p[0], 0};
  const std::int32_t q1[3] = {n.q[1], n.p[1], 0};
  const std::int32_t q2[3] = {n.q[2], n.p[2], 0};
  const std::int32_t q3[3] = {n.q[3], n.w[2], 0};
  sim::can::encode_sensor(msg(1), v, c, f[0]);
  sim::can::encode_sensor(msg(2), w, c, f[1]);
  sim::can::encode_sensor(msg(3), q0, c, f[2]);
  sim::can::encode_sensor(msg(4), q1, c, f[3]);
  sim::can::encode_sensor(msg(5), q2, c, f[4]);
  sim::can::encode_sensor(msg(6), q3, c, f[5]);
}

void Definition::Plant::command(const hal::can::Decoded* cmd, const bool* got, bool hold_ok) {
  if (got[0]) {
    applied_.cmd.thrust_dN = cmd[0].raw[0];
    applied_.cmd.torque_cNm[0] = cmd[0].raw[1];
  }
  if (got[1]) {
    applied_.cmd.torque_cNm[1] = cmd[1].raw[0];
    applied_.cmd.torque_cNm[2] = cmd[1].raw[1];
  }
  if (!hold_ok) applied_ = hal::UuvActuatorMsg{};
  plant_.actuate(applied_);
}

void Definition::Plant::row(std::uint32_t k, std::vector<double>& o) const {
  const double t = static_cast<double>(k) * dt(c_);
  const PlantState& x = plant_.state();
  const fw::uuv::Reference<double> ref = traj_.at(t);
  const fw::Mat3<double> rt = fw::rotation_transpose(x.q);
  const fw::Vec3<double> ep = rt * (x.p - ref.pd);  // true error (trace), not the quantised one
  const bool limited = plant_.limited_u1() || plant_.limited_u2();
  o = {static_cast<double>(k), t, x.p(0), x.p(1), x.p(2), ref.pd(0), ref.pd(1), ref.pd(2), x.q.w, x.q.v(0), x.q.v(1),
       x.q.v(2), x.v(0), x.v(1), x.v(2), x.w(0), x.w(1), x.w(2), plant_.u1(), plant_.u2()(0), plant_.u2()(1),
       plant_.u2()(2), ep.norm(), ep(0), ep(1), ep(2), limited ? 1.0 : 0.0};
}

// ---- summary figures ----
Definition::Metrics::Metrics(const Config& c, std::vector<TrackRow>* rows) : c_(c), rows_(rows), dt_(dt(c)) {
  s_.ball_m = c.ball_m;
}

bool Definition::Metrics::add(const Getter& g) {
  const TrackConfig& c = c_;
  const double dt = dt_;
  TrackSummary& s = s_;
  static const char* const kP[3] = {"px", "py", "pz"}, *const kPd[3] = {"pdx", "pdy", "pdz"};
  static const char* const kV[3] = {"vx", "vy", "vz"}, *const kW[3] = {"wx", "wy", "wz"};
  static const char* const kU2[3] = {"tx", "ty", "tz"}, *const kEp[3] = {"epx", "epy", "epz"};
  static const char* const kR[3] = {"rx", "ry", "rz"}, *const kZ[3] = {"zx", "zy", "zz"};
  static const char* const kU2c[3] = {"tx_cmd", "ty_cmd", "tz_cmd"}, *const kUb[3] = {"ub1", "ub2", "ub3"};
  static const char* const kUbd[3] = {"ubd1", "ubd2", "ubd3"};
  const double t = g("t");
  TrackRow tr{};
  tr.t = t;
  PlantState& x = tr.x;
  x.q = fw::Quat<double>::from(g("q0"), g("q1"), g("q2"), g("q3"));
  fw::Vec3<double> u2;
  for (int i = 0; i < 3; ++i) {
    x.p(i) = g(kP[i]);
    x.v(i) = g(kV[i]);
    x.w(i) = g(kW[i]);
    tr.pd[i] = g(kPd[i]);
    tr.u2[i] = u2(i) = g(kU2[i]);
    tr.ep[i] = g(kEp[i]);
    tr.r[i] = g(kR[i]);
    tr.z[i] = g(kZ[i]);
    tr.u2_cmd[i] = g(kU2c[i]);
    tr.ubar1[i] = g(kUb[i]);
    tr.ubar1_dot[i] = g(kUbd[i]);
  }
  tr.u1 = g("u1");
  tr.ep_norm = g("ep_norm");
  tr.V = g("V");
  tr.rho1 = g("rho1");
  tr.rho2 = g("rho2");
  tr.u1_cmd = g("u1_cmd");
  tr.sat_u1 = g("sat_u1") != 0.0;
  tr.sat_u2 = g("sat_u2") != 0.0;
  tr.plant_limited = g("plant_limited") != 0.0;
  tr.safe = g("safe") != 0.0;
  tr.reason = static_cast<int>(g("safe_reason"));
  const double epn = tr.ep_norm;
  const fw::uuv::Reference<double> ref = fw::uuv::SoftStartSine<double>{}.at(t);
  const fw::Mat3<double> rt = fw::rotation_transpose(x.q);

  const bool finite = x.pack().allFinite() && std::isfinite(tr.V);
  if (!finite) s.finite = false;
  s.max_ep = std::max(s.max_ep, epn);
  if (epn > c.ball_m) last_outside_ = t;
  if (t >= c.settle_s) {
    s.ss_max_ep = std::max(s.ss_max_ep, epn);
    ss_sum_ += epn * epn;
    ++ss_n_;
    fw::Vec3<double> mi;
    for (int i = 0; i < 3; ++i) mi(i) = c.plant.m[i] - 1.0;
    const fw::Vec3<double> bias = mi.asDiagonal() * (rt * ref.pd1);
    const double pred = bias.norm() / c.mu;
    s.predicted_ep = std::max(s.predicted_ep, pred);
    const fw::Vec3<double> with_delta = bias + fw::Vec3<double>(c.delta1, 0.0, 0.0);
    s.predicted_ep_delta = std::max(s.predicted_ep_delta, with_delta.norm() / c.mu);
    u1_sq_ += tr.u1 * tr.u1;
    w_sq_ += x.w.squaredNorm();
    s.ss_max_w = std::max(s.ss_max_w, x.w.norm());
    for (int i = 0; i < 3; ++i) {
      const double u = u2(i);
      if ((u > 0.0 && prev_u2_[i] < 0.0) || (u < 0.0 && prev_u2_[i] > 0.0)) ++sign_changes_[i];
      const int side = u >= 1.0 ? 1 : (u <= -1.0 ? -1 : 0);
      if (side != 0) {
        if (rev_state_[i] != 0 && side != rev_state_[i]) ++reversals_[i];
        rev_state_[i] = side;
      }
    }
    if (tr.sat_u2) s.ss_sat_u2_s += dt;
    s.ss_max_u1 = std::max(s.ss_max_u1, std::fabs(tr.u1));
    s.ss_max_u2 = std::max(s.ss_max_u2, u2.cwiseAbs().maxCoeff());
  }
  s.max_u1 = std::max(s.max_u1, std::fabs(tr.u1));
  s.max_u2 = std::max(s.max_u2, u2.cwiseAbs().maxCoeff());
  s.max_u1_cmd = std::max(s.max_u1_cmd, std::fabs(tr.u1_cmd));
  s.max_u2_cmd = std::max(s.max_u2_cmd, std::max({std::fabs(tr.u2_cmd[0]), std::fabs(tr.u2_cmd[1]), std::fabs(tr.u2_cmd[2])}));
  {
    const double a = u2.cwiseAbs().maxCoeff();
    if (t >= c.settle_s) {
      u2_sq_ += u2.squaredNorm();
      if (a > 100.0) s.ss_u2_over100_s += dt;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double u = u2(i);
    if (u != 0.0) prev_u2_[i] = u;  // a zero command does not end a sign
  }
  if (tr.sat_u1) s.sat_u1_s += dt;
  if (tr.sat_u2) s.sat_u2_s += dt;
  if (tr.sat_u1 || tr.sat_u2) s.last_sat_s = t;
  s.max_v = std::max(s.max_v, x.v.norm());
  s.max_w = std::max(s.max_w, x.w.norm());
  if (prev_v_ >= 0.0 && prev_outside_ && t >= 1.0) s.v_increase_outside = std::max(s.v_increase_outside, tr.V - prev_v_);
  prev_v_ = tr.V;
  prev_outside_ = epn > c.ball_m;
  if (tr.safe) ++s.safe_periods;
  if (rows_ != nullptr) rows_->push_back(tr);
  ++s.periods;
  return finite;
}

TrackSummary Definition::Metrics::finish() const {
  const TrackConfig& c = c_;
  const double dt = dt_;
  TrackSummary s = s_;
  s.entry_s = last_outside_ < 0.0 ? 0.0 : last_outside_ + dt;
  if (last_outside_ >= c.duration_s - 2.0 * dt) s.entry_s = -1.0;
  s.ss_rms_u2 = ss_n_ > 0 ? std::sqrt(u2_sq_ / static_cast<double>(ss_n_)) : 0.0;
  s.ss_rms_ep = ss_n_ > 0 ? std::sqrt(ss_sum_ / static_cast<double>(ss_n_)) : 0.0;
  s.ss_rms_u1 = ss_n_ > 0 ? std::sqrt(u1_sq_ / static_cast<double>(ss_n_)) : 0.0;
  s.ss_rms_w = ss_n_ > 0 ? std::sqrt(w_sq_ / static_cast<double>(ss_n_)) : 0.0;
  if (ss_n_ > 0) {
    const long sc = std::max({sign_changes_[0], sign_changes_[1], sign_changes_[2]});
    s.ss_sign_changes_hz = static_cast<double>(sc) / (static_cast<double>(ss_n_) * dt);
    const long rv = std::max({reversals_[0], reversals_[1], reversals_[2]});
    s.ss_reversals_hz = static_cast<double>(rv) / (static_cast<double>(ss_n_) * dt);
  }
  return s;
}

TrackSummary run_track(const TrackConfig& cfg, const std::string& out_dir, std::vector<TrackRow>* rows) {
  if (cfg.scalar == "double") return sim::can::run_inproc<Definition, double>(cfg, out_dir, rows);
  if (cfg.scalar == "float") return sim::can::run_inproc<Definition, float>(cfg, out_dir, rows);
  if (cfg.scalar == "fixed") return sim::can::run_inproc<Definition, fw::UuvFixed>(cfg, out_dir, rows);
  throw std::runtime_error("uuv: --scalar " + cfg.scalar + " not supported (double|float)");
}

void apply_options(TrackConfig& c, const std::vector<std::string>& kvs) {
  namespace cli = sim::cli;
  constexpr double kBig = 1e12;
  for (const auto& kv : kvs) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq);
    const std::string v = eq == std::string::npos ? "" : kv.substr(eq + 1);
    const std::string what = "--" + k;
    auto nonneg = [&] { return cli::parse_in(what, v, 0.0, kBig); };
    auto positive = [&] { return cli::parse_in(what, v, 0.0, kBig, true); };
    auto any = [&] { return cli::parse_in(what, v, -kBig, kBig); };
    if (k == "rate") c.rate_hz = cli::parse_in(what, v, 0.0, 1e5, true);
    else if (k == "mu") c.mu = nonneg();
    else if (k == "kr") c.kr = nonneg();
    else if (k == "kz") c.kz = nonneg();
    else if (k == "delta1") c.delta1 = nonneg();
    else if (k == "eps1") c.eps1 = nonneg();
    else if (k == "eps") c.eps = nonneg();
    else if (k == "rho2ud") c.rho2_ud = nonneg();
    else if (k == "tauv") c.tau_v = nonneg();
    else if (k == "tauw") c.tau_w = nonneg();
    else if (k == "taup") c.tau_p = nonneg();
    else if (k == "sigp") c.plant.sigma_p = nonneg();
    else if (k == "sigv") c.plant.sigma_v = nonneg();
    else if (k == "sigw") c.plant.sigma_w = nonneg();
    else if (k == "sigq") c.plant.sigma_q = nonneg();
    else if (k == "g1rule") c.g1_max = -1.0;
    else if (k == "fixhz") c.plant.fix_rate_hz = cli::parse_in(what, v, 0.0, 1e3);
    else if (k == "duration") c.duration_s = cli::parse_duration(v);
    else if (k == "nav") {
      const std::string& n = cli::one_of(what, v, {"clean", "dvl", "fix"});
      if (n == "dvl") set_dvl_ins_noise(c.plant);
      else if (n == "fix") set_position_fixes(c.plant, 2.0);
    }
    else if (k == "eps2") c.eps2 = nonneg();
    else if (k == "guess") c.guess = any();
    else if (k == "p0x") c.p0[0] = cli::parse_in(what, v, -80.0, 80.0);  // inside the navigation range (83.9 m)
    else if (k == "p0y") c.p0[1] = cli::parse_in(what, v, -80.0, 80.0);
    else if (k == "p0z") c.p0[2] = cli::parse_in(what, v, -80.0, 80.0);
    else if (k == "g1max") c.g1_max = any();
    else if (k == "g2max") c.g2_max = any();
    else if (k == "ball") c.ball_m = positive();
    else if (k == "settle") c.settle_s = nonneg();
    else if (k == "u1max") c.plant.u1_max = positive();
    else if (k == "u2max") {
      const double u = positive();
      for (double& x : c.plant.u2_max) x = u;
    } else if (k == "substeps") c.plant.substeps = static_cast<int>(cli::parse_integer(what, v, 1, 1000));
    else if (k == "rho1scale") {
      const double f = nonneg();
      for (double& r : c.rho1_c) r *= f;
    } else if (k == "rho2scale") {
      const double f = nonneg();
      for (double& r : c.rho2_c) r *= f;
    } else if (k == "noise") {
      if (cli::parse_flag(what, v)) {
        c.plant.sigma_p = 1e-4;
        c.plant.sigma_v = 1e-4;
        c.plant.sigma_w = 1e-4;
        c.plant.sigma_q = 1e-6;
      }
    } else if (k == "seed") c.plant.seed = static_cast<std::uint32_t>(cli::parse_integer(what, v, 0, 4294967295LL));
    else throw cli::BadArgument("unknown uuv option --" + kv + " (docs/uuv.md)");
  }
}

}  // namespace sim::uuv
