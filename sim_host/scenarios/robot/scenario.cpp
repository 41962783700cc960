#include "sim/robot/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <vector>

#include "fw/app/loop.hpp"
#include "fw/control/robot/navigation_function.hpp"
#include "fw/control/robot/velocity_field.hpp"
#include "fw/timing/host_clock.hpp"
#include "sim/json.hpp"
#include "sim/timing_json.hpp"
#include "sim/robot/inproc.hpp"
#include "sim/trace.hpp"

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
  c.name = "robot-vfc";
  c.mode = fw::app::RobotMode::kVelocityField;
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
  c.name = "robot-nf";
  c.mode = fw::app::RobotMode::kNavigation;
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

namespace {

void write_config_json(const ScenarioConfig& c, const std::string& scalar, const std::string& path) {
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

using D2 = fw::Vec2<double>;
using Th = fw::robot::Theta<double>;

D2 v2(const std::array<double, 2>& a) { return D2(a[0], a[1]); }

/// V1 (2.21) in double at the true state.
double lyapunov_v1(const fw::robot::AdaptiveVelocityField<double>::Params& p, const D2& q, const D2& qd,
                   const Th& theta, const Th& theta_hat, D2& eta_true) {
  fw::robot::JointField<double> jf;
  if (fw::robot::contour_field_joint(p.geometry, p.field, q, p.min_abs_det, jf) != fw::robot::Status::kOk) {
    eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  }
  eta_true = qd - jf.v;
  double v = 0.5 * eta_true.dot(fw::robot::mass_matrix(theta, q) * eta_true);
  for (int i = 0; i < 5; ++i) v += 0.5 * fw::square(theta(i) - theta_hat(i)) / p.gamma[i];
  return v;
}

/// V2 (2.36) in double at the true state.
double lyapunov_v2(const fw::robot::AdaptiveNavigation<double>::Params& p, const D2& q, const D2& qd,
                   const Th& theta, const Th& theta_hat, D2& eta_true, double& phi) {
  using Nf = fw::robot::AdaptiveNavigation<double>;
  Nf::Terms t;
  if (Nf::terms(p, q, qd, t) != fw::robot::Status::kOk) {
    eta_true.setConstant(std::numeric_limits<double>::quiet_NaN());
    phi = t.phi;
    return std::numeric_limits<double>::quiet_NaN();
  }
  eta_true = t.eta;
  phi = t.phi;
  const fw::Mat2<double> mx = t.jinv.transpose() * fw::robot::mass_matrix(theta, q) * t.jinv;
  double inner = 0.5 * t.eta.dot(mx * t.eta);
  for (int i = 0; i < 5; ++i) inner += 0.5 * fw::square(theta(i) - theta_hat(i)) / p.gamma[i];
  return t.phi + p.lyap_gamma * inner;
}

}  // namespace

template <typename S>
Metrics run_scenario(const ScenarioConfig& cfg, const std::string& out_dir) {
  using Node = fw::app::RobotNode<S>;
  const bool vfc = cfg.mode == fw::app::RobotMode::kVelocityField;
  fw::app::RobotNodeConfig<double> ncfg_d = cfg.node;
  ncfg_d.mode = cfg.mode;
  ncfg_d.dt_s = cfg.dt_s;
  const fw::app::RobotNodeConfig<S> ncfg = cast_config<S>(ncfg_d);

  Plant plant(cfg.plant);
  plant.reset(cfg.q0);
  InprocBus bus;
  Node node(bus.enc1, bus.enc2, bus.dac1, bus.dac2, ncfg);
  fw::timing::HostClock clock;  // wall time per phase -> timing.json (measured, not enforced)
  fw::app::LoopConfig lc;
  lc.enforce_budget = false;  // lockstep: the plant waits; keeps the trace deterministic
  lc.period_ns = static_cast<std::uint32_t>(cfg.dt_s * 1e9 + 0.5);
  fw::app::ControlLoop<Node> loop(node, clock, lc);

  const bool write = !out_dir.empty();
  TraceWriter tr;
  if (write) {
    std::filesystem::create_directories(out_dir);
    write_config_json(cfg, std::is_same_v<S, float> ? "float" : "double", out_dir + "/scenario.json");
    tr.open(out_dir + "/trace.csv",
            {"t", "q1", "q2", "qd1", "qd2", "tau1", "tau2", "x1", "x2", "qm1", "qm2", "qdhat1", "qdhat2", "eta1",
             "eta2", "eta_true1", "eta_true2", "th1", "th2", "th3", "th4", "th5", "V", "phi", "contour_err",
             "clearance", "tau_cmd1", "tau_cmd2", "limited", "safe", "status"});
  }

  const auto th_arr = plant.theta();
  Th theta;
  for (int i = 0; i < 5; ++i) theta(i) = th_arr[static_cast<std::size_t>(i)];
  const auto& fp = ncfg_d.vfc.field;
  const auto& world = ncfg_d.nf.world;
  const D2 goal(world.goal1, world.goal2);

  const long steps = std::lround(cfg.duration_s / cfg.dt_s);
  const double t_window = cfg.duration_s - cfg.metrics_window_s;
  double contour_err_last = 0.0, eta_max_last = 0.0, eta_max_all = 0.0, contour_sq_last = 0.0;
  double eta_sq_last = 0.0;
  long n_last = 0;
  double goal_err_integral = 0.0;
  double ang_prev = 0.0, ang_unwrapped = 0.0, ang_at_window = 0.0;
  bool have_ang = false, have_window = false;
  double t_reach_contour = -1.0;
  double v0 = std::numeric_limits<double>::quiet_NaN(), v_prev = v0, v_last = v0, v_max_rise = 0.0, v_sum_rise = 0.0;
  double th_min[5], th_max[5];
  for (int i = 0; i < 5; ++i) {
    th_min[i] = std::numeric_limits<double>::infinity();
    th_max[i] = -std::numeric_limits<double>::infinity();
  }
  double min_clear = std::numeric_limits<double>::infinity(), min_ws_clear = std::numeric_limits<double>::infinity();
  double t_goal = -1.0, final_err = 0.0, phi0 = 0.0;
  long limited_periods = 0, safe_periods = 0, bad_v = 0;
  double tau_abs_max[2] = {0.0, 0.0};

  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * cfg.dt_s;
    bus.set(plant.sense());
    const fw::app::LoopReport rep = loop.run_once(static_cast<std::uint32_t>(k));
    plant.actuate(bus.cmd());
    const auto& in = node.internals();

    const D2 q = v2(plant.q()), qd = v2(plant.qd());
    const auto xa = plant.x();
    const D2 x(xa[0], xa[1]);
    Th th_hat;
    for (int i = 0; i < 5; ++i) {
      th_hat(i) = static_cast<double>(in.theta_hat(i));
      th_min[i] = std::min(th_min[i], th_hat(i));
      th_max[i] = std::max(th_max[i], th_hat(i));
    }
    D2 eta_true;
    double v = 0.0, phi = 0.0;
    const double cerr = std::hypot(x(0) - fp.xc1, x(1) - fp.xc2) - fp.r0;
    fw::robot::NavValue<double> nv;
    (void)fw::robot::navigation_function(world, x, nv);
    if (vfc) {
      v = lyapunov_v1(ncfg_d.vfc, q, qd, theta, th_hat, eta_true);
    } else {
      v = lyapunov_v2(ncfg_d.nf, q, qd, theta, th_hat, eta_true, phi);
      min_clear = std::min(min_clear, nv.clearance);
      min_ws_clear = std::min(min_ws_clear, world.r0 - std::hypot(x(0) - world.c01, x(1) - world.c02));
      if (k == 0) phi0 = phi;
    }
    if (!std::isfinite(v)) ++bad_v;
    if (k == 0) v0 = v;
    if (k > 0 && std::isfinite(v) && std::isfinite(v_prev)) {
      const double rise = v - v_prev;
      if (rise > 0.0) {
        v_max_rise = std::max(v_max_rise, rise);
        v_sum_rise += rise;
      }
    }
    v_prev = v;
    v_last = v;
    if (in.limited) ++limited_periods;
    if (rep.safe) ++safe_periods;
    for (int i = 0; i < 2; ++i) tau_abs_max[i] = std::max(tau_abs_max[i], std::fabs(plant.tau()[static_cast<std::size_t>(i)]));

    if (vfc) {
      const double ang = std::atan2(x(1) - fp.xc2, x(0) - fp.xc1);
      if (have_ang) {
        double d = ang - ang_prev;
        while (d > kPi) d -= 2.0 * kPi;
        while (d < -kPi) d += 2.0 * kPi;
        ang_unwrapped += d;
      }
      have_ang = true;
      ang_prev = ang;
      if (t_reach_contour < 0.0 && std::fabs(cerr) < 5e-3) t_reach_contour = t;
      const double em = std::max(std::fabs(eta_true(0)), std::fabs(eta_true(1)));
      eta_max_all = std::max(eta_max_all, em);
      if (t >= t_window - 1e-12) {
        if (!have_window) {
          ang_at_window = ang_unwrapped;
          have_window = true;
        }
        contour_err_last = std::max(contour_err_last, std::fabs(cerr));
        contour_sq_last += cerr * cerr;
        eta_sq_last += eta_true.squaredNorm();
        ++n_last;
        eta_max_last = std::max(eta_max_last, em);
      }
    } else {
      const double e = (x - goal).norm();
      if (e < cfg.goal_tolerance_m) {
        if (t_goal < 0.0) t_goal = t;
      } else {
        t_goal = -1.0;
      }
      final_err = e;
      if (k < steps) goal_err_integral += e * cfg.dt_s;
    }

    if (write) {
      tr.row({t, q(0), q(1), qd(0), qd(1), plant.tau()[0], plant.tau()[1], x(0), x(1), static_cast<double>(in.q(0)),
              static_cast<double>(in.q(1)), static_cast<double>(in.qd(0)), static_cast<double>(in.qd(1)),
              static_cast<double>(in.eta(0)), static_cast<double>(in.eta(1)), eta_true(0), eta_true(1), th_hat(0),
              th_hat(1), th_hat(2), th_hat(3), th_hat(4), v, vfc ? 0.0 : phi, cerr, nv.clearance,
              static_cast<double>(in.tau_cmd(0)), static_cast<double>(in.tau_cmd(1)), in.limited ? 1.0 : 0.0,
              rep.safe ? 1.0 : 0.0, static_cast<double>(static_cast<int>(in.status))});
    }
    if (k < steps) plant.advance(cfg.dt_s);
  }
  if (write) sim::write_timing_json(out_dir + "/timing.json", "robot_node", loop);

  Metrics m;
  auto& mv = m.values;
  bool bounded = true;
  for (int i = 0; i < 5; ++i) {
    const std::string n = std::to_string(i + 1);
    mv["theta_hat" + n + "_min"] = th_min[i];
    mv["theta_hat" + n + "_max"] = th_max[i];
    mv["theta_hat" + n + "_end"] = static_cast<double>(node.internals().theta_hat(i));
    if (!std::isfinite(th_min[i]) || !std::isfinite(th_max[i]) || std::fabs(th_min[i]) > 100.0 ||
        std::fabs(th_max[i]) > 100.0)
      bounded = false;
  }
  mv["V0"] = v0;
  mv["V_end"] = v_last;
  mv["V_max_rise_per_step"] = v_max_rise;
  mv["V_sum_of_rises"] = v_sum_rise;
  mv["V_undefined_periods"] = static_cast<double>(bad_v);
  mv["limited_periods"] = static_cast<double>(limited_periods);
  mv["safe_periods"] = static_cast<double>(safe_periods);
  mv["tau1_abs_max_Nm"] = tau_abs_max[0];
  mv["tau2_abs_max_Nm"] = tau_abs_max[1];
  char buf[256];
  if (vfc) {
    const double dang = ang_unwrapped - ang_at_window;
    const double lap = dang > 0.0 ? 2.0 * kPi * cfg.metrics_window_s / dang : std::numeric_limits<double>::infinity();
    mv["contour_err_max_last_window_m"] = contour_err_last;
    mv["eta1_rms_last_window_rad_s"] = n_last > 0 ? std::sqrt(eta_sq_last / static_cast<double>(n_last)) : 0.0;
    mv["contour_err_rms_last_window_m"] = n_last > 0 ? std::sqrt(contour_sq_last / static_cast<double>(n_last)) : 0.0;
    mv["lap_time_s"] = lap;
    mv["laps_total"] = ang_unwrapped / (2.0 * kPi);
    mv["eta1_abs_max_all_rad_s"] = eta_max_all;
    mv["eta1_abs_max_last_window_rad_s"] = eta_max_last;
    mv["t_reach_contour_5mm_s"] = t_reach_contour;
    m.ok = bounded && contour_err_last < 5e-3 && lap > 3.0 && lap < 8.0 && t_reach_contour >= 0.0 && bad_v == 0 &&
           safe_periods == 0;
    std::snprintf(buf, sizeof buf,
                  "contour error (last %.0f s) max %.2f mm, lap %.2f s, max|eta1| %.3f rad/s (last %.0f s %.3f), "
                  "estimates bounded: %s",
                  cfg.metrics_window_s, contour_err_last * 1e3, lap, eta_max_all, cfg.metrics_window_s, eta_max_last,
                  bounded ? "yes" : "no");
  } else {
    mv["final_error_m"] = final_err;
    mv["goal_error_integral_m_s"] = goal_err_integral;
    mv["t_reach_goal_s"] = t_goal;
    mv["min_clearance_m"] = min_clear;
    mv["min_workspace_clearance_m"] = min_ws_clear;
    mv["phi0"] = phi0;
    mv["condition_2_44_value"] = v0;  // V2(0) = φ(x0) + γ Ψ(q(0), 0); (2.44) asks < 1
    m.ok = bounded && final_err < 2e-3 && t_goal >= 0.0 && min_clear > 0.0 && bad_v == 0 && safe_periods == 0 &&
           v_last < v0;
    std::snprintf(buf, sizeof buf,
                  "final error %.3f mm, reached (<%.0f mm) at %.2f s, min clearance %.1f mm, V2 %.3f -> %.3g "
                  "(max rise/step %.2e)",
                  final_err * 1e3, cfg.goal_tolerance_m * 1e3, t_goal, min_clear * 1e3, v0, v_last, v_max_rise);
  }
  m.headline = buf;
  return m;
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

template Metrics run_scenario<double>(const ScenarioConfig&, const std::string&);
template Metrics run_scenario<float>(const ScenarioConfig&, const std::string&);
template Metrics run_scenario<fw::RobotFixed>(const ScenarioConfig&, const std::string&);

template Metrics run_with_frozen<double>(const ScenarioConfig&, const std::string&);
template Metrics run_with_frozen<float>(const ScenarioConfig&, const std::string&);
template Metrics run_with_frozen<fw::RobotFixed>(const ScenarioConfig&, const std::string&);

}  // namespace sim::robot
