// hil analyze wing --U <m/s>   : output-feedback-form coefficients, zero dynamics, open-loop
//                                eigenvalues, observability determinant (JSON)
// hil analyze wing --boundary  : open-loop linear stability boundary in U, flutter or divergence
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "fw/control/wing/output_feedback_model.hpp"
#include "sim/json.hpp"
#include "wing_analysis.hpp"

namespace sim::wing {

std::vector<std::complex<double>> open_loop_eigenvalues(const fw::wing::WingParams& p, double U) {
  const auto lm = fw::wing::linearize(p, U);
  Eigen::EigenSolver<Eigen::Matrix4d> es(lm.Az);
  std::vector<std::complex<double>> ev;
  for (int i = 0; i < 4; ++i) ev.push_back(es.eigenvalues()(i));
  return ev;
}

std::vector<std::complex<double>> zero_dynamics(double b2, double b3, double b4) {
  const std::complex<double> disc = std::sqrt(std::complex<double>(b3 * b3 - 4.0 * b2 * b4, 0.0));
  return {(-b3 + disc) / (2.0 * b2), (-b3 - disc) / (2.0 * b2)};
}

Boundary stability_boundary(const fw::wing::WingParams& p, double u_lo, double u_hi) {
  auto max_re = [&](double U, std::complex<double>* which) {
    double best = -1e300;
    for (const auto& e : open_loop_eigenvalues(p, U)) {
      if (e.real() > best) {
        best = e.real();
        if (which) *which = e;
      }
    }
    return best;
  };
  Boundary b;
  const double step = 0.01;
  double prev = u_lo;
  for (double U = u_lo; U <= u_hi; U += step) {
    if (max_re(U, nullptr) > 0.0) {
      double lo = prev, hi = U;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (max_re(mid, nullptr) > 0.0 ? hi : lo) = mid;
      }
      b.found = true;
      b.U = 0.5 * (lo + hi);
      std::complex<double> e;
      max_re(b.U, &e);
      b.crossing = e;
      b.kind = std::fabs(e.imag()) < 1e-3 ? "divergence" : "flutter";
      return b;
    }
    prev = U;
  }
  return b;
}

int analyze(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--sweep") return sweep(args);
  }
  double U = 20.0;
  bool boundary = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--U" && i + 1 < args.size()) U = std::stod(args[++i]);
    else if (args[i].rfind("--U=", 0) == 0) U = std::stod(args[i].substr(4));
    else if (args[i] == "--boundary") boundary = true;
    else {
      std::fprintf(stderr, "usage: hil analyze wing [--U m/s] [--boundary] | --sweep [...] (docs/wing.md)\n");
      return 2;
    }
  }
  const fw::wing::WingParams p;
  Json j;
  j.begin_object();
  if (boundary) {
    const Boundary b = stability_boundary(p, 0.5, 60.0);
    j.kv("found", b.found).kv("U_boundary_m_s", b.U).kv("kind", b.kind);
    j.kv("crossing_eigenvalue_re", b.crossing.real()).kv("crossing_eigenvalue_im", b.crossing.imag());
    const auto of = fw::wing::derive_output_feedback(p, b.U);
    j.kv("d4_at_boundary", of.d(3));
    j.kv("note", "divergence: a real eigenvalue crosses 0 (d4 = det(-Az) changes sign); flutter: a complex pair crosses");
    j.kv("thesis_implied_U_flutter_fig3_2", 20.0 / 1.6).kv("thesis_implied_U_flutter_fig3_3", 15.0 / 1.25);
  } else {
    const auto of = fw::wing::derive_output_feedback(p, U);
    j.kv("U_m_s", U);
    j.kv("beta2", of.beta2()).kv("beta3", of.beta3()).kv("beta4", of.beta4());
    const auto zd = zero_dynamics(of.beta2(), of.beta3(), of.beta4());
    j.begin_array("zero_dynamics_eigenvalues");
    for (const auto& e : zd) {
      j.begin_object().kv("re", e.real()).kv("im", e.imag()).end_object();
    }
    j.end_array();
    j.begin_array("open_loop_eigenvalues");
    for (const auto& e : open_loop_eigenvalues(p, U)) {
      j.begin_object().kv("re", e.real()).kv("im", e.imag()).end_object();
    }
    j.end_array();
    j.kv("observability_determinant", of.obs_det);
    j.kv_vec("denominator_d1_d4", of.d, 4);
    j.kv_vec("theta", of.theta, fw::wing::kNumTheta);
    j.kv_vec("g_nonlinear_channel", of.G, 4);
    j.begin_object("thesis_appendix_B");
    j.kv("beta2_abs", 0.1655).kv("beta3_abs", 0.6275).kv("beta4_abs", 50.4645);
    j.kv("zero_dynamics_re", -1.8958).kv("zero_dynamics_im_as_printed", 5.7458);
    j.kv("note", "thesis Re = -beta3/(2 beta2) with |beta3| = 0.6275; its Im = sqrt(4 b2 b4 - b3^2) is not divided by 2 b2");
    j.end_object();
  }
  j.end_object();
  std::printf("%s\n", j.text().c_str());
  return 0;
}

}  // namespace sim::wing
