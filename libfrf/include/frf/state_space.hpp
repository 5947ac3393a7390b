// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <span>

#include <Eigen/Core>

#include "frf/hold.hpp"

namespace frf {

/// A continuous-time, single-input LTI system: ẋ = A x + B u, y = C x + D u.
struct StateSpace {
  Eigen::MatrixXd A;  ///< n×n
  Eigen::VectorXd B;  ///< n
  Eigen::MatrixXd C;  ///< p×n, one row per output
  Eigen::VectorXd D;  ///< p

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index outputs() const { return C.rows(); }
  /// Throws std::invalid_argument when the dimensions do not agree.
  void check_dimensions() const;
};

/// The exact sampled-data system for period T and a hold (docs/MATH.md §6):
///
///     x_{k+1} = Φ x_k + Γ0 u_k + Γ1 (u_{k+1} − u_k),   y_k = C x_k + D u_k,
///
/// Φ = e^{AT}, Γ0 = ∫_0^T e^{Aσ} dσ B, Γ1 = (1/T) ∫_0^T e^{Aσ} (T − σ) dσ B for the
/// first-order (triangle) hold and Γ1 = 0 for the zero-order hold. Since x_k
/// contains Γ1 u_k, the output y_k depends on u_k even for an output with D = 0 (foh).
struct DiscreteStateSpace {
  Eigen::MatrixXd Phi;
  Eigen::VectorXd Gamma0;
  Eigen::VectorXd Gamma1;
  Eigen::MatrixXd C;
  Eigen::VectorXd D;
  double period_s = 0.0;
  Hold hold = Hold::zoh;
};

/// Parlett–Reinsch balancing (LAPACK's gebal without permutation): powers of two d_i such
/// that D⁻¹ A D, entries A_ij d_j / d_i, has comparable row and column norms. Solving and
/// computing eigenvectors in those coordinates keeps small responses and modes accurate.
Eigen::VectorXd balancing_scales(const Eigen::MatrixXd& A);

/// Exact discretisation by one matrix exponential of the augmented system, O(n³).
DiscreteStateSpace discretise(const StateSpace& sys, double period_s, Hold hold);

/// The continuous FRF C (jωI − A)⁻¹ B + D: column i holds the p outputs at omega[i] [rad/s].
Eigen::MatrixXcd frequency_response(const StateSpace& sys, std::span<const double> omega_rad_s);

/// The sampled-data FRF Y(z)/U(z) at z = e^{jωT}, the hold included:
/// C (zI − Φ)⁻¹ (Γ0 + (z − 1) Γ1) + D. What a sampled log measures (docs/MATH.md §6).
Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys,
                                    std::span<const double> omega_rad_s);

}  // namespace frf
