// SPDX-License-Identifier: GPL-3.0-or-later
// The residuals of the full-FRF fit (docs/MATH.md §8), shared by the Ceres solve (fit.cpp) and the
// NLopt search (global_search.cpp). Private to libmatch: Ceres stays out of public headers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "frf/hold.hpp"
#include "log_error.hpp"
#include "match/params.hpp"

namespace match::detail {

/// How a sampled FRF was measured: the hold of the torque, the sample period, and the sensor
/// (0: the acceleration the runner logs, with its direct term; 1: a speed, 2: a position,
/// converted by (jω)^r, and for a zoh log advanced by T/2, docs/MATH.md §6.5).
struct SampledForm {
  double period_s = 0.0;
  frf::Hold hold = frf::Hold::zoh;
  int sensor_order = 0;
};

/// The lines of the band with a non-zero weight: ω [rad/s], ln|Ĝ|, |Ĝ|², arg Ĝ, e^{−j arg Ĝ}
/// (as cos, sin), √w_k, and how the sampled-data model is formed (form.period_s > 0).
struct FitLines {
  std::vector<double> omega, log_mag, mag2, phase, sqrt_w;
  std::vector<double> unwind_re, unwind_im;
  SampledForm form;  ///< period_s 0: the continuous model
  std::size_t size() const { return omega.size(); }
};

/// The polynomials N(s), D(s) of G = N/D (docs/MATH.md §2, §3), coefficients of s⁰ first, from the
/// parameters θ in docs/FORMATS.md §4's order.
template <ModelType M>
struct Model;

template <>
struct Model<ModelType::two_mass> {
  static constexpr int kParams = 4;  // J_m, J_g, k_g, d_g
  static constexpr int kDegree = 2;
  static constexpr std::array<const char*, kParams> kNames{"J_m", "J_g", "k_g", "d_g"};
  static constexpr std::array<int, 1> kDampings{3};
  template <class T>
  // NOLINTBEGIN(bugprone-easily-swappable-parameters): θ in, then N and D out (docs/MATH.md §2–§3)
  static void polynomials(const T* p, T* n, T* d) {
    // NOLINTEND(bugprone-easily-swappable-parameters)
    const T& J_m = p[0];
    const T& J_g = p[1];
    const T& k_g = p[2];
    const T& d_g = p[3];
    const T J_tot = J_m + J_g;
    n[0] = k_g;
    n[1] = d_g;
    n[2] = J_g;
    d[0] = J_tot * k_g;
    d[1] = J_tot * d_g;
    d[2] = J_m * J_g;
  }
};

template <>
struct Model<ModelType::three_mass> {
  static constexpr int kParams = 7;  // J_m, J_g, J_l, k_g, k_l, d_g, d_l
  static constexpr int kDegree = 4;
  static constexpr std::array<const char*, kParams> kNames{"J_m", "J_g", "J_l", "k_g",
                                                           "k_l", "d_g", "d_l"};
  static constexpr std::array<int, 2> kDampings{5, 6};
  template <class T>
  // NOLINTBEGIN(bugprone-easily-swappable-parameters): θ in, then N and D out (docs/MATH.md §2–§3)
  static void polynomials(const T* p, T* n, T* d) {
    // NOLINTEND(bugprone-easily-swappable-parameters)
    const T& J_m = p[0];
    const T& J_g = p[1];
    const T& J_l = p[2];
    const T& k_g = p[3];
    const T& k_l = p[4];
    const T& d_g = p[5];
    const T& d_l = p[6];
    const T J_tot = J_m + J_g + J_l;
    n[4] = J_g * J_l;
    n[3] = J_g * d_l + J_l * d_g + J_l * d_l;
    n[2] = J_g * k_l + J_l * k_g + J_l * k_l + d_g * d_l;
    n[1] = d_g * k_l + d_l * k_g;
    n[0] = k_g * k_l;
    d[4] = J_m * n[4];
    d[3] = J_g * J_l * d_g + J_m * n[3];
    d[2] = J_g * J_l * k_g + J_m * (J_g * k_l + J_l * k_g + J_l * k_l) + J_tot * d_g * d_l;
    d[1] = J_tot * n[1];
    d[0] = J_tot * n[0];
  }
};

/// The layout of the variables x: log θ (docs/FORMATS.md §4's order), then, with extras, the dead
/// time T_d [s] and the motor friction d_m [N·m·s/rad] (both ≥ 0, not logged: 0 is allowed).
template <ModelType M, bool kExtras>
struct Layout {
  static constexpr int kParams = Model<M>::kParams;
  static constexpr int kSize = kParams + (kExtras ? 2 : 0);
  static constexpr int kDelay = kParams;
  static constexpr int kFriction = kParams + 1;
};

/// The fit's weighted residuals r_k = √w_k (log G_θ(jω_k) − log Ĝ_k) (docs/MATH.md §8) for the
/// continuous model, G_θ = N/D (docs/MATH.md §2, §3), times e^{−jωT_d} and with motor friction
/// G = sN/(sD + d_m N) (fit.hpp) when kExtras: real parts of the K lines in r[0, K), imaginary
/// parts (the phase error, wrapped into (−π, π]) in r[K, 2K), with their analytic Jacobian.
///
/// Ceres sees these 2K residuals through their square-root information form (docs/MATH.md
/// §8.1): at x, with JᵀJ = Q Λ Qᵀ, the cost function returns r̃ = [Λ^{−1/2} Qᵀ Jᵀr; ρ] and
/// J̃ = [Λ^{1/2} Qᵀ; 0] (kSize + 1 rows), ρ² = ‖r‖² − ‖Λ^{−1/2} Qᵀ Jᵀr‖², so that
/// ‖r̃ + J̃Δ‖ = ‖r + JΔ‖ for every step Δ: Ceres' Levenberg–Marquardt takes exactly the steps
/// and reports exactly the costs of the full problem, without a 2K × kSize Jacobian. JᵀJ = K G Kᵀ
/// and Jᵀr = K t come from moments of per-line factors X_f over a table of ω_k^p (docs/MATH.md
/// §8.1), the coefficient derivatives K from Model::polynomials on Jets. The log errors are by
/// series near a fit (docs/MATH.md §8.2, log_error.hpp).
///
/// An evaluation at a new x sweeps the lines once, one LineValues per line: the residuals, kept
/// with the line factors for that x. The reduced Jacobian (the products, JᵀJ's eigen-decomposition)
/// is formed only when a Jacobian is asked for: Ceres evaluates only the cost at a trial point, for
/// which any residual vector of norm ‖r‖ does ([0, …, 0, ‖r‖]), and the Jacobian at the same point
/// once the step is accepted. Two points are kept, the last one a Jacobian was asked for (the
/// accepted point) and the latest other: the fit's final figures at the solution, after a last
/// trial step Ceres rejected, need no new sweep. Not thread-safe: one fit owns the object.
template <ModelType M, bool kExtras>
class ContinuousCost final : public ceres::CostFunction {
 public:
  using L = Layout<M, kExtras>;
  static constexpr int kRows = L::kSize + 1;

  explicit ContinuousCost(const FitLines* lines)
      : lines_(lines),
        powers_(static_cast<Eigen::Index>(lines->size()), kPowers),
        slots_{Slot(lines->size()), Slot(lines->size())} {
    set_num_residuals(kRows);
    mutable_parameter_block_sizes()->push_back(L::kSize);
    for (Eigen::Index i = 0; i < powers_.rows(); ++i) {
      powers_(i, 0) = 1.0;
      for (Eigen::Index j = 1; j < kPowers; ++j) {
        powers_(i, j) = powers_(i, j - 1) * lines->omega[static_cast<std::size_t>(i)];
      }
    }
  }

  /// The 2K weighted line residuals at x into r (2K values); false when not finite.
  bool line_residuals(const double* x, double* r) const {
    for (const Slot& slot : slots_) {
      if (slot.holds(x)) {
        std::copy(slot.line_r.begin(), slot.line_r.end(), r);
        return true;
      }
    }
    double rr = 0.0;
    return sweep(x, r, nullptr, rr);
  }

  /// The Jacobian of line_residuals at x into jac (2K × kSize, the real rows then the
  /// imaginary ones), analytically: J_k = Σ_a K_{·a} X_f(k) (jω_k)^j over the basis a = (f, j)
  /// of the line factors (docs/MATH.md §8.1, §8.4), one sweep and one product. False when not
  /// finite.
  bool line_jacobian(const double* x, Eigen::MatrixXd& jac) const {
    const Coefficients c = coefficients(x);
    const auto k = static_cast<Eigen::Index>(lines_->size());
    Eigen::Matrix<double, Eigen::Dynamic, kBasis> b_re(k, kBasis), b_im(k, kBasis);
    for (Eigen::Index i = 0; i < k; ++i) {
      const auto line = static_cast<std::size_t>(i);
      const double w = lines_->omega[line];
      const auto X = line_factors(c, model_at(c, line), w, lines_->sqrt_w[line]);
      for (int f = 0; f < kFamilies; ++f) {
        std::complex<double> v = X[static_cast<std::size_t>(f)];  // X_f (jω)^0
        for (int j = 0; j <= m; ++j) {
          b_re(i, f * (m + 1) + j) = v.real();
          b_im(i, f * (m + 1) + j) = v.imag();
          v *= std::complex<double>(0.0, w);
        }
      }
    }
    const Derivatives K = derivatives(x);
    jac.resize(2 * k, L::kSize);
    jac.topRows(k).noalias() = b_re * K.transpose();
    jac.bottomRows(k).noalias() = b_im * K.transpose();
    return jac.allFinite();
  }

  bool Evaluate(double const* const* parameters, double* r, double** jacobians) const override {
    const double* x = parameters[0];
    std::size_t s = 0;
    while (s < slots_.size() && !slots_[s].holds(x)) ++s;
    if (s == slots_.size()) {
      s = 1 - reduced_slot_;  // keep the point last reduced: the accepted one
      Slot& slot = slots_[s];
      slot.swept = false;
      slot.reduced = false;
      if (!sweep(x, slot.line_r.data(), &slot.factors, slot.rr)) return false;
      std::copy(x, x + L::kSize, slot.x.begin());
      slot.swept = true;
    }
    Slot& slot = slots_[s];
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      std::fill(r, r + L::kSize, 0.0);
      r[L::kSize] = std::sqrt(slot.rr);
      return true;
    }
    if (!slot.reduced) {
      if (!reduce(x, slot)) return false;
      slot.reduced = true;
    }
    reduced_slot_ = s;
    std::copy(slot.r.begin(), slot.r.end(), r);
    std::copy(slot.jac.begin(), slot.jac.end(), jacobians[0]);
    return true;
  }

 private:
  static constexpr int m = Model<M>::kDegree;
  static constexpr int np = L::kParams;
  static constexpr int kFamilies = kExtras ? 4 : 2;  // U, −V, then −1 (delay), −N/Q (friction)
  static constexpr int kBasis = kFamilies * (m + 1);
  static constexpr int kPairs = kFamilies * (kFamilies + 1) / 2;
  static constexpr int kPowers = 2 * m + 1;  // ω⁰ … ω^{2m}

  static constexpr int pair_index(int f, int g) {
    return f * kFamilies - f * (f - 1) / 2 + (g - f);
  }

  /// The columns of factors_: per pair f ≤ g of families (pair_index order) Re(X_f X̄_g) and, for
  /// f < g, Im(X_f X̄_g) (X_f X̄_f is real); then Re and Im of X_f r̄ per family.
  static constexpr std::array<int, kPairs + 1> kPairColumn = [] {
    std::array<int, kPairs + 1> first{};
    for (int f = 0; f < kFamilies; ++f) {
      for (int g = f; g < kFamilies; ++g) {
        const auto p = static_cast<std::size_t>(pair_index(f, g));
        first[p + 1] = first[p] + (f < g ? 2 : 1);
      }
    }
    return first;
  }();
  static constexpr int kXrColumn = kPairColumn[kPairs];
  static constexpr int kColumns = kXrColumn + 2 * kFamilies;

  using Factors = Eigen::Matrix<double, Eigen::Dynamic, kColumns>;

  /// One evaluated point: the residuals and line factors of a sweep, and the reduced Jacobian
  /// once asked for.
  struct Slot {
    explicit Slot(std::size_t lines)
        : line_r(2 * lines), factors(static_cast<Eigen::Index>(lines), kColumns) {}
    bool holds(const double* at) const { return swept && std::equal(at, at + L::kSize, x.begin()); }

    std::array<double, L::kSize> x{};
    std::vector<double> line_r;  // the line residuals at x
    Factors factors;             // per line, see kPairColumn
    double rr = 0.0;             // Σ r² at x
    bool swept = false;          // x, line_r, factors and rr are set
    bool reduced = false;        // r and jac too
    std::array<double, kRows> r{};
    std::array<double, kRows * L::kSize> jac{};  // row-major
  };

  /// The model's coefficients at x: N and D, and the extras (0 without them).
  struct Coefficients {
    std::array<double, m + 1> n{};
    std::array<double, m + 1> d{};
    double d_m = 0.0;    // motor friction [N·m·s/rad]
    double delay = 0.0;  // T_d [s]
  };

  /// One line at one x (docs/MATH.md §8.1): G_θ = num/den, num = N and den = D, or with the
  /// extras num = sN and den = Q = sD + d_m N; and the line's log error (docs/MATH.md §8.2).
  struct LineValues {
    std::complex<double> n;    // N(jω)
    std::complex<double> den;  // den(jω)
    double den2 = 0.0;         // |den|²
    double log_error = 0.0;    // ln|G_θ| − ln|Ĝ|
    double phase_error = 0.0;  // arg G_θ − arg Ĝ, wrapped into (−π, π]
  };

  /// Re(i^d z).
  static double re_i_pow(int d, std::complex<double> z) {
    switch (((d % 4) + 4) % 4) {
      case 0:
        return z.real();
      case 1:
        return -z.imag();
      case 2:
        return -z.real();
      default:
        return z.imag();
    }
  }

  /// N, D and the extras at x.
  static Coefficients coefficients(const double* x) {
    std::array<double, np> p{};
    for (int i = 0; i < np; ++i) p[static_cast<std::size_t>(i)] = std::exp(x[i]);
    Coefficients c;
    Model<M>::polynomials(p.data(), c.n.data(), c.d.data());
    if constexpr (kExtras) {
      c.d_m = x[L::kFriction];
      c.delay = x[L::kDelay];
    }
    return c;
  }

  /// Σ_j c_j (jω)^j, u = −ω²: even and odd parts by Horner's rule in u.
  static std::complex<double> at_j_omega(const std::array<double, m + 1>& c, double omega,
                                         double u) {
    static_assert(m == 2 || m == 4);
    if constexpr (m == 2) {
      return {c[0] + u * c[2], omega * c[1]};
    } else {
      return {c[0] + u * (c[2] + u * c[4]), omega * (c[1] + u * c[3])};
    }
  }

  /// The model at line i: N, den and |den|² (the log errors left 0).
  LineValues model_at(const Coefficients& c, std::size_t i) const {
    const double w = lines_->omega[i];
    const double u = -w * w;
    LineValues v;
    v.n = at_j_omega(c.n, w, u);
    v.den = at_j_omega(c.d, w, u);
    if constexpr (kExtras) {
      v.den = {-w * v.den.imag() + c.d_m * v.n.real(), w * v.den.real() + c.d_m * v.n.imag()};
    }
    v.den2 = std::norm(v.den);
    return v;
  }

  /// The model and its log error at line i.
  LineValues at_line(const Coefficients& c, std::size_t i) const {
    const double w = lines_->omega[i];
    LineValues v = model_at(c, i);
    std::complex<double> num = v.n;
    if constexpr (kExtras) num = {-w * v.n.imag(), w * v.n.real()};  // sN
    v.log_error = log_magnitude_error(std::norm(num), v.den2, lines_->mag2[i], lines_->log_mag[i]);
    const std::complex<double> unwind(lines_->unwind_re[i], lines_->unwind_im[i]);
    const std::complex<double> q = num * std::conj(v.den) * unwind;  // |G_θ/Ĝ| e^{j phase error}
    v.phase_error = phase_of(q.imag(), q.real());
    if constexpr (kExtras) {
      v.phase_error -= w * c.delay;
      v.phase_error += wrap_shift(v.phase_error);
    }
    return v;
  }

  /// The line factors X_f times √w (docs/MATH.md §8.1) of line values v at ω.
  // NOLINTBEGIN(bugprone-easily-swappable-parameters): ω, then √w: the line and its weight
  // (docs/MATH.md §8.1)
  static std::array<std::complex<double>, kFamilies> line_factors(const Coefficients& c,
                                                                  const LineValues& v, double omega,
                                                                  double sw) {
    // NOLINTEND(bugprone-easily-swappable-parameters)
    const double sw_nb = sw * (1.0 / v.den2);
    const double sw_nn = sw * (1.0 / std::norm(v.n));
    const std::complex<double> inv_den(sw_nb * v.den.real(), -sw_nb * v.den.imag());
    std::array<std::complex<double>, kFamilies> X;
    X[0] = std::complex<double>(sw_nn * v.n.real(), -sw_nn * v.n.imag());  // √w/N
    X[1] = -inv_den;                                                       // −√w/D
    if constexpr (kExtras) {
      X[0] -= c.d_m * inv_den;                             // √w (1/N − d_m/Q)
      X[1] = -std::complex<double>(0.0, omega) * inv_den;  // −√w s/Q
      X[2] = -sw;                                          // −√w (times s)
      X[3] = -v.n * inv_den;                               // −√w N/Q
    }
    return X;
  }

  /// Row `row` of the factors (see kPairColumn) from a line's X_f and conj(r_k).
  static void store_factors(Eigen::Index row, const std::array<std::complex<double>, kFamilies>& X,
                            std::complex<double> r_bar, Factors& factors) {
    for (int f = 0; f < kFamilies; ++f) {
      const std::complex<double> xf = X[static_cast<std::size_t>(f)];
      const std::complex<double> xr = xf * r_bar;
      factors(row, kXrColumn + 2 * f) = xr.real();
      factors(row, kXrColumn + 2 * f + 1) = xr.imag();
      factors(row, kPairColumn[static_cast<std::size_t>(pair_index(f, f))]) = std::norm(xf);
      for (int g = f + 1; g < kFamilies; ++g) {
        const std::complex<double> xx = xf * std::conj(X[static_cast<std::size_t>(g)]);
        const int col = kPairColumn[static_cast<std::size_t>(pair_index(f, g))];
        factors(row, col) = xx.real();
        factors(row, col + 1) = xx.imag();
      }
    }
  }

  /// One sweep over the lines: the residuals into r, their Σ r² into rr and, unless null, the
  /// line factors into `factors`. False when a residual is not finite.
  bool sweep(const double* x, double* r, Factors* factors, double& rr) const {
    const Coefficients c = coefficients(x);
    const std::size_t k = lines_->size();
    for (std::size_t i = 0; i < k; ++i) {
      const LineValues v = at_line(c, i);
      const double sw = lines_->sqrt_w[i];
      r[i] = sw * v.log_error;
      r[i + k] = sw * v.phase_error;
      if (factors != nullptr) {
        store_factors(static_cast<Eigen::Index>(i), line_factors(c, v, lines_->omega[i], sw),
                      {r[i], -r[i + k]}, *factors);
      }
    }
    rr = Eigen::Map<const Eigen::VectorXd>(r, static_cast<Eigen::Index>(2 * k)).squaredNorm();
    return std::isfinite(rr);
  }

  using Derivatives = Eigen::Matrix<double, L::kSize, kBasis>;

  /// K: the derivatives in x of the basis coefficients (family f, power j at column f(m + 1) + j):
  /// the coefficients of N and D in log θ (θ_i on the i-th dual part), and the extras'.
  static Derivatives derivatives(const double* x) {
    using Jet = ceres::Jet<double, np>;
    std::array<Jet, np> p;
    for (int i = 0; i < np; ++i) {
      const double theta = std::exp(x[i]);
      p[static_cast<std::size_t>(i)] = Jet(theta);
      p[static_cast<std::size_t>(i)].v[i] = theta;
    }
    std::array<Jet, m + 1> nj;
    std::array<Jet, m + 1> dj;
    Model<M>::polynomials(p.data(), nj.data(), dj.data());
    Derivatives K = Derivatives::Zero();
    for (int j = 0; j <= m; ++j) {
      K.template block<np, 1>(0, j) = nj[static_cast<std::size_t>(j)].v;
      K.template block<np, 1>(0, j + m + 1) = dj[static_cast<std::size_t>(j)].v;
    }
    if constexpr (kExtras) {
      K(L::kDelay, 2 * (m + 1) + 1) = 1.0;  // −s: family −1 at power 1
      K(L::kFriction, 3 * (m + 1)) = 1.0;   // −N/Q at power 0
    }
    return K;
  }

  /// slot.r and slot.jac (the square-root information form) at the slot's x from its factors
  /// and rr; false when JᵀJ is not finite.
  bool reduce(const double* x, Slot& slot) const {
    const Derivatives K = derivatives(x);
    // The line sums Σ_k ω_k^p (column of factors_) in one product: p ≤ 2m for the pairs, p ≤ m
    // used for X_f r̄.
    const Eigen::Matrix<double, kPowers, kColumns> sums = powers_.transpose() * slot.factors;
    const auto xx = sums.template leftCols<kXrColumn>();
    const auto xr = sums.template rightCols<2 * kFamilies>();
    Eigen::Matrix<double, kBasis, kBasis> G;
    Eigen::Matrix<double, kBasis, 1> t;
    for (int a = 0; a < kBasis; ++a) {
      const int f = a / (m + 1);
      const int j = a % (m + 1);
      t(a) = re_i_pow(j, {xr(j, 2 * f), xr(j, 2 * f + 1)});
      for (int b = a; b < kBasis; ++b) {
        const int g = b / (m + 1);
        const int l = b % (m + 1);
        // G[a, b] = Re(i^{j−l} S_fg[j + l]) with S_fg = Σ ω^k X_f X̄_g (f ≤ g).
        const int c = kPairColumn[static_cast<std::size_t>(pair_index(f, g))];
        const std::complex<double> sum(xx(j + l, c), f < g ? xx(j + l, c + 1) : 0.0);
        G(a, b) = re_i_pow(j - l, sum);
        G(b, a) = G(a, b);
      }
    }
    using Square = Eigen::Matrix<double, L::kSize, L::kSize>;
    const Square h = K * G * K.transpose();
    const Eigen::Matrix<double, L::kSize, 1> g = K * t;
    if (!h.allFinite() || !g.allFinite()) return false;
    const Eigen::SelfAdjointEigenSolver<Square> eigen(h);
    if (eigen.info() != Eigen::Success) return false;
    const auto& lambda = eigen.eigenvalues();  // ascending
    const double floor = std::numeric_limits<double>::epsilon() * lambda(L::kSize - 1);
    Eigen::Matrix<double, kRows, L::kSize, Eigen::RowMajor> jt =
        Eigen::Matrix<double, kRows, L::kSize, Eigen::RowMajor>::Zero();
    double qq = 0.0;
    for (int e = 0; e < L::kSize; ++e) {
      const auto u = static_cast<std::size_t>(e);
      slot.r[u] = 0.0;
      if (!(lambda(e) > floor)) continue;  // a direction J does not see
      const double root = std::sqrt(lambda(e));
      jt.row(e) = root * eigen.eigenvectors().col(e).transpose();
      slot.r[u] = eigen.eigenvectors().col(e).dot(g) / root;
      qq += slot.r[u] * slot.r[u];
    }
    slot.r[L::kSize] = std::sqrt(std::max(0.0, slot.rr - qq));
    std::copy(jt.data(), jt.data() + slot.jac.size(), slot.jac.begin());
    return true;
  }

  const FitLines* lines_;
  Eigen::Matrix<double, Eigen::Dynamic, kPowers> powers_;  // ω_k^p, p = 0 … 2m
  mutable std::array<Slot, 2> slots_;
  mutable std::size_t reduced_slot_ = 1;  // the slot a Jacobian was last asked for at
};

/// Roots of Σ c_j s^j (coefficients of s⁰ first, c_0 ≠ 0, top coefficient ≠ 0): eigenvalues of
/// the companion matrix in s/ρ, ρ = |c_0/c_m|^{1/m}, then two Newton steps on the polynomial.
std::vector<std::complex<double>> polynomial_roots(std::span<const double> c);

/// The sampled-data FRF at z_k = e^{jω_k T} of G = sN/(sD + d_m N) (d_m = 0: G = N/D) as `form`
/// measured it (docs/MATH.md §6, §6.5), by partial fractions of G/s^q, q = r + 1 (zoh) or r + 2
/// (foh), r the sensor order: (1 − z⁻¹) Z{G/s^q} for zoh, (1 − z⁻¹)²/(T z⁻¹) Z{G/s^q} for foh
/// (the triangle hold), times (jω)^r and, for zoh with r > 0, e^{jωT/2}; with
/// Z{1/(s − p)} = 1/(1 − e^{pT} z⁻¹) and Z{1/s^j} of pole_at_zero. r = 0 is the acceleration's
/// G_zoh = (1 − z⁻¹) Z{G/s} and G_foh = (1 − z⁻¹)²/(T z⁻¹) Z{G/s²}. Writes `out` (one value per
/// line); returns false when a value is not finite (repeated poles).
// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, then d_m
bool sampled_frf(std::span<const double> n, std::span<const double> d, double d_m,
                 const SampledForm& form, std::span<const double> omega,
                 std::span<std::complex<double>> out);
// NOLINTEND(bugprone-easily-swappable-parameters)

/// The derivatives of the coefficients of N and D (rows: s⁰ first) and of d_m by each of P
/// variables (columns).
struct CoefficientDerivatives {
  Eigen::MatrixXd n, d;
  Eigen::RowVectorXd d_m;
};

/// sampled_frf, and the derivatives of ln G at each line by the variables `dc` is taken by
/// (d_log: K × P), from the derivatives of the partial fractions: of each pole, by implicit
/// differentiation of P(p_i) = 0, of its residue, and of the terms at s = 0 by their Taylor
/// recurrence (docs/MATH.md §8). At d_m ≤ 0 the fractions are N/D's and dc.d_m is not used (the
/// caller forms d_m's column); returns false when a value or a derivative is not finite.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, then d_m
bool sampled_frf_log_derivatives(std::span<const double> n, std::span<const double> d, double d_m,
                                 const CoefficientDerivatives& dc, const SampledForm& form,
                                 std::span<const double> omega, std::span<std::complex<double>> out,
                                 Eigen::MatrixXcd& d_log);
// NOLINTEND(bugprone-easily-swappable-parameters)

/// The residuals of ContinuousCost for the sampled-data model (sampled_frf with the lines' hold),
/// times e^{−jωT_d} with the delay extra.
template <ModelType M, bool kExtras>
struct SampledResiduals {
  using L = Layout<M, kExtras>;
  const FitLines* lines;

  bool operator()(const double* x, double* r) const {
    constexpr int m = Model<M>::kDegree;
    std::array<double, L::kParams> p;
    for (int i = 0; i < L::kParams; ++i) p[i] = std::exp(x[i]);
    std::array<double, m + 1> n;
    std::array<double, m + 1> d;
    Model<M>::polynomials(p.data(), n.data(), d.data());
    const double d_m = kExtras ? x[L::kFriction] : 0.0;
    const double delay = kExtras ? x[L::kDelay] : 0.0;
    const std::size_t k = lines->size();
    std::vector<std::complex<double>> g(k);
    if (!sampled_frf(n, d, d_m, lines->form, lines->omega, g)) return false;
    for (std::size_t i = 0; i < k; ++i) line_residual(*lines, i, g[i], delay, r);
    return true;
  }

  /// Line i's two residuals from the model's sampled FRF g there, delayed by T_d = `delay`.
  static void line_residual(const FitLines& lines, std::size_t i, std::complex<double> g,
                            double delay, double* r) {
    const std::complex<double> e = std::log(g);
    const double im = e.imag() - lines.omega[i] * delay - lines.phase[i];
    r[i] = lines.sqrt_w[i] * (e.real() - lines.log_mag[i]);
    r[i + lines.size()] = lines.sqrt_w[i] * (im + wrap_shift(im));
  }
};

/// The sampled-data model's cost for Ceres, with the analytic Jacobian of its 2K residuals
/// (SampledResiduals): the coefficients' derivatives from Model::polynomials on Jets, then
/// sampled_frf_log_derivatives. At d_m = 0 (its bound) the friction's column is the Richardson
/// extrapolation of forward differences at h = 0.01 J_tot ω_lo and h/2: the fractions of sN/Q
/// need d_m > 0, and their pole near −d_m/J_tot cancels the others' terms below that step.
template <ModelType M, bool kExtras>
class SampledCost final : public ceres::CostFunction {
 public:
  using L = Layout<M, kExtras>;

  explicit SampledCost(const FitLines* lines) : lines_(lines) {
    set_num_residuals(2 * static_cast<int>(lines->size()));
    mutable_parameter_block_sizes()->push_back(L::kSize);
  }

  bool line_residuals(const double* x, double* r) const {
    return SampledResiduals<M, kExtras>{lines_}(x, r);
  }

  /// The Jacobian of line_residuals at x into jac (2K × kSize, the real rows then the imaginary
  /// ones). False when not finite.
  bool line_jacobian(const double* x, Eigen::MatrixXd& jac) const {
    std::vector<double> r(2 * lines_->size());
    return evaluate(x, r.data(), jac);
  }

  bool Evaluate(double const* const* parameters, double* r, double** jacobians) const override {
    if (jacobians == nullptr || jacobians[0] == nullptr) return line_residuals(parameters[0], r);
    Eigen::MatrixXd jac;
    if (!evaluate(parameters[0], r, jac)) return false;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, L::kSize, Eigen::RowMajor>>(
        jacobians[0], jac.rows(), L::kSize) = jac;
    return true;
  }

 private:
  static constexpr int m = Model<M>::kDegree;
  static constexpr double kFrictionStep = 0.01;  // of J_tot ω_lo

  /// The residuals and their Jacobian at x.
  bool evaluate(const double* x, double* r, Eigen::MatrixXd& jac) const {
    using Jet = ceres::Jet<double, L::kSize>;
    std::array<Jet, L::kParams> p;
    for (int i = 0; i < L::kParams; ++i) {
      const double theta = std::exp(x[i]);
      p[static_cast<std::size_t>(i)] = Jet(theta, i);
      p[static_cast<std::size_t>(i)].v[i] = theta;  // d θ / d log θ
    }
    std::array<Jet, m + 1> nj;
    std::array<Jet, m + 1> dj;
    Model<M>::polynomials(p.data(), nj.data(), dj.data());
    std::array<double, m + 1> n;
    std::array<double, m + 1> d;
    CoefficientDerivatives dc{Eigen::MatrixXd(m + 1, L::kSize), Eigen::MatrixXd(m + 1, L::kSize),
                              Eigen::RowVectorXd::Zero(L::kSize)};
    for (int j = 0; j <= m; ++j) {
      n[static_cast<std::size_t>(j)] = nj[static_cast<std::size_t>(j)].a;
      d[static_cast<std::size_t>(j)] = dj[static_cast<std::size_t>(j)].a;
      dc.n.row(j) = nj[static_cast<std::size_t>(j)].v.transpose();
      dc.d.row(j) = dj[static_cast<std::size_t>(j)].v.transpose();
    }
    const double d_m = kExtras ? x[L::kFriction] : 0.0;
    const double delay = kExtras ? x[L::kDelay] : 0.0;
    if constexpr (kExtras) dc.d_m(L::kFriction) = 1.0;
    const std::size_t k = lines_->size();
    std::vector<std::complex<double>> g(k);
    Eigen::MatrixXcd d_log;
    if (!sampled_frf_log_derivatives(n, d, d_m, dc, lines_->form, lines_->omega, g, d_log)) {
      return false;
    }
    const auto rows = static_cast<Eigen::Index>(k);
    jac.resize(2 * rows, L::kSize);
    for (std::size_t i = 0; i < k; ++i) {
      SampledResiduals<M, kExtras>::line_residual(*lines_, i, g[i], delay, r);
      const double sw = lines_->sqrt_w[i];
      const auto row = static_cast<Eigen::Index>(i);
      jac.row(row) = sw * d_log.row(row).real();
      jac.row(row + rows) = sw * d_log.row(row).imag();
      if constexpr (kExtras) jac(row + rows, L::kDelay) = -sw * lines_->omega[i];
    }
    if constexpr (kExtras) {
      if (d_m <= 0.0) {
        const double step = kFrictionStep * (d[0] / n[0]) * lines_->omega.front();  // J_tot ω_lo
        return friction_column_by_difference(x, {r, 2 * k}, step, jac);
      }
    }
    return true;
  }

  /// jac's friction column at x (d_m = 0) from the residuals r there: 2 D(h/2) − D(h) of the
  /// forward differences D, which is O(h²).
  bool friction_column_by_difference(const double* x, std::span<const double> r, double h,
                                     Eigen::MatrixXd& jac) const {
    std::array<double, L::kSize> stepped;
    std::copy(x, x + L::kSize, stepped.begin());
    const auto rows = static_cast<std::size_t>(jac.rows());
    std::vector<double> full(rows), half(rows);
    stepped[L::kFriction] = h;
    if (!line_residuals(stepped.data(), full.data())) return false;
    stepped[L::kFriction] = h / 2.0;
    if (!line_residuals(stepped.data(), half.data())) return false;
    for (std::size_t i = 0; i < rows; ++i) {
      jac(static_cast<Eigen::Index>(i), L::kFriction) =
          2.0 * (half[i] - r[i]) / (h / 2.0) - (full[i] - r[i]) / h;
    }
    return jac.allFinite();
  }

  const FitLines* lines_;
};

/// The outcome of global_search.
struct SearchResult {
  bool converged = false;
  int evaluations = 0;  ///< objective evaluations, global and local stages together
  std::string message;
};

/// Bounded global minimisation of cost(x) over lower ≤ x ≤ upper (NLopt): GN_DIRECT_L, then
/// LN_BOBYQA polishing the better of its best point and the start `x` (docs/MATH.md §8). `x` is the
/// start on entry and the solution on return. A cost that cannot be evaluated is +∞.
SearchResult global_search(const std::function<double(const double*)>& cost, std::vector<double>& x,
                           const std::vector<double>& lower, const std::vector<double>& upper);

}  // namespace match::detail
