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
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "match/params.hpp"

namespace match::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The lines of the band with a non-zero weight: ω [rad/s], ln|Ĝ|, |Ĝ|², arg Ĝ, e^{−j arg Ĝ}
/// (as cos, sin), √w_k and, for the sampled-data model, z⁻¹ = e^{−jωT}.
struct FitLines {
  std::vector<double> omega, log_mag, mag2, phase, sqrt_w;
  std::vector<double> unwind_re, unwind_im;
  std::vector<std::complex<double>> z_inv;
  double period_s = 0.0;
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
  static void polynomials(const T* p, T* n, T* d) {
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
  static void polynomials(const T* p, T* n, T* d) {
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

/// The multiple of 2π that moves a phase difference a into (−π, π]; 0 (no libm call) when
/// it is there already, as it is near a fit.
inline double wrap_shift(double a) {
  if (a > -std::numbers::pi && a <= std::numbers::pi) return 0.0;
  return std::remainder(a, kTwoPi) - a;
}

/// t Σ_{k=0}^{10} (−1)^k u^k/(2k + 1): atan t for u = t², atanh t for u = −t², to t²¹
/// (truncation below 1e-21 relative for |t| ≤ 1/8), in Estrin's scheme (pairs, then u², u⁴, u⁸):
/// a short dependency chain instead of Horner's ten.
inline double odd_series(double t, double u) {
  const auto c = [](int k) { return (k % 2 == 0 ? 1.0 : -1.0) / (2.0 * k + 1.0); };
  const double u2 = u * u;
  const double u4 = u2 * u2;
  const double q0 = (c(0) + c(1) * u) + (c(2) + c(3) * u) * u2;
  const double q1 = (c(4) + c(5) * u) + (c(6) + c(7) * u) * u2;
  const double q2 = (c(8) + c(9) * u) + c(10) * u2;
  return t * ((q0 + q1 * u4) + q2 * (u4 * u4));
}

/// Whether atan_ratio(y, x) is atan2(y, x): |y| ≤ x/8 (a phase error near a fit).
inline bool small_angle(double y, double x) { return std::abs(y) <= 0.125 * x; }

/// atan2(y, x) for small_angle(y, x), by odd_series in t = y/x: branch-free, a few ulps, and
/// several times faster than libm's atan2, which sets and restores the rounding mode on every
/// call.
inline double atan_ratio(double y, double x) {
  const double t = y / x;
  return odd_series(t, t * t);
}

/// Whether a, b > 0 are close enough for half_log_ratio: |a − b| ≤ (a + b)/8, a/b within
/// [7/9, 9/7] (a magnitude error near a fit).
inline bool near_ratio(double a, double b) { return std::abs(a - b) <= 0.125 * (a + b); }

/// ½ ln(a/b) = atanh((a − b)/(a + b)) for near_ratio(a, b), by odd_series: branch-free, and
/// the difference a − b taken before any rounding of a/b, so the error is a few units of 1e-16
/// absolute however large ln a and ln b are.
inline double half_log_ratio(double a, double b) {
  const double t = (a - b) / (a + b);
  return odd_series(t, -t * t);
}

/// The fit's weighted residuals r_k = √w_k (log G_θ(jω_k) − log Ĝ_k) (docs/MATH.md §8) for the
/// continuous model, G_θ = N/D (docs/MATH.md §2, §3), times e^{−jωT_d} and with motor friction
/// G = sN/(sD + d_m N) (fit.hpp) when kExtras: real parts of the K lines in r[0, K), imaginary
/// parts (the phase error, wrapped into (−π, π]) in r[K, 2K), with their analytic Jacobian.
///
/// Ceres sees these 2K residuals through their square-root information form: at x, with
/// JᵀJ = Q Λ Qᵀ, the cost function returns r̃ = [Λ^{−1/2} Qᵀ Jᵀr; ρ] and J̃ = [Λ^{1/2} Qᵀ; 0]
/// (kSize + 1 rows), ρ² = ‖r‖² − ‖Λ^{−1/2} Qᵀ Jᵀr‖². Then ‖r̃‖ = ‖r‖, J̃ᵀJ̃ = JᵀJ, J̃ᵀr̃ = Jᵀr
/// and ‖r̃ + J̃Δ‖ = ‖r + JΔ‖ for every step Δ: Ceres' Levenberg–Marquardt takes exactly the
/// steps and reports exactly the costs of the full problem, without a 2K × kSize Jacobian.
///
/// JᵀJ and Jᵀr come from moments over the lines. log G = log N − log D (log sN − log Q,
/// Q = sD + d_m N, with the extras), so ∂ log G/∂ log θ_c = Σ_j (θ_c ∂n_j/∂θ_c) s^j U −
/// (θ_c ∂d_j/∂θ_c) s^j V with U = 1/N, V = 1/D (with the extras U = 1/N − d_m/Q, V = s/Q),
/// ∂ log G/∂T_d = −s, ∂ log G/∂d_m = −N/Q: every column is Σ_f Σ_j K[c][f, j] s^j X_f over
/// a few complex line factors X_f (times √w) and a constant K. A residual pair (Re, Im) of a
/// line contributes Re(a conj(b)) to (JᵀJ)'s entry of columns a, b, and s^j conj(s^l) =
/// ω^{j+l} i^{j−l}, so JᵀJ = K G Kᵀ with G[(f, j), (g, l)] = Re(i^{j−l} Σ_k ω_k^{j+l} X_f X̄_g)
/// and Jᵀr = K t with t[(f, j)] = Re(i^j Σ_k ω_k^j X_f r̄_k), r_k = Re + j Im of line k: the
/// sums are two matrix products of a table of ω_k^p with the per-line factors. The coefficient
/// derivatives θ_c ∂n_j/∂θ_c come from Model::polynomials on Jets. The magnitude error is
/// ½ ln(|num|²/(|den|² |Ĝ|²)) and the phase error arg(num conj(den) e^{−j arg Ĝ}), already
/// wrapped, both by series near a fit (half_log_ratio, atan_ratio).
///
/// An evaluation at a new x sweeps the lines once: the residuals, kept with the line factors
/// for that x. The reduced Jacobian (the products, JᵀJ's eigen-decomposition) is formed only
/// when a Jacobian is asked for: Ceres evaluates only the cost at a trial point, for which any
/// residual vector of norm ‖r‖ does ([0, …, 0, ‖r‖]), and the Jacobian at the same point once
/// the step is accepted. Two points are kept, the last one a Jacobian was asked for (the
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
        slots_{Slot(lines->size()), Slot(lines->size())},
        scratch_(lines->size()) {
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

  /// A sweep's per-line values between its passes (first_pass's outputs).
  struct Scratch {
    explicit Scratch(std::size_t k)
        : nr(k),
          ni(k),
          br(k),
          bi(k),
          na(k),
          b(k),
          inv_nb(k),
          inv_nn(k),
          py(k),
          px(k),
          re(k),
          im(k) {}
    std::vector<double> nr, ni, br, bi, na, b, inv_nb, inv_nn, py, px, re, im;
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

  /// Re and Im of Σ_j c_j (jω)^j, u = −ω²: even and odd parts by Horner's rule in u.
  static void at_j_omega(const std::array<double, m + 1>& c, double omega, double u, double& re,
                         double& im) {
    static_assert(m == 2 || m == 4);
    if constexpr (m == 2) {
      re = c[0] + u * c[2];
      im = omega * c[1];
    } else {
      re = c[0] + u * (c[2] + u * c[4]);
      im = omega * (c[1] + u * c[3]);
    }
  }

  /// The first pass of a sweep, branch-free so that the compiler vectorises it (restrict
  /// parameters: it honours restrict only there). Per line: N (nr, ni) and den (br, bi), |num|²
  /// (na), |den|² |Ĝ|² (b), 1/|den|², 1/|N|², the phase error's atan2(py, px) arguments, and the
  /// errors by series (re = half_log_ratio(na, b), im = atan_ratio(py, px)), right where
  /// near_ratio(na, b) and small_angle(py, px).
  static void first_pass(std::size_t k, std::array<double, m + 1> n, std::array<double, m + 1> d,
                         double d_m, const double* __restrict omega, const double* __restrict mag2,
                         const double* __restrict unwind_re, const double* __restrict unwind_im,
                         double* __restrict nr_out, double* __restrict ni_out,
                         double* __restrict br_out, double* __restrict bi_out,
                         double* __restrict na_out, double* __restrict b_out,
                         double* __restrict inv_nb_out, double* __restrict inv_nn_out,
                         double* __restrict py_out, double* __restrict px_out,
                         double* __restrict re_out, double* __restrict im_out) {
    for (std::size_t i = 0; i < k; ++i) {
      const double w = omega[i];
      const double u = -w * w;
      double nr = 0.0;
      double ni = 0.0;
      double dr = 0.0;
      double di = 0.0;
      at_j_omega(n, w, u, nr, ni);
      at_j_omega(d, w, u, dr, di);
      // log G = log(num) − log(den): num = N, den = D; with the extras num = sN, den = Q.
      double ar = nr;
      double ai = ni;
      double br = dr;
      double bi = di;
      if constexpr (kExtras) {
        ar = -w * ni;
        ai = w * nr;
        br = -w * di + d_m * nr;
        bi = w * dr + d_m * ni;
      }
      const double na = ar * ar + ai * ai;
      const double nb = br * br + bi * bi;
      const double b = nb * mag2[i];
      // arg(num conj(den) e^{−j arg Ĝ}) = atan2(py, px).
      const double qr = ar * br + ai * bi;
      const double qi = ai * br - ar * bi;
      const double py = qi * unwind_re[i] + qr * unwind_im[i];
      const double px = qr * unwind_re[i] - qi * unwind_im[i];
      re_out[i] = half_log_ratio(na, b);
      im_out[i] = atan_ratio(py, px);
      nr_out[i] = nr;
      ni_out[i] = ni;
      br_out[i] = br;
      bi_out[i] = bi;
      na_out[i] = na;
      b_out[i] = b;
      inv_nb_out[i] = 1.0 / nb;
      inv_nn_out[i] = 1.0 / (kExtras ? nr * nr + ni * ni : na);
      py_out[i] = py;
      px_out[i] = px;
    }
  }

  /// One sweep over the lines: the residuals into r, their Σ r² into rr and, unless null, the
  /// line factors into `factors`. False when a residual is not finite. Three passes: first_pass
  /// over every line; libm for the few lines far from a fit; the weights and the line factors.
  bool sweep(const double* x, double* r, Factors* factors, double& rr) const {
    std::array<double, np> p{};
    for (int i = 0; i < np; ++i) p[static_cast<std::size_t>(i)] = std::exp(x[i]);
    std::array<double, m + 1> n{};
    std::array<double, m + 1> d{};
    Model<M>::polynomials(p.data(), n.data(), d.data());
    const double d_m = kExtras ? x[L::kFriction] : 0.0;
    const double delay = kExtras ? x[L::kDelay] : 0.0;
    const std::size_t k = lines_->size();
    Scratch& s = scratch_;
    first_pass(k, n, d, d_m, lines_->omega.data(), lines_->mag2.data(), lines_->unwind_re.data(),
               lines_->unwind_im.data(), s.nr.data(), s.ni.data(), s.br.data(), s.bi.data(),
               s.na.data(), s.b.data(), s.inv_nb.data(), s.inv_nn.data(), s.py.data(), s.px.data(),
               s.re.data(), s.im.data());
    for (std::size_t i = 0; i < k; ++i) {
      if (!near_ratio(s.na[i], s.b[i])) {
        s.re[i] = 0.5 * std::log(s.na[i] * s.inv_nb[i]) - lines_->log_mag[i];
      }
      if (!small_angle(s.py[i], s.px[i])) s.im[i] = std::atan2(s.py[i], s.px[i]);
      if constexpr (kExtras) {
        s.im[i] -= lines_->omega[i] * delay;
        s.im[i] += wrap_shift(s.im[i]);
      }
      r[i] = lines_->sqrt_w[i] * s.re[i];
      r[i + k] = lines_->sqrt_w[i] * s.im[i];
    }
    rr = Eigen::Map<const Eigen::VectorXd>(r, static_cast<Eigen::Index>(2 * k)).squaredNorm();
    if (!std::isfinite(rr)) return false;
    if (factors == nullptr) return true;
    for (std::size_t i = 0; i < k; ++i) {
      const double sw = lines_->sqrt_w[i];
      // The line factors X_f, times √w.
      std::array<std::complex<double>, kFamilies> X;
      const double sw_nb = sw * s.inv_nb[i];
      const double sw_nn = sw * s.inv_nn[i];
      const std::complex<double> inv_den(sw_nb * s.br[i], -sw_nb * s.bi[i]);
      X[0] = std::complex<double>(sw_nn * s.nr[i], -sw_nn * s.ni[i]);  // √w/N
      X[1] = -inv_den;                                                 // −√w/D
      if constexpr (kExtras) {
        X[0] -= d_m * inv_den;                                          // √w (1/N − d_m/Q)
        X[1] = -std::complex<double>(0.0, lines_->omega[i]) * inv_den;  // −√w s/Q
        X[2] = -sw;                                                     // −√w (times s)
        X[3] = -std::complex<double>(s.nr[i], s.ni[i]) * inv_den;       // −√w N/Q
      }
      const std::complex<double> r_bar(r[i], -r[i + k]);
      const auto row = static_cast<Eigen::Index>(i);
      for (int f = 0; f < kFamilies; ++f) {
        const std::complex<double> xf = X[static_cast<std::size_t>(f)];
        const std::complex<double> xr = xf * r_bar;
        (*factors)(row, kXrColumn + 2 * f) = xr.real();
        (*factors)(row, kXrColumn + 2 * f + 1) = xr.imag();
        (*factors)(row, kPairColumn[static_cast<std::size_t>(pair_index(f, f))]) = std::norm(xf);
        for (int g = f + 1; g < kFamilies; ++g) {
          const std::complex<double> xx = xf * std::conj(X[static_cast<std::size_t>(g)]);
          const int c = kPairColumn[static_cast<std::size_t>(pair_index(f, g))];
          (*factors)(row, c) = xx.real();
          (*factors)(row, c + 1) = xx.imag();
        }
      }
    }
    return true;
  }

  /// slot.r and slot.jac (the square-root information form) at the slot's x from its factors
  /// and rr; false when JᵀJ is not finite.
  bool reduce(const double* x, Slot& slot) const {
    // K: the coefficients' derivatives in log θ, θ_i on the i-th dual part.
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
    Eigen::Matrix<double, L::kSize, kBasis> K = Eigen::Matrix<double, L::kSize, kBasis>::Zero();
    for (int j = 0; j <= m; ++j) {
      K.template block<np, 1>(0, j) = nj[static_cast<std::size_t>(j)].v;
      K.template block<np, 1>(0, j + m + 1) = dj[static_cast<std::size_t>(j)].v;
    }
    if constexpr (kExtras) {
      K(L::kDelay, 2 * (m + 1) + 1) = 1.0;  // −s: family −1 at power 1
      K(L::kFriction, 3 * (m + 1)) = 1.0;   // −N/Q at power 0
    }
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
  mutable Scratch scratch_;
  mutable std::size_t reduced_slot_ = 1;  // the slot a Jacobian was last asked for at
};

/// Roots of Σ c_j s^j (coefficients of s⁰ first, c_0 ≠ 0, top coefficient ≠ 0): eigenvalues of
/// the companion matrix in s/ρ, ρ = |c_0/c_m|^{1/m}, then two Newton steps on the polynomial.
std::vector<std::complex<double>> polynomial_roots(std::span<const double> c);

/// The sampled-data FRF at z_k = e^{jω_k T} of G = sN/(sD + d_m N) (d_m = 0: G = N/D) with the
/// input held by a zero-order hold (docs/MATH.md §6), by partial fractions:
/// G(s)/s = N(s)/Q(s) = Σ_i r_i/(s − p_i), Q = sD + d_m N (a pole at 0 when d_m = 0),
/// r_i = N(p_i)/Q'(p_i), G_zoh(z) = (1 − z⁻¹) Σ_i r_i/(1 − e^{p_i T} z⁻¹). Writes `out` (one
/// value per line); returns false when a value is not finite (repeated poles).
bool zoh_frf(std::span<const double> n, std::span<const double> d, double d_m, double period_s,
             std::span<const std::complex<double>> z_inv, std::span<std::complex<double>> out);

/// The residuals of ContinuousCost for the zero-order-hold sampled-data model (zoh_frf),
/// times e^{−jωT_d} with the delay extra. Double only (numeric derivatives).
template <ModelType M, bool kExtras>
struct ZohResiduals {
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
    if (!zoh_frf(n, d, d_m, lines->period_s, lines->z_inv, g)) return false;
    for (std::size_t i = 0; i < k; ++i) {
      const std::complex<double> e = std::log(g[i]);
      const double im = e.imag() - lines->omega[i] * delay - lines->phase[i];
      r[i] = lines->sqrt_w[i] * (e.real() - lines->log_mag[i]);
      r[i + k] = lines->sqrt_w[i] * (im + wrap_shift(im));
    }
    return true;
  }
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
