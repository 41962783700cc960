// The robot's scenario definition (sim/robot/definition.hpp) and its in-process runs.
#include "sim/robot/definition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <vector>

#include "fw/control/robot/navigation_function.hpp"
#include "fw/control/robot/velocity_field.hpp"
#include "sim/can/scenario.hpp"
#include "sim/cli.hpp"
#include "sim/json.hpp"

namespace sim::robot {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

template <typename S, typename D>
void cast_arr(S* dst, const D* src, int n) {
  for (int i = 0; i < n; ++i) dst[i] = static_cast<S>(src[i]);
}
}  // namespace

template <typename S>
fw::app::RobotNodeConfig<S> cast_config(const fw::app::RobotNodeConfig<double>& c) {
  fw::app::RobotNodeConfig<S> o;
  o.mode = c.mode;
  o.dt_s = c.dt_s;
  o.velocity_wn_rad_s = c.velocity_wn_rad_s;
  o.velocity_zeta = c.velocity_zeta;
  cast_arr(o.tau_max, c.tau_max, 2);
  // VFC
  auto& v = o.vfc;
  const auto& cv = c.vfc;
  v.geometry.l1 = S(cv.geometry.l1);
  v.geometry.l2 = S(cv.geometry.l2);
  v.field.xc1 = S(cv.field.xc1);
  v.field.xc2 = S(cv.field.xc2);
  v.field.r0 = S(cv.field.r0);
  v.field.eps = S(cv.field.eps);
  v.field.mu = S(cv.field.mu);
  v.field.k0 = S(cv.field.k0);
  v.field.c0 = S(cv.field.c0);
  v.field.min_radius = S(cv.field.min_radius);
  v.k1 = S(cv.k1);
  v.k2 = S(cv.k2);
  v.rho = S(cv.rho);
  v.gradient = cv.gradient;
  v.adapt = cv.adapt;
  cast_arr(v.gamma, cv.gamma, 5);
  cast_arr(v.theta0, cv.theta0, 5);
  v.min_abs_det = S(cv.min_abs_det);
  // NF
  auto& n = o.nf;
  const auto& cn = c.nf;
  n.geometry.l1 = S(cn.geometry.l1);
  n.geometry.l2 = S(cn.geometry.l2);
  n.world.goal1 = S(cn.world.goal1);
  n.world.goal2 = S(cn.world.goal2);
  n.world.c01 = S(cn.world.c01);
  n.world.c02 = S(cn.world.c02);
  n.world.r0 = S(cn.world.r0);
  cast_arr(n.world.cx, cn.world.cx, 4);
  cast_arr(n.world.cy, cn.world.cy, 4);
  cast_arr(n.world.r, cn.world.r, 4);
  n.world.kappa = S(cn.world.kappa);
  n.k = S(cn.k);
  cast_arr(n.gamma, cn.gamma, 5);
  cast_arr(n.theta0, cn.theta0, 5);
  n.lyap_gamma = S(cn.lyap_gamma);
  n.adapt = cn.adapt;
  n.min_abs_det = S(cn.min_abs_det);
  return o;
}

template fw::app::RobotNodeConfig<double> cast_config<double>(const fw::app::RobotNodeConfig<double>&);
template fw::app::RobotNodeConfig<float> cast_config<float>(const fw::app::RobotNodeConfig<double>&);
template fw::app::RobotNodeConfig<fw::RobotFixed> cast_config<fw::RobotFixed>(const fw::app::RobotNodeConfig<double>&);

ScenarioConfig vfc_config() {
  ScenarioConfig c;
  c.name = fw::app::robot_config::kVfc.name;
  c.mode = fw::app::robot_config::kVfc.mode;
  c.node.mode = c.mode;
  c.duration_s = 30.0;
  // (2.53): WAM joints [0 90 90 60 90 20 0] deg; joints 1 and 4 are driven. Joint 4 maps to
  // q2 = -60 deg, the mapping (2.56) needs (q2 = -140.72 deg puts x(0) inside the NF
  // workspace, +140.72 deg puts it 0.25 m outside): both experiments lock joints 2 and 3 at
  // 90 deg, so the plane of links 1 and 4 and the sign of joint 4 in it are the same in both.
  // x(0) = (0.7035, -0.2520) m, 137 mm outside the contour.
  c.q0 = {0.0 * kDeg, -60.0 * kDeg};
  return c;
}

ScenarioConfig vfc_adapt_config() {
  ScenarioConfig c = vfc_config();
  c.name = "robot-vfc-adapt";
  c.compare_frozen = true;
  return c;
}

ScenarioConfig nf_config() {
  ScenarioConfig c;
  c.name = fw::app::robot_config::kNf.name;
  c.mode = fw::app::robot_config::kNf.mode;
  c.node.mode = c.mode;
  c.duration_s = 20.0;
  // (2.56): WAM joints [58.84 90 90 140.72 11.5 84.5 0] deg; joint 4 taken as -140.72 deg
  // (the + sign puts the end effector outside the workspace disc).
  c.q0 = {58.84 * kDeg, -140.72 * kDeg};
  return c;
}

ScenarioConfig nf_adapt_config() {
  ScenarioConfig c = nf_config();
  c.name = "robot-nf-adapt";
  c.compare_frozen = true;
  // θ̂2(0) = ½ θ: the farthest start along θ̂ = s θ for which (2.44) holds (V2(0) = 0.958 < 1;
  // the shipped start gives 0.624).
  const PlantParams& p = c.plant;
  const double th[5] = {p.p1(), p.p2(), p.p3(), p.fd1, p.fd2};
  for (int i = 0; i < 5; ++i) c.node.nf.theta0[i] = 0.5 * th[i];
  return c;
}

const std::vector<ScenarioEntry>& scenario_table() {
  static const std::vector<ScenarioEntry> t = {
      {"robot-vfc", "2-link WAM, adaptive velocity-field control (2.9)-(2.10) on the circular contour, 30 s",
       vfc_config},
      {"robot-nf", "2-link WAM, adaptive navigation-function control (2.31)-(2.32) through 4 obstacles, 20 s",
       nf_config},
      {"robot-vfc-adapt",
       "robot-vfc twice: adaptation (2.10) on, and theta-hat frozen at its start (DIR/frozen), 30 s",
       vfc_adapt_config},
      {"robot-nf-adapt",
       "robot-nf from theta-hat(0) = theta/2, adaptation (2.32) on and frozen (DIR/frozen), 20 s",
       nf_adapt_config},
  };
  return t;
}

namespace {

/// "a,b,c" -> {a, b, c}, n numbers, each finite and in [lo, hi] (sim::cli::BadArgument otherwise).
std::vector<double> parse_list(const std::string& what, const std::string& v, std::size_t n, double lo, double hi) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= v.size()) {
    const std::size_t c = std::min(v.find(',', pos), v.size());
    out.push_back(sim::cli::parse_in(what, v.substr(pos, c - pos), lo, hi));
    pos = c + 1;
  }
  if (out.size() != n) throw sim::cli::BadArgument(what + " '" + v + "': expected " + std::to_string(n) + " comma-separated numbers");
  return out;
}

using D2 = fw::Vec2<double>;
using Th = fw::robot::Theta<double>;

}  // namespace

bool Definition::config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& cfg,
                        std::string& err) {
  const ScenarioEntry* e = nullptr;
  for (const auto& s : scenario_table())
    if (name == s.name) e = &s;
  if (e == nullptr) {
    err = "no robot scenario '" + name + "'";
    return false;
  }
  cfg = e->config();
  if (duration_s > 0.0) cfg.duration_s = duration_s;
  // Scenario-specific options (docs/robot.md): velocity_hz=F (velocity filter corner),
  // goal=X,Y (NF goal), adapt=on|off (update law on / θ̂ frozen at theta0), theta0=a,b,c,d,e
  // (initial θ̂ of the mode's controller), gradient=qq|xx (V = qᵀq or ½xᵀx in the VFC's
  // norm-squared term), rho=F (its weight), q0=D1,D2 (start, degrees), payload=KG (tip mass
  // of the plant), compare_frozen=1 (also run frozen into DIR/frozen).
  const bool vfc_mode = cfg.mode == fw::app::RobotMode::kVelocityField;
  constexpr double kBig = 1e6;
  try {
    for (const std::string& o : extra) {
      const auto eq = o.find('=');
      const std::string k = o.substr(0, eq), v = eq == std::string::npos ? "" : o.substr(eq + 1);
      const std::string what = "--" + k;
      if (k == "velocity_hz") {
        // below the Nyquist frequency of the loop (the bilinear prewarp needs wn dt < pi)
        cfg.node.velocity_wn_rad_s = 2.0 * kPi * sim::cli::parse_in(what, v, 0.0, 0.5 / cfg.dt_s * 0.999, true);
      } else if (k == "goal") {
        const std::vector<double> g = parse_list(what, v, 2, -10.0, 10.0);
        cfg.node.nf.world.goal1 = g[0];
        cfg.node.nf.world.goal2 = g[1];
      } else if (k == "adapt") {
        cfg.node.vfc.adapt = cfg.node.nf.adapt = sim::cli::one_of(what, v, {"on", "off"}) == "on";
      } else if (k == "theta0") {
        const std::vector<double> t = parse_list(what, v, 5, -kBig, kBig);
        for (int i = 0; i < 5; ++i) (vfc_mode ? cfg.node.vfc.theta0 : cfg.node.nf.theta0)[i] = t[static_cast<std::size_t>(i)];
      } else if (k == "gradient") {
        cfg.node.vfc.gradient = sim::cli::one_of(what, v, {"qq", "xx"}) == "xx" ? fw::robot::GradientTerm::kTaskHalfNorm
                                                                             : fw::robot::GradientTerm::kJointQuadratic;
      } else if (k == "rho") {
        cfg.node.vfc.rho = sim::cli::parse_in(what, v, 0.0, kBig);
      } else if (k == "q0") {
        const std::vector<double> q = parse_list(what, v, 2, -360.0, 360.0);
        cfg.q0 = {q[0] * kPi / 180.0, q[1] * kPi / 180.0};
      } else if (k == "payload") {
        cfg.plant.payload_kg = sim::cli::parse_in(what, v, 0.0, 100.0);
      } else if (k == "compare_frozen") {
        cfg.compare_frozen = sim::cli::parse_flag(what, v);
      } else {
        throw sim::cli::BadArgument("unknown robot option --" + o +
                                    " (velocity_hz=F, goal=X,Y, adapt=on|off, theta0=a,b,c,d,e, gradient=qq|xx, rho=F, "
                                    "q0=D1,D2, payload=KG, compare_frozen=0|1)");
      }
    }
  } catch (const sim::cli::BadArgument& bad) {
    err = bad.what();
    return false;
  }
  if (cfg.metrics_window_s > cfg.duration_s) cfg.metrics_window_s = cfg.duration_s;
  cfg.node.mode = cfg.mode;
  cfg.node.dt_s = cfg.dt_s;
  return true;
}

long Definition::steps(const Config& c) { return std::lround(c.duration_s / c.dt_s); }

fw::app::LoopConfig Definition::loop_config(const Config& c) {
  fw::app::LoopConfig lc;
  lc.period_ns = static_cast<std::uint32_t>(c.dt_s * 1e9 + 0.5);
  return lc;
}

std::vector<std::string> Definition::trace_columns() {
  return {"t",     "q1",     "q2",        "qd1",       "qd2",      "tau1",     "tau2",   "x1",
          "x2",    "qm1",    "qm2",       "qdhat1",    "qdhat2",   "eta1",     "eta2",   "eta_true1",
          "eta_true2", "th1", "th2",      "th3",       "th4",      "th5",      "V",      "phi",
          "contour_err", "clearance", "tau_cmd1", "tau_cmd2", "limited", "safe", "status"};
}
std::vector<std::string> Definition::plant_columns() {
  return {"t", "q1", "q2", "qd1", "qd2", "tau1", "tau2", "x1", "x2", "eta_true1", "eta_true2", "phi", "contour_err",
          "clearance"};
}
std::vector<std::string> Definition::node_columns() {
  return {"qm1", "qm2", "qdhat1", "qdhat2", "eta1", "eta2", "th1", "th2", "th3", "th4", "th5", "tau_cmd1", "tau_cmd2",
          "limited", "safe", "status", "safe_reason"};
}

// ---- plant adapter ----
Definition::Plant::Plant(const Config& c)
    : c_(c), plant_(c.plant), enc_(hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0))) {
  plant_.reset(c.q0);
}

void Definition::Plant::sensor(std::uint32_t k, std::vector<hal::can::Frame>& out) {
  const hal::RobotSensorMsg m = plant_.sense();
  const std::int32_t raw[5] = {m.encoder_counts[0], m.encoder_counts[1], static_cast<std::int32_t>(m.encoder_status[0]),
                               static_cast<std::int32_t>(m.encoder_status[1]), 0};
  out.resize(1);
  sim::can::encode_sensor(*enc_, raw, static_cast<std::uint8_t>(k % 16U), out[0]);
}

void Definition::Plant::command(const hal::can::Decoded* cmd, const bool* got, bool hold_ok) {
  if (got[0]) {
    applied_.torque_mNm[0] = cmd[0].raw[0];
    applied_.torque_mNm[1] = cmd[0].raw[1];
  }
  if (!hold_ok) applied_ = hal::RobotActuatorMsg{};
  plant_.actuate(applied_);
}

bool Definition::Plant::state_finite() const { return std::isfinite(plant_.q()[0]) && std::isfinite(plant_.q()[1]); }

void Definition::Plant::row(std::uint32_t k, std::vector<double>& o) const {
  const D2 q(plant_.q()[0], plant_.q()[1]), qd(plant_.qd()[0], plant_.qd()[1]);
  const auto xa = plant_.x();
  const D2 x(xa[0], xa[1]);
  const bool vfc = c_.mode == fw::app::RobotMode::kVelocityField;
  // η at the true state: q' - field (VFC), the task-space η of (2.31) (NF); nan where undefined.
  D2 eta_true;
  double phi = 0.0;
  if (vfc) {
    fw::robot::JointField<double> jf;
    if (fw::robot::contour_field_joint(c_.node.vfc.geometry, c_.node.vfc.field, q, c_.node.vfc.min_abs_det, jf) !=
        fw::robot::Status::kOk)
      eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
    else
      eta_true = qd - jf.v;
  } else {
    using Nf = fw::robot::AdaptiveNavigation<double>;
    Nf::Terms t;
    if (Nf::terms(c_.node.nf, q, qd, t) != fw::robot::Status::kOk)
      eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
    else
      eta_true = t.eta;
    phi = t.phi;
  }
  const auto& fp = c_.node.vfc.field;
  const double cerr = std::hypot(x(0) - fp.xc1, x(1) - fp.xc2) - fp.r0;
  fw::robot::NavValue<double> nv;
  (void)fw::robot::navigation_function(c_.node.nf.world, x, nv);
  o = {static_cast<double>(k), static_cast<double>(k) * c_.dt_s, q(0), q(1), qd(0), qd(1), plant_.tau()[0],
       plant_.tau()[1], x(0), x(1), eta_true(0), eta_true(1), phi, cerr, nv.clearance};
}

// ---- V (2.21) / (2.36) in double at the true state, from the merged row ----
Definition::Derive::Derive(const Config& c) : c_(c) {
  const auto ta = sim::robot::Plant(c.plant).theta();
  for (int i = 0; i < 5; ++i) theta_(i) = ta[static_cast<std::size_t>(i)];
}

std::vector<double> Definition::Derive::operator()(const Getter& g) const {
  const Config& c = c_;
  const Th& theta = theta_;
  const D2 q(g("q1"), g("q2")), qd(g("qd1"), g("qd2"));
  static const std::string kTh[5] = {"th1", "th2", "th3", "th4", "th5"};
  Th th;
  for (int i = 0; i < 5; ++i) th(i) = g(kTh[i]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (c.mode == fw::app::RobotMode::kVelocityField) {
    const auto& p = c.node.vfc;
    fw::robot::JointField<double> jf;
    if (fw::robot::contour_field_joint(p.geometry, p.field, q, p.min_abs_det, jf) != fw::robot::Status::kOk) return {nan};
    const D2 eta = qd - jf.v;
    double v = 0.5 * eta.dot(fw::robot::mass_matrix(theta, q) * eta);
    for (int i = 0; i < 5; ++i) v += 0.5 * fw::square(theta(i) - th(i)) / p.gamma[i];
    return {v};
  }
  using Nf = fw::robot::AdaptiveNavigation<double>;
  const auto& p = c.node.nf;
  Nf::Terms t;
  if (Nf::terms(p, q, qd, t) != fw::robot::Status::kOk) return {nan};
  const fw::Mat2<double> mx = t.jinv.transpose() * fw::robot::mass_matrix(theta, q) * t.jinv;
  double inner = 0.5 * t.eta.dot(mx * t.eta);
  for (int i = 0; i < 5; ++i) inner += 0.5 * fw::square(theta(i) - th(i)) / p.gamma[i];
  return {t.phi + p.lyap_gamma * inner};
}

// ---- metrics ----
Definition::Metrics::Metrics(const Config& c)
    : c_(c), vfc_(c.mode == fw::app::RobotMode::kVelocityField), steps_(Definition::steps(c)) {
  v0_ = v_prev_ = v_last_ = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    th_min_[i] = std::numeric_limits<double>::infinity();
    th_max_[i] = -std::numeric_limits<double>::infinity();
  }
  min_clear_ = min_ws_clear_ = std::numeric_limits<double>::infinity();
}

void Definition::Metrics::add(const Getter& g) {
  const long k = k_++;
  const double t = g("t");
  const D2 x(g("x1"), g("x2"));
  const D2 eta_true(g("eta_true1"), g("eta_true2"));
  static const std::string kTh[5] = {"th1", "th2", "th3", "th4", "th5"};
  for (int i = 0; i < 5; ++i) {
    const double th = g(kTh[i]);
    th_min_[i] = std::min(th_min_[i], th);
    th_max_[i] = std::max(th_max_[i], th);
    th_end_[i] = th;
  }
  const double v = g("V"), cerr = g("contour_err");
  const auto& fp = c_.node.vfc.field;
  const auto& world = c_.node.nf.world;
  if (!vfc_) {
    min_clear_ = std::min(min_clear_, g("clearance"));
    min_ws_clear_ = std::min(min_ws_clear_, world.r0 - std::hypot(x(0) - world.c01, x(1) - world.c02));
    if (k == 0) phi0_ = g("phi");
  }
  if (!std::isfinite(v)) ++bad_v_;
  if (k == 0) v0_ = v;
  if (k > 0 && std::isfinite(v) && std::isfinite(v_prev_)) {
    const double rise = v - v_prev_;
    if (rise > 0.0) {
      v_max_rise_ = std::max(v_max_rise_, rise);
      v_sum_rise_ += rise;
    }
  }
  v_prev_ = v;
  v_last_ = v;
  if (g("limited") != 0.0) ++limited_periods_;
  if (g("safe") != 0.0) ++safe_periods_;
  tau_abs_max_[0] = std::max(tau_abs_max_[0], std::fabs(g("tau1")));
  tau_abs_max_[1] = std::max(tau_abs_max_[1], std::fabs(g("tau2")));
  const double t_window = c_.duration_s - c_.metrics_window_s;
  if (vfc_) {
    const double ang = std::atan2(x(1) - fp.xc2, x(0) - fp.xc1);
    if (have_ang_) {
      double d = ang - ang_prev_;
      while (d > kPi) d -= 2.0 * kPi;
      while (d < -kPi) d += 2.0 * kPi;
      ang_unwrapped_ += d;
    }
    have_ang_ = true;
    ang_prev_ = ang;
    if (t_reach_contour_ < 0.0 && std::fabs(cerr) < 5e-3) t_reach_contour_ = t;
    const double em = std::max(std::fabs(eta_true(0)), std::fabs(eta_true(1)));
    eta_max_all_ = std::max(eta_max_all_, em);
    if (t >= t_window - 1e-12) {
      if (!have_window_) {
        ang_at_window_ = ang_unwrapped_;
        have_window_ = true;
      }
      contour_err_last_ = std::max(contour_err_last_, std::fabs(cerr));
      contour_sq_last_ += cerr * cerr;
      eta_sq_last_ += eta_true.squaredNorm();
      ++n_last_;
      eta_max_last_ = std::max(eta_max_last_, em);
    }
  } else {
    const D2 goal(world.goal1, world.goal2);
    const double e = (x - goal).norm();
    if (e < c_.goal_tolerance_m) {
      if (t_goal_ < 0.0) t_goal_ = t;
    } else {
      t_goal_ = -1.0;
    }
    final_err_ = e;
    if (k < steps_) goal_err_integral_ += e * c_.dt_s;
  }
}

sim::robot::Metrics Definition::Metrics::finish() const {
  sim::robot::Metrics m;
  auto& mv = m.values;
  bool bounded = true;
  for (int i = 0; i < 5; ++i) {
    const std::string n = std::to_string(i + 1);
    mv["theta_hat" + n + "_min"] = th_min_[i];
    mv["theta_hat" + n + "_max"] = th_max_[i];
    mv["theta_hat" + n + "_end"] = th_end_[i];
    if (!std::isfinite(th_min_[i]) || !std::isfinite(th_max_[i]) || std::fabs(th_min_[i]) > 100.0 ||
        std::fabs(th_max_[i]) > 100.0)
      bounded = false;
  }
  mv["V0"] = v0_;
  mv["V_end"] = v_last_;
  mv["V_max_rise_per_step"] = v_max_rise_;
  mv["V_sum_of_rises"] = v_sum_rise_;
  mv["V_undefined_periods"] = static_cast<double>(bad_v_);
  mv["limited_periods"] = static_cast<double>(limited_periods_);
  mv["safe_periods"] = static_cast<double>(safe_periods_);
  mv["tau1_abs_max_Nm"] = tau_abs_max_[0];
  mv["tau2_abs_max_Nm"] = tau_abs_max_[1];
  char buf[256];
  if (vfc_) {
    const double dang = ang_unwrapped_ - ang_at_window_;
    const double lap = dang > 0.0 ? 2.0 * kPi * c_.metrics_window_s / dang : std::numeric_limits<double>::infinity();
    mv["contour_err_max_last_window_m"] = contour_err_last_;
    mv["eta1_rms_last_window_rad_s"] = n_last_ > 0 ? std::sqrt(eta_sq_last_ / static_cast<double>(n_last_)) : 0.0;
    mv["contour_err_rms_last_window_m"] = n_last_ > 0 ? std::sqrt(contour_sq_last_ / static_cast<double>(n_last_)) : 0.0;
    mv["lap_time_s"] = lap;
    mv["laps_total"] = ang_unwrapped_ / (2.0 * kPi);
    mv["eta1_abs_max_all_rad_s"] = eta_max_all_;
    mv["eta1_abs_max_last_window_rad_s"] = eta_max_last_;
    mv["t_reach_contour_5mm_s"] = t_reach_contour_;
    m.ok = bounded && contour_err_last_ < 5e-3 && lap > 3.0 && lap < 8.0 && t_reach_contour_ >= 0.0 && bad_v_ == 0 &&
           safe_periods_ == 0;
    std::snprintf(buf, sizeof buf,
                  "contour error (last %.0f s) max %.2f mm, lap %.2f s, max|eta1| %.3f rad/s (last %.0f s %.3f), "
                  "estimates bounded: %s",
                  c_.metrics_window_s, contour_err_last_ * 1e3, lap, eta_max_all_, c_.metrics_window_s, eta_max_last_,
                  bounded ? "yes" : "no");
  } else {
    mv["final_error_m"] = final_err_;
    mv["goal_error_integral_m_s"] = goal_err_integral_;
    mv["t_reach_goal_s"] = t_goal_;
    mv["min_clearance_m"] = min_clear_;
    mv["min_workspace_clearance_m"] = min_ws_clear_;
    mv["phi0"] = phi0_;
    mv["condition_2_44_value"] = v0_;  // V2(0) = φ(x0) + γ Ψ(q(0), 0); (2.44) asks < 1
    m.ok = bounded && final_err_ < 2e-3 && t_goal_ >= 0.0 && min_clear_ > 0.0 && bad_v_ == 0 && safe_periods_ == 0 &&
           v_last_ < v0_;
    std::snprintf(buf, sizeof buf,
                  "final error %.3f mm, reached (<%.0f mm) at %.2f s, min clearance %.1f mm, V2 %.3f -> %.3g "
                  "(max rise/step %.2e)",
                  final_err_ * 1e3, c_.goal_tolerance_m * 1e3, t_goal_, min_clear_ * 1e3, v0_, v_last_, v_max_rise_);
  }
  m.headline = buf;
  return m;
}

template <typename S>
Metrics run_scenario(const ScenarioConfig& cfg, const std::string& out_dir) {
  ScenarioConfig c = cfg;
  c.node.mode = c.mode;
  c.node.dt_s = c.dt_s;
  return sim::can::run_inproc<Definition, S>(c, out_dir);
}

template <typename S>
Metrics run_with_frozen(const ScenarioConfig& cfg, const std::string& out_dir) {
  ScenarioConfig on = cfg, frozen = cfg;
  on.node.vfc.adapt = on.node.nf.adapt = true;
  frozen.node.vfc.adapt = frozen.node.nf.adapt = false;
  frozen.name = cfg.name + " (frozen)";
  Metrics m = run_scenario<S>(on, out_dir);
  const Metrics f = run_scenario<S>(frozen, out_dir.empty() ? out_dir : out_dir + "/frozen");
  for (const auto& kv : f.values) m.values["frozen_" + kv.first] = kv.second;
  m.headline += " | frozen: " + f.headline;
  return m;
}

void Definition::write_json(const Config& c, const std::string& scalar, const std::string& path) {
  Json j;
  j.begin_object();
  j.kv("scenario", c.name).kv("scalar", scalar);
  j.kv("mode", c.mode == fw::app::RobotMode::kVelocityField ? "velocity_field" : "navigation_function");
  j.kv("duration_s", c.duration_s).kv("dt_s", c.dt_s);
  j.kv("q0_rad", std::vector<double>{c.q0[0], c.q0[1]});
  j.kv("compare_frozen", c.compare_frozen);
  j.kv("metrics_window_s", c.metrics_window_s).kv("goal_tolerance_m", c.goal_tolerance_m);
  const auto& p = c.plant;
  j.begin_object("plant");
  j.kv("model", "2-link WAM (joints 1,4), M q'' + Vm q' + Fd q' = tau, RK4 substeps, ZOH torque");
  j.kv("m1_kg", p.m1).kv("lc1_m", p.lc1).kv("I1_kgm2", p.I1).kv("Jr1_kgm2", p.Jr1);
  j.kv("m2_kg", p.m2).kv("lc2_m", p.lc2).kv("I2_kgm2", p.I2).kv("Jr2_kgm2", p.Jr2);
  j.kv("l1_m", p.l1).kv("l2_m", p.l2);
  j.kv("p1_true", p.p1()).kv("p2_true", p.p2()).kv("p3_true", p.p3());
  j.kv("fd1_true", p.fd1).kv("fd2_true", p.fd2);
  j.kv("tau_max1_Nm", p.tau_max1).kv("tau_max2_Nm", p.tau_max2);
  j.kv("payload_kg", p.payload_kg);
  j.kv("substeps", p.substeps);
  j.kv("encoder_counts_per_rev", static_cast<int>(hal::units::kEncoderCountsPerRev));
  j.kv("encoder_quantisation", "round to nearest count");
  j.kv("torque_lsb_Nm", hal::units::kTorquePerLsb);
  j.end_object();
  const auto& n = c.node;
  j.begin_object("node");
  j.kv("dt_s", n.dt_s).kv("velocity_filter", "backward difference + 2nd-order low-pass (bilinear, prewarped)");
  j.kv("velocity_wn_rad_s", n.velocity_wn_rad_s).kv("velocity_zeta", n.velocity_zeta);
  j.kv_vec("tau_max_Nm", n.tau_max, 2);
  j.end_object();
  const auto& v = n.vfc;
  j.begin_object("vfc");
  j.kv("l1_m", v.geometry.l1).kv("l2_m", v.geometry.l2);
  j.kv("xc1_m", v.field.xc1).kv("xc2_m", v.field.xc2).kv("r0_m", v.field.r0);
  j.kv("eps_m3", v.field.eps).kv("mu_1_m", v.field.mu).kv("k0_m_s", v.field.k0).kv("c0_m_s", v.field.c0);
  j.kv("field_min_radius_m", v.field.min_radius);
  const double kk[2] = {v.k1, v.k2};
  j.kv_vec("K", kk, 2);
  j.kv("rho", v.rho);
  j.kv("gradient_V", v.gradient == fw::robot::GradientTerm::kTaskHalfNorm ? "task 0.5 x^T x (Appendix A)"
                                                                         : "joint q^T q (vfc.cpp)");
  j.kv("adapt", v.adapt);
  j.kv_vec("Gamma1", v.gamma, 5).kv_vec("theta0", v.theta0, 5);
  j.kv("min_abs_det", v.min_abs_det);
  j.end_object();
  const auto& f = n.nf;
  j.begin_object("nf");
  j.kv("form", "task space (eta_s = x' + grad phi(x), tau = J^T tau_s)");
  j.kv("l1_m", f.geometry.l1).kv("l2_m", f.geometry.l2);
  const double goal[2] = {f.world.goal1, f.world.goal2};
  j.kv_vec("goal_m", goal, 2);
  const double wc[2] = {f.world.c01, f.world.c02};
  j.kv_vec("workspace_center_m", wc, 2);
  j.kv("workspace_radius_m", f.world.r0);
  j.kv_vec("obstacle_cx_m", f.world.cx, 4).kv_vec("obstacle_cy_m", f.world.cy, 4).kv_vec("obstacle_r_m", f.world.r, 4);
  j.kv("kappa", f.world.kappa).kv("k", f.k);
  j.kv("adapt", f.adapt);
  j.kv_vec("Gamma2", f.gamma, 5).kv_vec("theta0", f.theta0, 5);
  j.kv("lyapunov_gamma", f.lyap_gamma).kv("min_abs_det", f.min_abs_det);
  j.end_object();
  j.end_object();
  j.save(path);
}

template Metrics run_scenario<double>(const ScenarioConfig&, const std::string&);
template Metrics run_scenario<float>(const ScenarioConfig&, const std::string&);
template Metrics run_scenario<fw::RobotFixed>(const ScenarioConfig&, const std::string&);

template Metrics run_with_frozen<double>(const ScenarioConfig&, const std::string&);
template Metrics run_with_frozen<float>(const ScenarioConfig&, const std::string&);
template Metrics run_with_frozen<fw::RobotFixed>(const ScenarioConfig&, const std::string&);

}  // namespace sim::robot
