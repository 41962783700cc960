// The wing's scenario definition (wing_definition.hpp) and its in-process runs.
#include "wing_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "fw/app/wing_config.hpp"
#include "sim/can/scenario.hpp"
#include "sim/cli.hpp"
#include "sim/json.hpp"
#include "wing_definition.hpp"

namespace sim::wing {

ScenarioConfig make_config(const std::string& name) {
  namespace wc = fw::app::wing_config;
  const wc::Scenario* node = wc::find_scenario(name.c_str());
  if (node == nullptr) throw std::runtime_error("unknown wing scenario " + name);
  ScenarioConfig c;
  c.name = name;
  c.duration = node == &wc::kU15Lco ? 40.0 : 20.0;
  // The node's side (rate, U, switch-on, controller) is the firmware's (fw/app/wing_config.hpp).
  c.U = node->U;
  c.control_on_time = node->control_on_s;
  c.dt = wc::kDt;
  c.ctl = wc::flutter_params(*node);
  c.plant.U = c.U;
  c.plant.alpha0 = 0.1;
  return c;
}

void apply_ideal_actuator(ScenarioConfig& c) {
  c.plant.servo = false;
  c.plant.unlimited = true;
  c.ctl.act.mode = fw::wing::ActuatorMode::kNone;
  c.ctl.travel = 1000.0;
  c.ctl.flap_plausible = 1000.0;
  c.ctl.pitch_plausible = 1000.0;
  c.ctl.freeze_on_saturation = false;
  c.ctl.ab.adapt_e2_max = 0.0;
  c.ctl.ab.theta_bar_max = 1e6;
}

void set_loop_rate(ScenarioConfig& c, double rate_hz) {
  c.dt = 1.0 / rate_hz;
  c.ctl.ab.dt = c.dt;
  c.ctl.act.dt = c.dt;
}

std::string config_json(const ScenarioConfig& c, const std::string& scalar) {
  Json j;
  j.begin_object();
  j.kv("scenario", c.name).kv("scalar", scalar).kv("U_m_s", c.U).kv("duration_s", c.duration);
  j.kv("control_on_time_s", c.control_on_time).kv("dt_s", c.dt).kv("loop_rate_hz", 1.0 / c.dt);
  j.kv("settle_tol_rad", c.settle_tol);
  const auto& w = c.plant.wing;
  j.begin_object("wing");
  j.kv("b", w.b).kv("kh", w.kh).kv("ch", w.ch).kv("ca", w.ca).kv("rho", w.rho).kv("cla", w.cla);
  j.kv("clb", w.clb).kv("cma", w.cma()).kv("cmb", w.cmb).kv("m", w.m).kv("Ia", w.Ia).kv("a", w.a);
  j.kv("x_alpha", w.xa());
  j.kv_vec("kappa", w.kappa, 5);
  j.end_object();
  const auto& p = c.plant;
  j.begin_object("plant");
  j.kv("servo", p.servo).kv("flap_unlimited_without_servo", p.unlimited).kv("servo_wn_rad_s", p.servo_wn).kv("servo_zeta", p.servo_zeta);
  j.kv("p1", p.p1()).kv("p2", p.p2()).kv("flap_travel_rad", p.travel).kv("flap_rate_limit_rad_s", p.rate_limit);
  j.kv("pitch_encoder_bits", p.pitch_encoder_bits).kv("flap_encoder_bits", p.flap_encoder_bits);
  j.kv("flap_rate_lsb_rad_s", p.flap_rate_lsb).kv("rk4_substeps", p.substeps);
  j.kv("h0", p.h0).kv("alpha0", p.alpha0).kv("hd0", p.hd0).kv("alphad0", p.alphad0);
  j.end_object();
  const auto& a = c.ctl.ab;
  j.begin_object("controller");
  j.kv("filter_poles", a.filter_pole).kv("c11", a.c11).kv("d11", a.d11).kv("c22", a.c22).kv("d22", a.d22);
  j.kv("gamma1_normalised", a.gamma1).kv("gamma2_normalised", a.gamma2).kv("yd", a.yd);
  j.kv("initial_estimate_fraction_of_nominal", a.initial_fraction);
  j.kv("theta_bar_max_projection", a.theta_bar_max).kv("adapt_only_while_abs_e2_below", a.adapt_e2_max);
  j.kv("freeze_adaptation_after_saturated_period", c.ctl.freeze_on_saturation);
  j.kv("update_law", fw::wing::to_string(a.law)).kv("normalised_gradient_nu", a.nu);
  j.kv("known_sign_box_theta_bar_min", a.theta_bar_min);
  j.kv("node_flap_plausible_rad", c.ctl.flap_plausible).kv("node_pitch_plausible_rad", c.ctl.pitch_plausible);
  j.kv("update_law_integration", "trapezoid on sampled derivatives");
  j.kv("kfilter_discretisation", "exact for first-order-hold inputs (Van Loan), Phi/G0/G1 in double at init");
  j.kv("normalisation", "theta_bar_i = theta_i / |nominal theta_i| (design model at U); Gamma_raw = gamma diag(sigma^2)");
  const fw::wing::AdaptiveBackstepping<double> ab(a);
  j.kv_vec("sigma0", ab.sigma0(), fw::wing::kNumTheta0);
  j.kv_vec("sigma1", ab.sigma1(), fw::wing::kNumTheta1);
  j.kv_vec("kfilter_k", ab.filters().design().k, 4);
  j.kv("beta2", ab.model().beta2()).kv("beta3", ab.model().beta3()).kv("beta4", ab.model().beta4());
  j.kv_vec("theta_true", ab.model().theta, fw::wing::kNumTheta);
  j.end_object();
  const auto& act = c.ctl.act;
  j.begin_object("actuator_extension");
  j.kv("mode", fw::wing::to_string(act.mode)).kv("p1", act.p1).kv("p2", act.p2);
  j.kv("command_filter_wn", act.wf).kv("command_filter_zeta", act.zeta_f).kv("lambda", act.lambda);
  j.kv("ku", act.ku).kv("lambda_e2", act.lambda_e2).kv("travel", c.ctl.travel);
  j.kv("mu", act.lambda_e2 * act.ku / (c.U * c.U * c.U * c.U));
  j.end_object();
  j.end_object();
  return j.text();
}

const std::vector<ScenarioEntry>& scenario_table() {
  static const std::vector<ScenarioEntry> t = {
      {"wing-u20", "U = 20 m/s, control on at t = 0, alpha(0) = 0.1 rad (thesis fig 3.2)", true},
      {"wing-u15-lco", "U = 15 m/s, open loop 15 s (LCO), then control (figs 3.3-3.4)", true},
      {"wing-u20-zero-box",
       "U = 20, zero initial estimates (3.51), shipped actuator: thesis law vs known-sign box 0.5..4 (side by side)",
       false},
      {"wing-u15-zero-box",
       "U = 15 LCO switch-on, zero initial estimates, shipped actuator: thesis law vs known-sign box (side by side)",
       false},
      {"wing-u20-adapt40",
       "U = 20, estimates at 40 % of nominal, 60 s: adaptation on (gamma 0.003) vs frozen (side by side)", false},
  };
  return t;
}

void apply_options(ScenarioConfig& c, double duration_s, const std::vector<std::string>& extra) {
  namespace cli = sim::cli;
  constexpr double kBig = 1e9;
  if (duration_s > 0) c.duration = duration_s;
  for (const auto& kv : extra) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq), v = eq == std::string::npos ? "" : kv.substr(eq + 1);
    const std::string what = "--" + k;
    auto nonneg = [&] { return cli::parse_in(what, v, 0.0, kBig); };
    auto positive = [&] { return cli::parse_in(what, v, 0.0, kBig, true); };
    auto any = [&] { return cli::parse_in(what, v, -kBig, kBig); };
    if (k == "init-fraction") c.ctl.ab.initial_fraction = cli::parse_in(what, v, 0.0, 10.0);
    else if (k == "rate-hz") set_loop_rate(c, cli::parse_in(what, v, 0.0, 1e6, true));
    else if (k == "ideal") {
      if (cli::parse_flag(what, v)) apply_ideal_actuator(c);
    } else if (k == "law") {
      c.ctl.ab.law = cli::one_of(what, v, {"thesis", "normalised"}) == "normalised" ? fw::wing::UpdateLaw::kNormalisedGradient
                                                                                   : fw::wing::UpdateLaw::kThesisGradient;
    } else if (k == "nu") c.ctl.ab.nu = nonneg();
    else if (k == "theta-min") c.ctl.ab.theta_bar_min = nonneg();
    else if (k == "theta-max") c.ctl.ab.theta_bar_max = positive();
    else if (k == "gamma1") c.ctl.ab.gamma1 = nonneg();
    else if (k == "gamma2") c.ctl.ab.gamma2 = nonneg();
    else if (k == "actuator") {
      const std::string& m = cli::one_of(what, v, {"interconnected", "cascade", "none"});
      c.ctl.act.mode = m == "cascade" ? fw::wing::ActuatorMode::kCascade
                       : m == "none"  ? fw::wing::ActuatorMode::kNone
                                      : fw::wing::ActuatorMode::kInterconnected;
    } else if (k == "gamma") {
      c.ctl.ab.gamma1 = c.ctl.ab.gamma2 = nonneg();
    } else if (k == "servo") c.plant.servo = cli::parse_flag(what, v);
    else if (k == "freeze") c.ctl.freeze_on_saturation = cli::parse_flag(what, v);
    else if (k == "servo-wn") {
      c.plant.servo_wn = positive();
      c.ctl.act.p1 = c.plant.p1();
      c.ctl.act.p2 = c.plant.p2();
    } else if (k == "freeze-e2") c.ctl.ab.adapt_e2_max = nonneg();
    else if (k == "ku") c.ctl.act.ku = any();
    else if (k == "lambda") c.ctl.act.lambda = any();
    else if (k == "d22") c.ctl.ab.d22 = any();
    else if (k == "c22") c.ctl.ab.c22 = any();
    else if (k == "c11") c.ctl.ab.c11 = any();
    else if (k == "lambda-e2") c.ctl.act.lambda_e2 = any();
    else if (k == "wf") c.ctl.act.wf = positive();
    else if (k == "filter-pole") {
      c.ctl.ab.filter_pole = any();
      if (!(c.ctl.ab.filter_pole < 0.0)) throw cli::BadArgument(what + " '" + v + "': expected a negative pole [1/s]");
    }
    else throw cli::BadArgument("unknown wing option --" + kv + " (docs/wing.md)");
  }
}

bool Definition::config(const std::string& name, double duration_s, const std::vector<std::string>& extra, Config& c,
                        std::string& err) {
  if (fw::app::wing_config::find_scenario(name.c_str()) == nullptr) {
    err = "no wing scenario '" + name + "'";
    return false;
  }
  c = make_config(name);
  try {
    apply_options(c, duration_s, extra);
  } catch (const sim::cli::BadArgument& e) {
    err = e.what();
    return false;
  }
  return true;
}

std::vector<std::string> Definition::trace_columns() {
  return {"t",         "h",           "alpha",     "hd",        "alphad",        "beta",      "betad",
          "u",         "beta_d",      "beta_c",    "r",         "e1",            "e2",        "V2",
          "xtilde_norm", "thb0_norm", "thb1_norm", "th0_inv_beta2", "th1_beta2", "th1_beta3", "th1_beta4",
          "th1_theta2", "th1_theta4", "control_on", "safe"};
}
std::vector<std::string> Definition::plant_columns() {
  return {"t", "h", "alpha", "hd", "alphad", "beta", "betad", "u", "control_on"};
}
std::vector<std::string> Definition::node_columns() {
  std::vector<std::string> v = {"beta_d",    "beta_c",    "r",         "e1",         "e2",
                                "thb0_norm", "thb1_norm", "th0_inv_beta2", "th1_beta2", "th1_beta3",
                                "th1_beta4", "th1_theta2", "th1_theta4", "safe",      "safe_reason"};
  for (int i = 0; i < kTh0; ++i) v.push_back("th0hat_" + std::to_string(i));
  for (int i = 0; i < kTh1; ++i) v.push_back("th1hat_" + std::to_string(i));
  for (int i = 0; i < 4; ++i) v.push_back("xhat" + std::to_string(i + 1));
  return v;
}

void Definition::write_json(const Config& c, const std::string& scalar, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return;
  const std::string js = config_json(c, scalar);
  std::fputs(js.c_str(), f);
  std::fputc('\n', f);
  std::fclose(f);
}

// ---- plant adapter ----
Definition::Plant::Plant(const Config& c)
    : c_(c),
      plant_(c.plant),
      pitch_(hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0))),
      flap_(hal::can::find_message(hal::can::make_id(kNode, hal::can::kMsgSensor0 + 1))) {}

void Definition::Plant::sensor(std::uint32_t k, std::vector<hal::can::Frame>& out) {
  const hal::WingSensorMsg m = plant_.sense();
  const std::int32_t pr[3] = {m.pitch_urad, m.pitch_valid ? 1 : 0, 0};
  const std::int32_t fr[4] = {m.flap_angle_urad, m.flap_rate_10urad_s, m.flap_valid ? 1 : 0, 0};
  out.resize(2);
  sim::can::encode_sensor(*pitch_, pr, static_cast<std::uint8_t>(k % 16U), out[0]);
  sim::can::encode_sensor(*flap_, fr, static_cast<std::uint8_t>(k % 16U), out[1]);
}

void Definition::Plant::command(const hal::can::Decoded* cmd, const bool* got, bool hold_ok) {
  if (got[0]) applied_.flap_cmd_urad = cmd[0].raw[0];
  if (!hold_ok) applied_ = hal::WingActuatorMsg{};
  plant_.actuate(applied_);
}

void Definition::Plant::row(std::uint32_t k, std::vector<double>& o) const {
  const double t = static_cast<double>(k) * c_.dt;
  const bool on = t >= c_.control_on_time - 1e-9;
  const auto& z = plant_.z();
  o = {static_cast<double>(k), t, z[0], z[1], z[2], z[3], z[4], z[5], plant_.command(), on ? 1.0 : 0.0};
}

bool Definition::Plant::state_finite() const {
  bool finite = true;
  for (double v : plant_.z()) finite = finite && std::isfinite(v);
  return finite;
}

// ---- V2, |x̃| ----
Definition::Derive::Derive(const Config& c)
    : of_(fw::wing::derive_output_feedback(c.plant.wing, c.U)), ab_(c.ctl.ab) {}

std::vector<double> Definition::Derive::operator()(const Getter& g) const {
  static const auto names = [] {
    std::vector<std::string> v;
    for (int i = 0; i < kTh0; ++i) v.push_back("th0hat_" + std::to_string(i));
    for (int i = 0; i < kTh1; ++i) v.push_back("th1hat_" + std::to_string(i));
    return v;
  }();
  // x = T z (true state), x̃ = x - x̂ (x̂: the node's K-filter estimate with the true parameters)
  fw::Vec4<double> zz;
  zz << g("h"), g("alpha"), g("hd"), g("alphad");
  const fw::Vec4<double> x = of_.T * zz;
  const fw::Vec4<double> xhat(g("xhat1"), g("xhat2"), g("xhat3"), g("xhat4"));
  const fw::Vec4<double> xt = x - xhat;
  // V2 (3.39): AdaptiveBackstepping::lyapunov_v2's terms in its order, with the node's estimates
  const double e1 = g("e1"), e2 = g("e2");
  const auto& p = ab_.params();
  const auto t0 = of_.theta0();
  const auto t1 = of_.theta1();
  double v = 0.5 * e1 * e1 + 0.5 * e2 * e2;
  const double b2abs = ab_.model().beta2() < 0.0 ? -ab_.model().beta2() : ab_.model().beta2();
  for (int i = 0; i < kTh0; ++i) {
    const double d0 = t0(i) - g(names[static_cast<std::size_t>(i)]);
    v += 0.5 * b2abs * d0 * d0 / (p.gamma1 * ab_.sigma0()(i) * ab_.sigma0()(i));
    const double d1 = t1(i) - g(names[static_cast<std::size_t>(kTh0 + i)]);
    v += 0.5 * d1 * d1 / (p.gamma2 * ab_.sigma1()(i) * ab_.sigma1()(i));
  }
  v += (1.0 / p.d11 + 1.0 / p.d22) * xt.dot(ab_.P() * xt);
  return {v, xt.norm()};
}

// ---- metrics ----
void Definition::Metrics::add(const Getter& g) {
  sim::wing::Metrics& m = m_;
  ++n_;
  const double t = g("t");
  const bool on = g("control_on") != 0.0;
  const double h = g("h"), alpha = g("alpha"), beta = g("beta"), betad = g("betad"), u = g("u"), v2 = g("V2");
  const double nb0 = g("thb0_norm"), nb1 = g("thb1_norm");
  t_.push_back(t);
  u_.push_back(u);
  v2_.push_back(v2);
  m.thb0_end = nb0;
  m.thb1_end = nb1;
  for (const char* s : {"h", "alpha", "hd", "alphad", "beta", "betad"}) m.finite = m.finite && std::isfinite(g(s));
  if (g("safe") != 0.0) ++m.safe_periods;
  if (on) {
    m.max_abs_beta = std::max(m.max_abs_beta, std::fabs(beta));
    m.max_abs_u = std::max(m.max_abs_u, std::fabs(u));
    m.max_flap_rate = std::max(m.max_flap_rate, std::fabs(betad));
    m.theta_norm_max = std::max(m.theta_norm_max, std::max(nb0, nb1));
    m.max_abs_alpha_on = std::max(m.max_abs_alpha_on, std::fabs(alpha));
    m.iae_alpha += std::fabs(alpha) * c_.dt;
    if (v2_on_ < 0) v2_on_ = v2;
    v2_min_ = std::min(v2_min_, v2);
    m.v2_max_rise = std::max(m.v2_max_rise, v2 - v2_min_);
    m.v2_end = v2;
    if (std::fabs(alpha) >= c_.settle_tol) last_alpha_out_ = t;
    if (std::fabs(h) >= 1e-3) last_h_out_ = t;
  } else if (t >= c_.control_on_time - 3.0) {  // LCO figures over the last 3 s of open loop
    lco_max_ = std::max(lco_max_, alpha);
    lco_min_ = std::min(lco_min_, alpha);
    lco_sum_ += alpha;
    ++lco_n_;
    lco_t_.push_back(t);
    lco_a_.push_back(alpha);
  }
  if (t >= c_.duration - 1.0) {
    m.final_alpha = std::max(m.final_alpha, std::fabs(alpha));
    m.final_h = std::max(m.final_h, std::fabs(h));
  }
}

sim::wing::Metrics Definition::Metrics::finish() const {
  const ScenarioConfig& c = c_;
  sim::wing::Metrics m = m_;
  m.v2_start = v2_on_;
  {
    std::size_t first = 0;
    for (std::size_t i = 0; i < t_.size(); ++i) {
      if (t_[i] >= c.control_on_time - 1e-9 && std::fabs(u_[i]) >= c.plant.travel - 1e-5) {  // 1e-5: the fixed-point travel constant S(0.26) is 0.259995
        m.last_saturation = t_[i];
        first = i + 1;
      }
      if (first == 0 && t_[i] < c.control_on_time - 1e-9) first = i + 1;
    }
    double vmin = 1e300, rise = 0;
    for (std::size_t i = first; i < v2_.size(); ++i) {
      vmin = std::min(vmin, v2_[i]);
      rise = std::max(rise, v2_[i] - vmin);
    }
    m.v2_rel_rise_unsat = first < v2_.size() && v2_[first] > 0 ? rise / v2_[first] : 0;
  }
  m.v2_rel_rise = v2_on_ > 0 ? m.v2_max_rise / v2_on_ : 0;
  const double end = static_cast<double>(n_) * c.dt;
  auto settle = [&](double last_out) { return last_out < 0 ? c.control_on_time : (last_out + c.dt < end - 0.5 ? last_out + c.dt : -1.0); };
  m.settle_alpha = settle(last_alpha_out_);
  m.settle_h = settle(last_h_out_);
  m.suppress_time = m.settle_alpha >= 0 ? m.settle_alpha - c.control_on_time : -1;
  if (lco_n_ > 0) {
    m.lco_amp = 0.5 * (lco_max_ - lco_min_);
    m.lco_mean = lco_sum_ / static_cast<double>(lco_n_);
    // frequency: upward crossings of the mean
    int cross = 0;
    double t_first = -1, t_last = -1;
    for (std::size_t i = 1; i < lco_a_.size(); ++i) {
      if (lco_a_[i - 1] < m.lco_mean && lco_a_[i] >= m.lco_mean) {
        if (t_first < 0) t_first = lco_t_[i];
        t_last = lco_t_[i];
        ++cross;
      }
    }
    if (cross > 1) m.lco_freq = (cross - 1) / (t_last - t_first);
  }
  m.ok = m.finite && m.settle_alpha >= 0 && m.max_abs_beta <= c.plant.travel + 1e-9;
  return m;
}

RunOutput run_scenario(const ScenarioConfig& c, const std::string& scalar, const std::string& out_dir) {
  if (scalar == "double") return {sim::can::run_inproc<Definition, double>(c, out_dir)};
  if (scalar == "float") return {sim::can::run_inproc<Definition, float>(c, out_dir)};
  if (scalar == "fixed") return {sim::can::run_inproc<Definition, fw::WingFixed>(c, out_dir)};
  throw std::runtime_error("wing: --scalar " + scalar + " not supported (double|float)");
}

}  // namespace sim::wing
