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

#include <algorithm>
#include <utility>

#include "fw/control/wing/output_feedback_model.hpp"
#include "fw/control/wing/scaled_gain.hpp"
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

  /// Van Loan: exp([[A0, I, 0], [0, 0, I/h], [0, 0, 0]] h) = [[Phi, G0, G1], ...] (double,
  /// init time; shared with ScaledKFilterBank).
  static void discretise(const Design& d, Mat4<double>& phi, Mat4<double>& g0, Mat4<double>& g1) {
    const Mat4<double> A0 = kfilter_a0(d.k);
    Mat<double, 12, 12> M = Mat<double, 12, 12>::Zero();
    M.block<4, 4>(0, 0) = A0 * d.dt;
    M.block<4, 4>(0, 4) = Mat4<double>::Identity() * d.dt;
    M.block<4, 4>(4, 8) = Mat4<double>::Identity();
    M = expm<12>(M);
    phi = M.block<4, 4>(0, 0);
    g0 = M.block<4, 4>(0, 4);
    g1 = M.block<4, 4>(0, 8);
  }

  void configure(const Design& d) {
    design_ = d;
    const Mat4<double> A0 = kfilter_a0(d.k);
    discretise(d, phi_d_, g0_d_, g1_d_);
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
  const Mat4<double>& g0_double() const { return g0_d_; }
  const Mat4<double>& g1_double() const { return g1_d_; }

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

/// The K-filter bank of (3.13)-(3.16) in SCALED coordinates (the implementation the controller
/// uses for every scalar; docs/fixed/wing.md). With p = -pole, D = diag(1, p, p^2, p^3) and a
/// per-column scale c_col (1 for xi0, sigma1_j = |nominal theta_j| for Xi_j, |beta_i| for v_i):
///   Fs(r, col) = c_col F(r, col) / p^r,        Fs' = As Fs + Gs,
///   As = D^-1 A0 D = p (shift - kb e1^T),     kb = k_r / p^(r+1) = (4, 6, 4, 1),
///   Gs(r, col) = c_col In(r, col) / p^r:  xi0: p kb_r y;  Xi_j: sigma1_j y^k / p^row;
///   v_i: |beta_i| u / p^i.
/// Then theta_j Xi_j = thb_j (c_j Xi_j): the estimate xhat = xi0 + sum theta Xi + sum beta v is
/// D (Fs_0 + sum_col thb_col Fs_col) with the normalised parameters thb = theta / sigma, and no
/// raw theta (to 1.7e8), no raw y^k (to 1e-10) is ever formed. The discretisation is the same
/// exact first-order hold as KFilterBank, transformed: Phis = D^-1 Phi D (O(1), near I),
/// G0s = D^-1 G0 D / h, G1s = D^-1 G1 D / h (O(1)), and h is folded into the input constants
/// (H = h Gs), so no coefficient is ~1e-3. Every input column but xi0's has a single non-zero
/// entry, which the step exploits (Phis Fs + sum of rank-one updates).
template <typename S>
class ScaledKFilterBank {
 public:
  using Bank = Mat<S, 4, kNumFilters>;
  static constexpr int kXi0 = 0;
  static constexpr int kXi = 1;
  static constexpr int kV2 = 1 + kNumTheta;
  static constexpr int kStates = 4 * kNumFilters;
  static constexpr int kSparse = kNumFilters - 1;  ///< columns 1..19: one input entry each
  static constexpr int kEShift = 4;
  static constexpr double kEScale = 16.0;  ///< 2^kEShift: scale of E = Phis - I and of the xi0 input
  static_assert(kEScale == static_cast<double>(1 << kEShift), "kEScale is 2^kEShift");
  static constexpr double kDesignY = 0.5;      ///< |y| [rad] the state scaling is sized for
  static constexpr double kDesignBeta = 0.5;   ///< |beta| [rad] (the node's range check)
  static constexpr double kStateBound = 16384.0;  ///< L1 state bound target (half of Q15.16)
  static constexpr int kMaxStateShift = 12;

  /// Trivially copyable: scaled filter states (column-major 4x20) and the previous inputs.
  struct State {
    S F[kStates] = {};
    S h_prev[kSparse] = {};  ///< previous H entry of columns 1..19
    S y_prev = S(0);
    bool primed = false;
  };
  static Eigen::Map<Bank> bank(State& s) { return Eigen::Map<Bank>(s.F); }
  static Eigen::Map<const Bank> bank(const State& s) { return Eigen::Map<const Bank>(s.F); }

  using Design = typename KFilterBank<double>::Design;

  ScaledKFilterBank() {
    double c[kNumFilters];
    for (double& v : c) v = 1.0;
    configure(Design{}, c);
  }

  /// c: the 20 column scales (c[0] = 1 for xi0 is assumed by the controller).
  void configure(const Design& d, const double (&c)[kNumFilters], double U = 20.0) {
    design_ = d;
    u_design_ = U * U * kDesignBeta;
    p_d_ = d.k(0) / 4.0;  // k = (4p, 6p^2, 4p^3, p^4)
    const double p = p_d_, h = d.dt;
    Vec4<double> dd;
    dd << 1.0, p, p * p, p * p * p;
    // Phi, G0, G1 of the unscaled filter (Van Loan), transformed: X_s = D^-1 X D
    Mat4<double> phis, g0s, g1s;
    KFilterBank<double>::discretise(d, phis, g0s, g1s);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const double t = dd(j) / dd(i);
        phis(i, j) *= t;
        g0s(i, j) *= t / h;
        g1s(i, j) *= t / h;
      }
    phis_d_ = phis;
    g0s_d_ = g0s;
    g1s_d_ = g1s;
    // Phis = I + E, E = O(h p) ~ 1e-2: stored as E 2^kEShift in fixed point (keeps kEShift = 4
    // more bits of the coefficients); in float/double, where that rescaling is exact and changes
    // no result, E is stored unscaled and step() skips the unscaling multiply
    const double e_scale = kExactPow2Scaling<S> ? 1.0 : kEScale;  // exact rescaling: not needed
    phie_ = ((phis - Mat4<double>::Identity()) * e_scale).template cast<S>();
    e_unscale_ = S(1.0 / e_scale);
    const Mat4<double> m0 = g0s - g1s;  // coefficient of H_{k-1}; G1s multiplies H_k
    m0_ = m0.template cast<S>();
    m1_ = g1s.template cast<S>();
    for (int col = 1; col < kNumFilters; ++col) {  // per single-entry column: M0, M1 at its input row
      for (int r = 0; r < 4; ++r) {
        mcol_[col - 1][r] = m0_(r, input_row(col));
        mcol_[col - 1][4 + r] = m1_(r, input_row(col));
      }
    }
    // xi0: H(r, 0) = h p kb_r y  ->  the column update is (m0 a) y_prev + (m1 a) y
    Vec4<double> a;
    for (int r = 0; r < 4; ++r) a(r) = h * c[0] * d.k(r) / dd(r);
    a_d_ = a;
    // per-column state scale 2^m_col (docs/fixed/wing.md): the stored state is 2^m_col Fs with
    // m_col the largest shift (<= kMaxStateShift) for which the L1 bound of the column's
    // response to |y| <= kDesignY, |beta| <= kDesignBeta stays below kStateBound. Bound:
    // sum_k |Phis^k (G0s e)| |H|max (the per-step increment H goes in through G0s = M0 + M1),
    // Phis^k summed for 6 s (e^{-48} t^3: negligible). Double, configure time only.
    Mat4<double> L1 = Mat4<double>::Zero();
    {
      Mat4<double> B = g0s;  // Phis^k G0s
      const int n = static_cast<int>(6.0 / h);
      for (int k = 0; k < n; ++k) {
        L1 += B.cwiseAbs();
        B = (phis * B).eval();
      }
    }
    double hmax[kNumFilters];
    Vec4<double> l1_col0 = L1 * a.cwiseAbs() * kDesignY;
    hmax[0] = l1_col0.maxCoeff();
    for (int j = 0; j < kNumTheta; ++j) {
      const int r = regressor_row(j);
      double yk = 1.0;
      for (unsigned i = 0; i < regressor_power(j); ++i) yk *= kDesignY;
      const double hm = h * c[kXi + j] / dd(r) * yk;
      hmax[kXi + j] = L1.col(r).maxCoeff() * hm;
    }
    for (int i = 0; i < 3; ++i) hmax[kV2 + i] = L1.col(1 + i).maxCoeff() * h * c[kV2 + i] / dd(1 + i) * u_design_;
    for (int col = 0; col < kNumFilters; ++col) {
      int m = 0;
      double sc = 1.0;
      while (m < kMaxStateShift && hmax[col] * sc * 2.0 < kStateBound) {
        sc *= 2.0;
        ++m;
      }
      shift_[col] = m;
      fs_scale_d_[col] = sc;
      us_[col] = ScaledGain<S>::make_one_product(1.0 / sc, 16);
      r1g_[col] = ScaledGain<S>::make_one_product(p / sc, 16);
      d1g_[col] = ScaledGain<S>::make_one_product(p * p / sc, 16);
      bound_d_[col] = hmax[col] * sc;
    }
    m0a_ = (m0 * a * (e_scale * fs_scale_d_[0])).template cast<S>();  // E-scaled and state-scaled
    m1a_ = (g1s * a * (e_scale * fs_scale_d_[0])).template cast<S>();
    // single-entry columns: H = 2^m_col s_col * y^k (Xi_j), 2^m_col s_col * u (v_i)
    for (int j = 0; j < kNumTheta; ++j) {
      const int r = regressor_row(j);
      const unsigned k = regressor_power(j);
      s_[j] = PowGain<S>::make(fs_scale_d_[kXi + j] * h * c[kXi + j] / dd(r), k);
      // continuous input of row 1 (for the derivative, unscaled): c y^k (only rows == 1)
      q_[j] = PowGain<S>::make(r == 1 ? c[kXi + j] : 0.0, k);
    }
    for (int i = 0; i < 3; ++i) {
      s_[kNumTheta + i] = PowGain<S>::make(fs_scale_d_[kV2 + i] * h * c[kV2 + i] / dd(1 + i), 1);
      q_[kNumTheta + i] = PowGain<S>::make(i == 0 ? c[kV2] : 0.0, 1);
    }
    for (int j = 0; j < kNumFilters; ++j) c_d_[j] = c[j];
    p_ = S(p);
    kb1_ = S(d.k(1) / (p * p));
    g1_xi0_ = S(c[0] * d.k(1) / dd(1));  // continuous input of xi0, row 1: p kb_1 y
    if constexpr (kIsFixed<S>) exact_ = exact_accumulation_bound() < (std::int64_t{1} << 32);
  }

  /// The stored coefficients of the update of entry (r, col): Fs(r) <- Fs(r) + (e . Fs) / e_scale
  /// + (in_prev H_{k-1} + in_now H_k) / in_scale, with H = (y_prev, y) for xi0 and the column's
  /// single input entry otherwise (monitoring and tests; the fixed-point bound below).
  struct UpdateRow {
    S e[4];
    S in_prev, in_now;
    double e_scale;   ///< kEScale in fixed point, 1 where E is stored unscaled
    double in_scale;  ///< e_scale for xi0 (its input is stored with E), 1 for the other columns
  };
  UpdateRow update_row(int col, int r) const {
    UpdateRow u{};
    for (int k = 0; k < 4; ++k) u.e[k] = phie_(r, k);
    u.e_scale = kExactPow2Scaling<S> ? 1.0 : kEScale;
    if (col == kXi0) {
      u.in_prev = m0a_(r);
      u.in_now = m1a_(r);
      u.in_scale = u.e_scale;
    } else {
      u.in_prev = mcol_[col - 1][r];
      u.in_now = mcol_[col - 1][4 + r];
      u.in_scale = 1.0;
    }
    return u;
  }

  /// Fixed point: the largest sum of |coefficient raw| over the terms of one state update (a
  /// row of E, the row's two input coefficients, the single-entry columns' at 2^kEShift, as
  /// they are accumulated). Below 2^32 every update's int64 sum is proven not to overflow for
  /// any int32 state and input (|sum| < 2^32 (2^31 - 1) + rounding < 2^63), and step()
  /// accumulates exactly (fw::FixedAcc); otherwise it keeps the saturating operators.
  std::int64_t exact_accumulation_bound() const {
    std::int64_t worst = 0;
    if constexpr (kIsFixed<S>) {
      const auto mag = [](S v) { return v.raw() < 0 ? -static_cast<std::int64_t>(v.raw()) : v.raw(); };
      for (int col = 0; col < kNumFilters; ++col)
        for (int r = 0; r < 4; ++r) {
          const UpdateRow u = update_row(col, r);
          const auto to_e_scale = static_cast<std::int64_t>(u.e_scale / u.in_scale);  // 1 or 2^kEShift
          std::int64_t sum = (mag(u.in_prev) + mag(u.in_now)) * to_e_scale;
          for (const S& e : u.e) sum += mag(e);
          worst = std::max(worst, sum);
        }
    }
    return worst;
  }
  /// True when step() accumulates each update exactly (fixed point, bound above proven).
  bool exact_accumulation() const { return exact_; }

  /// Row (0-based) of the single input entry of column col = 1..19.
  static constexpr int input_row(int col) { return col < kV2 ? regressor_row(col - kXi) : 1 + (col - kV2); }

  /// H entries of columns 1..19 (the per-step input increments h Gs) at (y, u).
  void sparse_inputs(S y, S u_beta, S (&hv)[kSparse]) const {
    // s_j y^k through PowGain: no tiny y^k and no huge s_j is formed
    regressor_inputs(y, hv, std::make_integer_sequence<int, kNumTheta>{});
    for (int i = 0; i < 3; ++i) hv[kNumTheta + i] = s_[kNumTheta + i].template apply_k<1>(u_beta);
  }

  /// Advance the filters from the previous sample to this one (y_k, u_k), in place.
  void step(State& s, S y, S u_beta) const { step(s, s, y, u_beta); }

  /// Advance the filters from `from` (the previous sample) to `to` (this one, y_k, u_k); `to`
  /// may be `from`. Every field of `to` is written, so `to` need not hold a copy of `from`.
  /// Per column (each column's update reads only that column):
  ///   Fs <- Fs + E Fs + M0 H_{k-1} + M1 H_k,
  /// E Fs accumulated row by row in the order k = 0..3, the xi0 column's input added to E Fs
  /// before it joins Fs, the single-entry columns' input added after (the association of the
  /// dense formulation Fs + E Fs, then + the rank-one terms, so every double/float result is
  /// unchanged). E and the xi0 input are kept at 2^kEShift in fixed point and unscaled after
  /// the product; where that scaling is exact (float/double) E is stored unscaled instead,
  /// which gives the same bits without the multiply. In fixed point, where
  /// exact_accumulation_bound() proves it, each entry's update is instead summed exactly and
  /// rounded once (advance<true>).
  void step(const State& from, State& to, S y, S u_beta) const {
    S hv[kSparse];
    sparse_inputs(y, u_beta, hv);
    if (!from.primed) {
      if (&to != &from) {
        for (int i = 0; i < kStates; ++i) to.F[i] = from.F[i];  // first sample: filters start here
      }
    } else if constexpr (kIsFixed<S>) {
      if (exact_) {
        advance<true>(from, to, y, hv);
      } else {
        advance<false>(from, to, y, hv);
      }
    } else {
      advance<false>(from, to, y, hv);
    }
    for (int j = 0; j < kSparse; ++j) to.h_prev[j] = hv[j];
    to.y_prev = y;
    to.primed = true;
  }

  /// p * Fs_dot(1, col) = c_col F_dot(1, col) (continuous-time derivative of row 1, physical
  /// row-1 units times c_col) for every column at the current state.
  template <typename D>
  Vec<S, kNumFilters> row1_rate(const Eigen::MatrixBase<D>& F, S y, S u_beta) const {
    Vec<S, kNumFilters> d;
    // p Fs'(1) = p^2 (Fs(2) - kb1 Fs(0)) + p Gs(1)
    for (int col = 0; col < kNumFilters; ++col) d(col) = d1g_[col].apply(F(2, col) - kb1_ * F(0, col));
    d(kXi0) += g1_xi0_ * y * p_;
    row1_inputs(y, d, std::make_integer_sequence<int, kNumTheta>{});
    d(kV2) += q_[kNumTheta].template apply_k<1>(u_beta);
    return d;
  }

  /// Fs(r, col) from the stored (2^m_col-scaled) state.
  template <typename D>
  S value(const Eigen::MatrixBase<D>& F, int r, int col) const {
    return us_[col].apply(F(r, col));
  }
  /// r1(col) = p Fs(1, col) = c_col F(1, col) from the stored state.
  template <typename D>
  S r1(const Eigen::MatrixBase<D>& F, int col) const {
    return r1g_[col].apply(F(1, col));
  }

  /// Physical (unscaled) bank F(r, col) = p^r Fs(r, col) / c_col, in double (monitoring).
  Mat<double, 4, kNumFilters> physical(const Bank& Fs) const {
    Mat<double, 4, kNumFilters> F = Fs.template cast<double>();
    for (int col = 0; col < kNumFilters; ++col) {
      double t = 1.0 / (c_d_[col] * fs_scale_d_[col]);
      for (int r = 0; r < 4; ++r) {
        F(r, col) *= t;
        t *= p_d_;
      }
    }
    return F;
  }

  const Design& design() const { return design_; }
  double pole_scale() const { return p_d_; }
  double column_scale(int col) const { return c_d_[col]; }
  const Mat4<double>& phis_double() const { return phis_d_; }
  int state_shift(int col) const { return shift_[col]; }
  double state_bound(int col) const { return bound_d_[col]; }  ///< L1 bound of the stored state
  const Mat4<double>& g0s_double() const { return g0s_d_; }
  const Mat4<double>& g1s_double() const { return g1s_d_; }

 private:
  template <int... J>
  void row1_inputs(S y, Vec<S, kNumFilters>& d, std::integer_sequence<int, J...>) const {
    ((regressor_row(J) == 1 ? void(d(kXi + J) += q_[J].template apply_k<regressor_power(J)>(y)) : void()), ...);
  }
  template <int... J>
  void regressor_inputs(S y, S (&hv)[kSparse], std::integer_sequence<int, J...>) const {
    ((hv[J] = s_[J].template apply_k<regressor_power(J)>(y)), ...);
  }
  /// One step of every state entry (the association described at step()). kExact (fixed point
  /// only): each entry's f + E f 2^-kEShift + (its inputs) is accumulated exactly in int64 and
  /// rounded once (fw::FixedAcc; overflow excluded by exact_accumulation_bound()), and only the
  /// new value saturates. Otherwise each product and sum is the scalar's own operation.
  template <bool kExact>
  void advance(const State& from, State& to, S y, const S (&hv)[kSparse]) const {
    const S* f = from.F;
    S* t = to.F;
    // E in locals: the stores into `to` cannot alias them, so they are loaded once per step
    S e[4][4];
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) e[r][k] = phie_(r, k);
    {  // xi0: dense input (m0a y_prev + m1a y), stored with E at 2^kEShift in fixed point
      const S fv[4] = {f[0], f[1], f[2], f[3]};
      const S yp = from.y_prev;
      for (int r = 0; r < 4; ++r) {
        if constexpr (kExact) {
          FixedAcc<S::kFrac> acc;
          acc.mac(m0a_(r), yp);
          acc.mac(m1a_(r), y);
          for (int k = 0; k < 4; ++k) acc.mac(e[r][k], fv[k]);
          t[r] = acc.template add_to<kEShift>(fv[r]);
        } else {
          const S in = S(m0a_(r) * yp + m1a_(r) * y);
          t[r] = S(fv[r] + unscale(S(edot(e[r], fv[0], fv[1], fv[2], fv[3]) + in)));
        }
      }
    }
    const S* mc = mcol_[0];
    for (int col = 1; col < kNumFilters; ++col, mc += 8) {
      const S hp = from.h_prev[col - 1], hk = hv[col - 1];
      const S* fc = f + 4 * col;
      S* tc = t + 4 * col;
      const S fv[4] = {fc[0], fc[1], fc[2], fc[3]};
      for (int r = 0; r < 4; ++r) {
        // m0_(r, row) H_{k-1} + m1_(r, row) H_k, at unit scale
        if constexpr (kExact) {
          FixedAcc<S::kFrac> acc;
          acc.mac(mc[r], hp);
          acc.mac(mc[4 + r], hk);
          acc.template scale_up<kEShift>();  // to E's 2^kEShift
          for (int k = 0; k < 4; ++k) acc.mac(e[r][k], fv[k]);
          tc[r] = acc.template add_to<kEShift>(fv[r]);
        } else {
          const S in = S(mc[r] * hp + mc[4 + r] * hk);
          tc[r] = S(S(fv[r] + unscale(edot(e[r], fv[0], fv[1], fv[2], fv[3]))) + in);
        }
      }
    }
  }

  /// Row r of E Fs for one column (E stored times kEScale in fixed point).
  static S edot(const S (&er)[4], S f0, S f1, S f2, S f3) {
    return S(S(S(er[0] * f0 + er[1] * f1) + er[2] * f2) + er[3] * f3);
  }
  /// E Fs from its stored scale: 1 / kEScale in fixed point, nothing where E is stored unscaled.
  S unscale(S x) const {
    if constexpr (kExactPow2Scaling<S>) {
      return x;
    } else {
      return S(x * e_unscale_);
    }
  }

  Design design_{};
  double p_d_ = 8.0;
  double c_d_[kNumFilters] = {};
  Vec4<double> a_d_;
  Mat4<double> phis_d_, g0s_d_, g1s_d_;
  Mat4<S> phie_, m0_, m1_;
  S mcol_[kSparse][8] = {};  ///< column col: M0(:, input_row(col)), M1(:, input_row(col))
  S e_unscale_ = S(1);
  Vec4<S> m0a_, m1a_;
  PowGain<S> s_[kSparse];
  PowGain<S> q_[kSparse];
  S p_ = S(8), kb1_ = S(6), g1_xi0_ = S(0);
  double u_design_ = 0.5 * 400.0;
  int shift_[kNumFilters] = {};
  bool exact_ = false;  ///< fixed point: updates accumulated exactly (exact_accumulation_bound)
  double fs_scale_d_[kNumFilters] = {};
  double bound_d_[kNumFilters] = {};
  ScaledGain<S> us_[kNumFilters], r1g_[kNumFilters], d1g_[kNumFilters];
};

}  // namespace fw::wing
