// SPDX-License-Identifier: GPL-3.0-or-later
// The product model of the features (docs/MATH.md §7): second-order zero and pole sections and
// first-order real zeros, its weighted complex log residuals and its Levenberg–Marquardt fit.
// Internal to extract_features.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace frf::detail {

using Complex = std::complex<double>;

/// ζ is kept in [kZetaMin, kZetaMax] during the fit.
inline constexpr double kZetaMin = 1e-7;
inline constexpr double kZetaMax = 10.0;

/// A line used for picking and fitting: ω [rad/s], the measured G, its weight (docs/MATH.md §8).
struct Line {
  double omega;
  Complex g;
  double weight;
  Complex log_g = std::log(g);  // log Ĝ, once
  double sqrt_weight = std::sqrt(weight);
};

/// (ω_n, ζ) of a section.
using Sections = std::vector<std::pair<double, double>>;

/// G_θ(s) = (1/J_tot) Π_i Z_i(s) Π_r (τ_r s + 1) / Π_i P_i(s), Z and P the sections
/// s²/ω_n² + 2ζ s/ω_n + 1 (docs/MATH.md §7). θ = [log J_tot, (log ω_z, ζ_z, log ω_p, ζ_p) for
/// the first min(n_z, n_p) zeros and poles, (log ω, ζ) for the zeros or poles beyond them, τ_r].
/// A collocated model has n_z = n_p and no real zero: θ = [log J_tot, (zero, pole) per pair].
struct Model {
  Eigen::VectorXd theta;
  int n_z = 0;  ///< zero sections
  int n_p = 0;  ///< pole sections
  int n_r = 0;  ///< real zeros τ s + 1, τ ≥ 0

  int paired() const { return std::min(n_z, n_p); }
  Eigen::Index zero_index(int i) const {
    return i < paired() ? 1 + 4 * i : 1 + 4 * paired() + 2 * (i - paired());
  }
  Eigen::Index pole_index(int i) const {
    return i < paired() ? 3 + 4 * i : 1 + 4 * paired() + 2 * (i - paired());
  }
  Eigen::Index real_index(int r) const { return 1 + 2 * (n_z + n_p) + r; }
  double omega_z(int i) const { return std::exp(theta(zero_index(i))); }
  double zeta_z(int i) const { return theta(zero_index(i) + 1); }
  double omega_p(int i) const { return std::exp(theta(pole_index(i))); }
  double zeta_p(int i) const { return theta(pole_index(i) + 1); }
  double tau(int r) const { return theta(real_index(r)); }
};

/// The model with these sections (in this order) and real zeros.
Model make_model(double log_j_tot, const Sections& zeros, const Sections& poles,
                 const std::vector<double>& taus);

/// The Jacobian of the residuals, 2K × θ; row-major, so that a line's entries lie together.
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The weighted complex log residuals √w (log G_θ − log Ĝ), real parts then imaginary parts
/// (wrapped into (−π, π]), and optionally the Jacobian.
void residuals(const Model& m, const std::vector<Line>& lines, Eigen::VectorXd& r, Jacobian* jac);

/// Called with the model after each accepted step of the fit: true abandons the fit there.
using GiveUp = std::function<bool(const Model&)>;

/// Levenberg–Marquardt from m (ζ kept in [kZetaMin, kZetaMax], τ ≥ 0), until it converges, stalls,
/// runs out of iterations or `give_up` says so. Returns the final sum of squares and the
/// iteration count.
std::pair<double, int> levenberg_marquardt(Model& m, const std::vector<Line>& lines,
                                           const GiveUp& give_up = {});

}  // namespace frf::detail
