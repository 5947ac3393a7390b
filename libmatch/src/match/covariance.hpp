// SPDX-License-Identifier: GPL-3.0-or-later
// The covariance of the full-FRF fit's solution (docs/MATH.md §8.4). Private to libmatch.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace match::detail {

/// The 2K weighted line residuals at x (K real parts, then K imaginary parts); false when they
/// cannot be evaluated.
using LineResiduals = std::function<bool(const double*, double*)>;

/// Their Jacobian at x (2K × every variable, not only the free ones); false when it cannot be
/// evaluated.
using LineJacobian = std::function<bool(const double*, Eigen::MatrixXd&)>;

/// The covariance (p × p, in free_index's order) of the free variables at the solution x, robust to
/// lines whose errors are correlated and to weights that are not exact inverse variances: the
/// sandwich H⁻¹ S H⁻¹ · n/(n − p) with H = JᵀJ of the per-line Jacobian J (2K × p: `jacobian`'s
/// free columns), S = Σ_{|d| ≤ b} (1 − |d|/(b
/// + 1)) Σ_k g_k g_{k+d}ᵀ over the per-line scores g_k = J_kᵀ r_k (Newey–West), b = twice the first
/// lag at which the residuals' correlation along the lines is ≤ 0 (frf::line_correlation), n = 2K
/// residuals, p free variables. False when the residuals cannot be evaluated, n ≤ p, or JᵀJ is rank
/// deficient (reciprocal condition of the column-equilibrated JᵀJ below 1e-14, Ceres' DENSE_SVD
/// default).
bool fit_covariance(const LineResiduals& residuals, const LineJacobian& jacobian,
                    std::vector<double> x, const std::vector<int>& free_index, std::size_t lines,
                    Eigen::MatrixXd& out);

}  // namespace match::detail
