// K-filter bank (Kreisselmeier filters) of the output-feedback design, thesis (3.13)-(3.18):
//   A0 = A - k e1^T (Hurwitz),            A = upper shift (3.8)
//   xi0dot  = A0 xi0 + k y                 (3.13)
//   Xi_jdot = A0 Xi_j + W_j(y), j = 1..16  (3.14), W from (B.2)
//   v_idot  = A0 v_i + e_i u_beta, i=2,3,4 (3.16)
//   xhat = xi0 + sum theta_j Xi_j + sum beta_i v_i  (3.17), xtilde' = A0 xtilde (3.18)
// 4 x 20 = 80 states, stored column-wise in one fixed-size 4x20 matrix:
//   column 0 = xi0, columns 1..16 = Xi_1..Xi_16, columns 17..19 = v_2, v_3, v_4.
//
// Discretisation (a choice of this project): the filters are linear with constant A0, so
// they are integrated exactly for an input that is linear between samples (first-order
// hold on y_{k-1} -> y_k, u_{k-1} -> u_k): F_k = Phi F_{k-1} + G0 In_{k-1} + G1 (In_k -
// In_{k-1}), Phi = e^{A0 h}, G0 = int_0^h e^{A0 s} ds, G1 = int_0^h e^{A0 s} (h - s)/h ds.
// That is causal (only samples up to k are used), second-order accurate in h for a smooth
// y, and unconditionally stable; Phi, G0, G1 are computed once in double (Van Loan block
// exponential, scaling and squaring) and cast to S.
#pragma once

#include "fw/control/wing/output_feedback_model.hpp"
#include "fw/core/eigen.hpp"

namespace fw::wing {

/// e^{M} of a small fixed-size double matrix: scaling and squaring + 18-term Taylor series.
template <int N>
Mat<double, N, N> expm(const Mat<double, N, N>& M) {
  double norm = 0.0;
  for (int i = 0; i < N; ++i) {
    double row = 0.0;
    for (int j = 0; j < N; ++j) row += (M(i, j) < 0.0 ? -M(i, j) : M(i, j));
    if (row > norm) norm = row;
  }
  int s = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && s < 60) {
    scale *= 0.5;
    ++s;
  }
  const Mat<double, N, N> A = M * scale;
  Mat<double, N, N> E = Mat<double, N, N>::Identity();
  Mat<double, N, N> term = Mat<double, N, N>::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = (term * A).eval() / static_cast<double>(k);
    E += term;
  }
  for (int i = 0; i < s; ++i) E = (E * E).eval();
  return E;
}

/// Observer gain k such that det(sI - A0) = (s - pole)^4 (all four poles at `pole` < 0).
inline Vec4<double> kfilter_gain_for_pole(double pole) {
  const double p = -pole;  // (s + p)^4 = s^4 + 4p s^3 + 6p^2 s^2 + 4p^3 s + p^4
  Vec4<double> k;
  k << 4.0 * p, 6.0 * p * p, 4.0 * p * p * p, p * p * p * p;
  return k;
}

/// A0 = A - k e1^T for the upper-shift A.
inline Mat4<double> kfilter_a0(const Vec4<double>& k) {
  Mat4<double> A0 = Mat4<double>::Zero();
  A0(0, 1) = 1.0;
  A0(1, 2) = 1.0;
  A0(2, 3) = 1.0;
  for (int i = 0; i < 4; ++i) A0(i, 0) = -k(i);
  return A0;
}

template <typename S>
class KFilterBank {
 public:
  using Bank = Mat<S, 4, kNumFilters>;
  static constexpr int kXi0 = 0;
  static constexpr int kXi = 1;                  ///< column of Xi_1 (Xi_j at kXi + j - 1)
  static constexpr int kV2 = 1 + kNumTheta;      ///< v_2; v_3 = kV2 + 1, v_4 = kV2 + 2
  static constexpr int kStates = 4 * kNumFilters;
  static_assert(kStates == 80, "thesis (3.13)-(3.16): 4 + 64 + 12 filter states");

  /// Trivially copyable: plain arrays, viewed through Eigen::Map (column-major 4x20).
  struct State {
    S F[kStates] = {};
    S y_prev = S(0);
    S u_prev = S(0);
    bool primed = false;
  };
  static Eigen::Map<Bank> bank(State& s) { return Eigen::Map<Bank>(s.F); }
  static Eigen::Map<const Bank> bank(const State& s) { return Eigen::Map<const Bank>(s.F); }

  struct Design {
    Vec4<double> k = kfilter_gain_for_pole(-8.0);
    double dt = 1e-3;
  };

  KFilterBank() { configure(Design{}); }
  explicit KFilterBank(const Design& d) { configure(d); }

  void configure(const Design& d) {
    design_ = d;
    const Mat4<double> A0 = kfilter_a0(d.k);
    // Van Loan: exp([[A0, I, 0], [0, 0, I/h], [0, 0, 0]] h) = [[Phi, G0, G1], ...]
    Mat<double, 12, 12> M = Mat<double, 12, 12>::Zero();
    M.block<4, 4>(0, 0) = A0 * d.dt;
    M.block<4, 4>(0, 4) = Mat4<double>::Identity() * d.dt;
    M.block<4, 4>(4, 8) = Mat4<double>::Identity();
    const Mat<double, 12, 12> E = expm<12>(M);
    phi_d_ = E.block<4, 4>(0, 0);
    g0_d_ = E.block<4, 4>(0, 4);
    g1_d_ = E.block<4, 4>(0, 8);
    phi_ = phi_d_.template cast<S>();
    g0_ = g0_d_.template cast<S>();
    g1_ = g1_d_.template cast<S>();
    a0_ = A0.template cast<S>();
    k_ = d.k.template cast<S>();
  }

  const Design& design() const { return design_; }
  const Mat4<S>& a0() const { return a0_; }
  const Vec4<S>& k() const { return k_; }
  const Mat4<double>& phi_double() const { return phi_d_; }

  /// The filter inputs of (3.13)-(3.16) as a 4x20 matrix: [k y, W(y), e2 u, e3 u, e4 u].
  Bank inputs(S y, S u_beta) const {
    Bank G = Bank::Zero();
    G.col(kXi0) = k_ * y;
    const Vec<S, kNumTheta> w = regressor(y);
    for (int j = 0; j < kNumTheta; ++j) G(regressor_row(j), kXi + j) = w(j);
    for (int i = 0; i < 3; ++i) G(1 + i, kV2 + i) = u_beta;
    return G;
  }

  /// Continuous-time right-hand side (3.13)-(3.16) at the current filter state.
  Bank derivative(const Bank& F, S y, S u_beta) const { return a0_.lazyProduct(F) + inputs(y, u_beta); }

  /// Advance the filters from the previous sample to this one (y_k, u_k).
  void step(State& s, S y, S u_beta) const {
    const Bank Gk = inputs(y, u_beta);
    if (!s.primed) {
      s.primed = true;  // first sample: nothing to integrate over, filters start here
    } else {
      const Bank Gp = inputs(s.y_prev, s.u_prev);
      Eigen::Map<Bank> F = bank(s);
      const Bank Fn = phi_.lazyProduct(F) + g0_.lazyProduct(Gp) + g1_.lazyProduct(Bank(Gk - Gp));
      F = Fn;
    }
    s.y_prev = y;
    s.u_prev = u_beta;
  }

  /// State estimate (3.17) for given parameters theta (16) and B = [0, b2, b3, b4].
  static Vec4<S> estimate(const Bank& F, const Vec<S, kNumTheta>& theta, const Vec4<S>& B) {
    Vec4<S> x = F.col(kXi0);
    for (int j = 0; j < kNumTheta; ++j) x += theta(j) * F.col(kXi + j);
    for (int i = 0; i < 3; ++i) x += B(1 + i) * F.col(kV2 + i);
    return x;
  }

 private:
  Design design_{};
  Mat4<double> phi_d_, g0_d_, g1_d_;
  Mat4<S> phi_, g0_, g1_, a0_;
  Vec4<S> k_;
};

}  // namespace fw::wing
