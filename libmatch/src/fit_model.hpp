// SPDX-License-Identifier: GPL-3.0-or-later
// The residuals of the full-FRF fit (MATH.md §8), shared by the Ceres solve (fit.cpp) and the
// NLopt search (global_search.cpp). Private to libmatch: Ceres stays out of public headers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Core>

#include "match/params.hpp"

namespace match::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The lines of the band with a non-zero weight: ω [rad/s], ln|Ĝ|, arg Ĝ, e^{−j arg Ĝ} (as
/// cos, sin), √w_k and, for the sampled-data model, z⁻¹ = e^{−jωT}.
struct FitLines {
  std::vector<double> omega, log_mag, phase, sqrt_w;
  std::vector<double> unwind_re, unwind_im;
  std::vector<std::complex<double>> z_inv;
  double period_s = 0.0;
  std::size_t size() const { return omega.size(); }
};

/// The polynomials N(s), D(s) of G = N/D (MATH.md §2, §3), coefficients of s⁰ first, from the
/// parameters θ in FORMATS.md §4's order.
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

/// The layout of the variables x: log θ (FORMATS.md §4's order), then, with extras, the dead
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

/// atan2(y, x): for |y| ≤ x/8 (a phase error near a fit) by the series
/// t − t³/3 + t⁵/5 − … in t = y/x to t²¹ (truncation below 1e-21 relative), a few ulps and several
/// times faster than libm's atan2, which sets and restores the rounding mode on every call; libm
/// otherwise.
inline double small_angle_atan2(double y, double x) {
  if (!(std::abs(y) <= 0.125 * x)) return std::atan2(y, x);
  const double t = y / x;
  const double u = t * t;
  double sum = 1.0 / 21.0;
  for (int k = 9; k >= 0; --k) sum = 1.0 / (2.0 * k + 1.0) - u * sum;
  return t * sum;
}

/// The weighted residuals r_k = √w_k (log G_θ(jω_k) − log Ĝ_k), real parts in r[0, K),
/// imaginary parts (wrapped into (−π, π]) in r[K, 2K), for the continuous model, with
/// G_θ = N/D (MATH.md §2, §3), times e^{−jωT_d} and with motor friction G = sN/(sD + d_m N)
/// (fit.hpp) when kExtras; one residual block for all lines, with the analytic Jacobian:
/// log G = log N − log D (log sN − log Q, Q = sD + d_m N, with the extras), so
/// ∂ log G/∂ log θ_i = θ_i (∂N/∂θ_i / N − ∂D/∂θ_i / D) (with the extras ∂ log Q/∂ log θ_i =
/// θ_i (s ∂D/∂θ_i + d_m ∂N/∂θ_i)/Q), ∂ log G/∂d_m = −N/Q, ∂ log G/∂T_d = −jω. The coefficient
/// derivatives θ_i ∂c_j/∂θ_i come once per evaluation from Model::polynomials on Jets. The
/// phase error is arg(N D̄ e^{−j arg Ĝ}), already wrapped. The residuals of the last x are
/// cached (Ceres evaluates the cost at a trial point, then the Jacobian at the same point once
/// the step is accepted): not thread-safe, one fit owns the object.
template <ModelType M, bool kExtras>
class ContinuousCost final : public ceres::CostFunction {
 public:
  using L = Layout<M, kExtras>;
  static constexpr int kBasis = 2 * (Model<M>::kDegree + 1);

  explicit ContinuousCost(const FitLines* lines)
      : lines_(lines), cached_r_(2 * lines->size()), basis_(2 * lines->size() * kBasis) {
    set_num_residuals(2 * static_cast<int>(lines->size()));
    mutable_parameter_block_sizes()->push_back(L::kSize);
  }

  bool Evaluate(double const* const* parameters, double* r, double** jacobians) const override {
    using Jet = ceres::Jet<double, L::kParams>;
    constexpr int m = Model<M>::kDegree;
    constexpr int np = L::kParams;
    const double* x = parameters[0];
    const std::size_t k = lines_->size();
    const bool hit = cached_ && std::equal(x, x + L::kSize, cached_x_.begin());
    double* jac = jacobians != nullptr ? jacobians[0] : nullptr;
    if (hit) {
      std::copy(cached_r_.begin(), cached_r_.end(), r);
      if (jac == nullptr) return true;
    }
    // The coefficients and their derivatives in log θ: θ_i on the i-th dual part.
    std::array<Jet, np> p;
    for (int i = 0; i < np; ++i) {
      const double theta = std::exp(x[i]);
      p[static_cast<std::size_t>(i)] = Jet(theta);
      p[static_cast<std::size_t>(i)].v[i] = theta;
    }
    std::array<Jet, m + 1> nj;
    std::array<Jet, m + 1> dj;
    Model<M>::polynomials(p.data(), nj.data(), dj.data());
    std::array<double, m + 1> n{};
    std::array<double, m + 1> d{};
    Eigen::Matrix<double, np, kBasis> coefficients;  // θ_c ∂n_j/∂θ_c, then θ_c ∂d_j/∂θ_c
    for (std::size_t j = 0; j <= m; ++j) {
      n[j] = nj[j].a;
      d[j] = dj[j].a;
      const auto e = static_cast<Eigen::Index>(j);
      coefficients.col(e) = nj[j].v;
      coefficients.col(e + m + 1) = dj[j].v;
    }
    const double d_m = kExtras ? x[L::kFriction] : 0.0;
    const double delay = kExtras ? x[L::kDelay] : 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      const double w = lines_->omega[i];
      // s^j = (jω)^j = σ_j for even j, j σ_j for odd j, σ_j = (−1)^⌊j/2⌋ ω^j.
      std::array<double, m + 1> sp{};
      sp[0] = 1.0;
      for (std::size_t j = 1; j <= m; ++j) sp[j] = (j % 2 == 0 ? -w : w) * sp[j - 1];
      // Re and Im of Σ c_j s^j.
      const auto eval = [&sp](const std::array<double, m + 1>& c, double& re, double& im) {
        re = c[0];
        im = 0.0;
        for (std::size_t j = 1; j <= m; ++j) (j % 2 == 0 ? re : im) += c[j] * sp[j];
      };
      double nr = 0.0;
      double ni = 0.0;
      double dr = 0.0;
      double di = 0.0;
      eval(n, nr, ni);
      eval(d, dr, di);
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
      const double sw = lines_->sqrt_w[i];
      if (!hit) {
        const double re = 0.5 * std::log(na / nb) - lines_->log_mag[i];
        // arg(num conj(den) e^{−j arg Ĝ}): the phase error wrapped into (−π, π].
        const double qr0 = ar * br + ai * bi;
        const double qi0 = ai * br - ar * bi;
        const double ur = lines_->unwind_re[i];
        const double ui = lines_->unwind_im[i];
        double im = small_angle_atan2(qi0 * ur + qr0 * ui, qr0 * ur - qi0 * ui);
        if constexpr (kExtras) {
          im -= w * delay;
          im += wrap_shift(im);
        }
        r[i] = sw * re;
        r[i + k] = sw * im;
      }
      if (jac == nullptr) continue;
      // ∂ log G/∂ log θ_c = Σ_j (θ_c ∂n_j/∂θ_c) u_j − (θ_c ∂d_j/∂θ_c) v_j with u_j = s^j/N,
      // v_j = s^j/D (with the extras u_j = s^j (1/N − d_m/Q), v_j = s^{j+1}/Q): the columns
      // of u, v (real parts for line i, imaginary parts for line i + K), times √w.
      double ur = sw * nr / (nr * nr + ni * ni);  // √w/N
      double ui = -sw * ni / (nr * nr + ni * ni);
      const double ibr = sw * br / nb;  // √w/den
      const double ibi = -sw * bi / nb;
      double vr = ibr;
      double vi = ibi;
      if constexpr (kExtras) {
        ur -= d_m * ibr;
        ui -= d_m * ibi;
        vr = -w * ibi;  // s/Q
        vi = w * ibr;
      }
      double* col_re = basis_.data() + i * kBasis;
      double* col_im = basis_.data() + (i + k) * kBasis;
      for (std::size_t j = 0; j <= m; ++j) {
        // s^j z = σ_j z (even j) or j σ_j z (odd j).
        const bool odd = j % 2 == 1;
        col_re[j] = sp[j] * (odd ? -ui : ur);
        col_im[j] = sp[j] * (odd ? ur : ui);
        col_re[j + m + 1] = -sp[j] * (odd ? -vi : vr);
        col_im[j + m + 1] = -sp[j] * (odd ? vr : vi);
      }
      if constexpr (kExtras) {
        const double gr = -(nr * ibr - ni * ibi);  // −√w N/Q
        const double gi = -(nr * ibi + ni * ibr);
        double* row_re = jac + i * L::kSize;
        double* row_im = jac + (i + k) * L::kSize;
        row_re[L::kDelay] = 0.0;
        row_im[L::kDelay] = -sw * w;
        row_re[L::kFriction] = gr;
        row_im[L::kFriction] = gi;
      }
    }
    if (jac != nullptr) {
      // The row-major 2K × kSize Jacobian is a column-major kSize × 2K matrix.
      Eigen::Map<Eigen::Matrix<double, L::kSize, Eigen::Dynamic>> jt(
          jac, L::kSize, static_cast<Eigen::Index>(2 * k));
      const Eigen::Map<const Eigen::Matrix<double, kBasis, Eigen::Dynamic>> basis(
          basis_.data(), kBasis, static_cast<Eigen::Index>(2 * k));
      jt.template topRows<np>().noalias() = coefficients * basis;
    }
    if (!hit) {
      std::copy(x, x + L::kSize, cached_x_.begin());
      std::copy(r, r + 2 * k, cached_r_.begin());
      cached_ = true;
    }
    return true;
  }

 private:
  const FitLines* lines_;
  mutable std::array<double, L::kSize> cached_x_{};
  mutable std::vector<double> cached_r_;
  mutable bool cached_ = false;
  mutable std::vector<double> basis_;  // u_j, v_j per residual (kBasis × 2K, column-major)
};

/// Roots of Σ c_j s^j (coefficients of s⁰ first, c_0 ≠ 0, top coefficient ≠ 0): eigenvalues of
/// the companion matrix in s/ρ, ρ = |c_0/c_m|^{1/m}, then two Newton steps on the polynomial.
std::vector<std::complex<double>> polynomial_roots(std::span<const double> c);

/// The sampled-data FRF at z_k = e^{jω_k T} of G = sN/(sD + d_m N) (d_m = 0: G = N/D) with the
/// input held by a zero-order hold (MATH.md §6), by partial fractions:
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
/// LN_BOBYQA polishing the better of its best point and the start `x` (MATH.md §8). `x` is the
/// start on entry and the solution on return. A cost that cannot be evaluated is +∞.
SearchResult global_search(const std::function<double(const double*)>& cost, std::vector<double>& x,
                           const std::vector<double>& lower, const std::vector<double>& upper);

}  // namespace match::detail
