// Linear analysis of the wing model (host only; `hil analyze wing`).
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "fw/control/wing/output_feedback_model.hpp"

namespace sim::wing {

struct Boundary {
  bool found = false;
  double U = 0.0;
  std::complex<double> crossing{};
  std::string kind = "none";
};

std::vector<std::complex<double>> open_loop_eigenvalues(const fw::wing::WingParams& p, double U);
std::vector<std::complex<double>> zero_dynamics(double b2, double b3, double b4);
Boundary stability_boundary(const fw::wing::WingParams& p, double u_lo, double u_hi);
int analyze(const std::vector<std::string>& args);
/// `hil analyze wing --sweep ...`: closed-loop runs over lists of U, actuator mode, gamma and
/// initial estimates (wing_sweep.cpp); one markdown row per run.
int sweep(const std::vector<std::string>& args);

}  // namespace sim::wing
