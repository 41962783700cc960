// Wing section model (thesis (3.1)-(3.2), (3.49)-(3.50)) and its observer-canonical
// (output-feedback) form (3.7)-(3.9), (B.2), derived here because (B.1)/(B.3) are garbled.
//
// Physical model, q = [h, alpha], z = [h, alpha, hdot, alphadot]:
//   M qdd + (Cs + Ca) qd + (Ks + Ka) q + [0; N(alpha)] = F_beta beta
//   M = [m, m xa b; m xa b, Ia],  Cs = diag(ch, ca),  Ks = diag(kh, kappa1)
//   L = rho U^2 b cla (alpha + hd/U + (1/2 - a) b ad/U) + rho U^2 b clb beta    (lift, up)
//   Mo = rho U^2 b^2 cma (alpha + hd/U + (1/2 - a) b ad/U) + rho U^2 b^2 cmb beta (nose up)
//   right-hand side [-L; Mo]; the alpha-terms of L and Mo move to the left as Ka, Ca.
//   k_alpha(alpha) alpha = kappa1 alpha + N(alpha),  N = kappa2 a^2 + ... + kappa5 a^5 (3.50)
// Linear part: zdot = Az z + bu u_beta + bN N(y), y = c z = alpha, u_beta = U^2 beta.
//
// Transformation (derivation, docs/wing.md): with D(s) = det(sI - Az) = s^4 + d1 s^3 + d2 s^2
// + d3 s + d4, define x = T z with the rows
//   t1 = c,  t_{i+1} = t_i Az + d_i c   (i = 1..3).
// Then x1 = y and, by Cayley-Hamilton (t4 Az + d4 c = c D(Az) = 0),
//   xdot = A x - d y + (T bu) u_beta + (T bN) N(y),   A = upper shift.
// c bu = c bN = 0 (forces act on accelerations), so (T bu)_1 = (T bN)_1 = 0:
//   B = T bu = [0, beta2, beta3, beta4]  -- the numerator of alpha(s)/u_beta(s)
//   G = T bN = [0, g2, g3, g4]           -- the numerator of alpha(s)/N(s)
// and phi(y) = W(y) theta with the (B.2) regressor:
//   theta_1..4   = -d1..-d4                       (columns y e1 .. y e4)
//   theta_{5+3(k-2)+(r-2)} = kappa_k g_r          (columns y^k e_r, k = 2..5, r = 2..4)
// Everything here is init-time double arithmetic; the controllers cast the results to S.
#pragma once

#include <cstdint>

#include "fw/core/eigen.hpp"

#include <Eigen/LU>

namespace fw::wing {

constexpr int kNumTheta = 16;  ///< p of (3.9): 4 linear + 12 polynomial columns of W
constexpr int kNumFilters = 1 + kNumTheta + 3;  ///< xi0, Xi_1..16, v2..v4 = 20 columns x 4 = 80 states
constexpr int kNumTheta0 = kNumTheta + 3;       ///< (3.23): 1/b2, theta/b2, b3/b2, b4/b2
constexpr int kNumTheta1 = kNumTheta + 3;       ///< (3.37): theta, b2, b3, b4

/// Physical parameters (3.49)-(3.50), SI units. Defaults are the thesis values; the signs of
/// the stiffness polynomial follow Ko, Kurdila & Strganac (1997):
/// k_alpha = 2.82 (1 - 22.1 a + 1315.5 a^2 - 8580 a^3 + 17289.7 a^4).
struct WingParams {
  double b = 0.135;      ///< semi-chord [m]
  double kh = 2844.4;    ///< plunge stiffness [N/m]
  double ch = 27.43;     ///< plunge damping [N s/m]
  double ca = 0.036;     ///< pitch damping [N m s]
  double rho = 1.225;    ///< air density [kg/m^3]
  double cla = 6.28;     ///< lift slope per alpha
  double clb = 3.358;    ///< lift slope per flap angle
  double cmb = -0.635;   ///< moment slope per flap angle
  double m = 12.387;     ///< mass [kg]
  double Ia = 0.065;     ///< pitch inertia about the elastic axis [kg m^2]
  double a = -0.4;       ///< elastic-axis position (semi-chords from mid-chord)
  double x_cg = 0.0873;  ///< the 0.0873 of x_alpha = [0.0873 - (b + a b)] / b [m]
  double kappa[5] = {2.82, -62.322, 3709.71, -24195.6, 48756.9};  ///< k_alpha = sum kappa_i a^(i-1)

  double cma() const { return (0.5 + a) * cla; }
  double xa() const { return (x_cg - (b + a * b)) / b; }
  /// k_alpha(alpha) * alpha (the pitch spring moment).
  double spring_moment(double al) const {
    double s = 0.0, p = al;
    for (double k : kappa) {
      s += k * p;
      p *= al;
    }
    return s;
  }
  /// The nonlinear part N(alpha) = k_alpha(alpha) alpha - kappa_1 alpha.
  double spring_nonlinear(double al) const { return spring_moment(al) - kappa[0] * al; }
};

/// Linearised physical model at U in z = [h, alpha, hdot, alphadot]; u_beta = U^2 beta.
struct LinearModel {
  Mat4<double> Az;
  Vec4<double> bu;  ///< input column for u_beta = U^2 beta
  Vec4<double> bN;  ///< input column for the nonlinear spring moment N(alpha)
  RowVec<double, 4> c;  ///< y = c z = alpha
};

inline LinearModel linearize(const WingParams& p, double U) {
  const double xa = p.xa();
  const double mx = p.m * xa * p.b;
  const double det = p.m * p.Ia - mx * mx;
  // inverse of the mass matrix
  const double mi00 = p.Ia / det, mi01 = -mx / det, mi11 = p.m / det;
  const double q = p.rho * U * U;  // dynamic-pressure-like factor rho U^2
  const double lift_a = q * p.b * p.cla;               // dL/dalpha
  const double mom_a = q * p.b * p.b * p.cma();        // dMo/dalpha
  const double lift_hd = p.rho * U * p.b * p.cla;      // dL/dhdot
  const double mom_hd = p.rho * U * p.b * p.b * p.cma();
  const double lift_ad = lift_hd * (0.5 - p.a) * p.b;  // dL/dalphadot
  const double mom_ad = mom_hd * (0.5 - p.a) * p.b;
  // left-hand-side stiffness and damping (structure + aero moved over)
  const double K[2][2] = {{p.kh, lift_a}, {0.0, p.kappa[0] - mom_a}};
  const double C[2][2] = {{p.ch + lift_hd, lift_ad}, {-mom_hd, p.ca - mom_ad}};
  const double Mi[2][2] = {{mi00, mi01}, {mi01, mi11}};
  LinearModel lm;
  lm.Az.setZero();
  lm.Az(0, 2) = 1.0;
  lm.Az(1, 3) = 1.0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      double sk = 0.0, sc = 0.0;
      for (int l = 0; l < 2; ++l) {
        sk += Mi[i][l] * K[l][j];
        sc += Mi[i][l] * C[l][j];
      }
      lm.Az(2 + i, j) = -sk;
      lm.Az(2 + i, 2 + j) = -sc;
    }
  }
  // flap force per u_beta = U^2 beta: [-rho b clb; rho b^2 cmb]
  const double fb0 = -p.rho * p.b * p.clb, fb1 = p.rho * p.b * p.b * p.cmb;
  lm.bu << 0.0, 0.0, Mi[0][0] * fb0 + Mi[0][1] * fb1, Mi[1][0] * fb0 + Mi[1][1] * fb1;
  lm.bN << 0.0, 0.0, -Mi[0][1], -Mi[1][1];
  lm.c << 0.0, 1.0, 0.0, 0.0;
  return lm;
}

/// Characteristic polynomial s^4 + d1 s^3 + d2 s^2 + d3 s + d4 of a 4x4 matrix
/// (Faddeev-LeVerrier); returns [d1, d2, d3, d4].
inline Vec4<double> char_poly(const Mat4<double>& A) {
  Vec4<double> d;
  Mat4<double> Mk = Mat4<double>::Identity();  // M_1 = I
  double ck = 0.0;
  for (int k = 1; k <= 4; ++k) {
    if (k > 1) Mk = (A * Mk + ck * Mat4<double>::Identity()).eval();
    const Mat4<double> AM = A * Mk;
    ck = -AM.trace() / static_cast<double>(k);
    d(k - 1) = ck;
  }
  return d;
}

/// Observer-canonical form (3.7) of the model at U, with every piece of the derivation.
struct OutputFeedbackModel {
  double U = 0.0;
  Vec4<double> d;       ///< denominator coefficients d1..d4
  Mat4<double> T;       ///< x = T z
  Vec4<double> B;       ///< [0, beta2, beta3, beta4]
  Vec4<double> G;       ///< [0, g2, g3, g4] (nonlinear spring channel)
  Vec<double, kNumTheta> theta;  ///< (B.3), this project's ordering of (B.2)
  double obs_det = 0.0; ///< det [c; c Az; c Az^2; c Az^3] (Kalman observability test (3.6))
  double beta2() const { return B(1); }
  double beta3() const { return B(2); }
  double beta4() const { return B(3); }
  /// theta_0 of (3.23): [1/b2, theta_1/b2 .. theta_16/b2, b3/b2, b4/b2].
  Vec<double, kNumTheta0> theta0() const {
    Vec<double, kNumTheta0> t;
    t(0) = 1.0 / B(1);
    for (int j = 0; j < kNumTheta; ++j) t(1 + j) = theta(j) / B(1);
    t(kNumTheta + 1) = B(2) / B(1);
    t(kNumTheta + 2) = B(3) / B(1);
    return t;
  }
  /// theta_1 of (3.37): [theta_1 .. theta_16, b2, b3, b4].
  Vec<double, kNumTheta1> theta1() const {
    Vec<double, kNumTheta1> t;
    for (int j = 0; j < kNumTheta; ++j) t(j) = theta(j);
    t(kNumTheta) = B(1);
    t(kNumTheta + 1) = B(2);
    t(kNumTheta + 2) = B(3);
    return t;
  }
};

/// Row (0-based) of x that column j of W(y) drives, and the power of y (B.2).
constexpr int regressor_row(int j) { return j < 4 ? j : 1 + (j - 4) % 3; }
constexpr unsigned regressor_power(int j) { return j < 4 ? 1U : static_cast<unsigned>(2 + (j - 4) / 3); }

/// Nonzero entries w_j(y) of the columns of W(y) (B.2): W_j = w_j(y) e_{row(j)}.
template <typename S>
Vec<S, kNumTheta> regressor(S y) {
  Vec<S, kNumTheta> w;
  const S y2 = y * y, y3 = y2 * y, y4 = y3 * y, y5 = y4 * y;
  const S pw[4] = {y2, y3, y4, y5};
  for (int j = 0; j < 4; ++j) w(j) = y;
  for (int j = 4; j < kNumTheta; ++j) w(j) = pw[(j - 4) / 3];
  return w;
}

inline OutputFeedbackModel derive_output_feedback(const WingParams& p, double U) {
  const LinearModel lm = linearize(p, U);
  OutputFeedbackModel of;
  of.U = U;
  of.d = char_poly(lm.Az);
  of.T.row(0) = lm.c;
  for (int i = 1; i < 4; ++i) of.T.row(i) = of.T.row(i - 1) * lm.Az + of.d(i - 1) * lm.c;
  of.B = of.T * lm.bu;
  of.G = of.T * lm.bN;
  for (int j = 0; j < 4; ++j) of.theta(j) = -of.d(j);
  for (int j = 4; j < kNumTheta; ++j) {
    const int k = static_cast<int>(regressor_power(j));
    of.theta(j) = p.kappa[k - 1] * of.G(regressor_row(j));
  }
  Mat4<double> O;
  O.row(0) = lm.c;
  for (int i = 1; i < 4; ++i) O.row(i) = O.row(i - 1) * lm.Az;
  of.obs_det = O.determinant();
  return of;
}

/// Right-hand side of the transformed model (3.7): xdot = A x + W(y) theta + B u_beta.
inline Vec4<double> output_feedback_rhs(const OutputFeedbackModel& of, const Vec4<double>& x, double u_beta) {
  Vec4<double> xd;
  xd << x(1), x(2), x(3), 0.0;
  const Vec<double, kNumTheta> w = regressor(x(0));
  for (int j = 0; j < kNumTheta; ++j) xd(regressor_row(j)) += w(j) * of.theta(j);
  xd += of.B * u_beta;
  return xd;
}

}  // namespace fw::wing
