// SPDX-License-Identifier: GPL-3.0-or-later
#include "covariance.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "frf/line_correlation.hpp"

namespace match::detail {
namespace {

constexpr double kMinReciprocalCondition = 1e-14;
constexpr double kStep = 1e-6;  // central-difference step in log θ (relative in T_d, d_m)
constexpr double kBandwidthCapDivisor = 10.0;  // b ≤ K/10

/// The per-line Jacobian (2K × p) by central differences of the residuals at x.
bool line_jacobian(const LineResiduals& residuals, std::vector<double>& x,
                   const std::vector<int>& free_index, Eigen::MatrixXd& jac) {
  const auto rows = jac.rows();
  Eigen::VectorXd plus(rows);
  Eigen::VectorXd minus(rows);
  for (std::size_t c = 0; c < free_index.size(); ++c) {
    double& v = x[static_cast<std::size_t>(free_index[c])];
    const double centre = v;
    const double h = kStep * std::max(1.0, std::abs(centre));
    v = centre + h;
    const bool up = residuals(x.data(), plus.data());
    v = centre - h;
    const bool down = residuals(x.data(), minus.data());
    v = centre;
    if (!up || !down) return false;
    jac.col(static_cast<Eigen::Index>(c)) = (plus - minus) / (2.0 * h);
  }
  return jac.allFinite();
}

/// The Newey–West middle S = Σ_{|d| ≤ b} (1 − |d|/(b + 1)) Σ_k g_k g_{k+d}ᵀ of scores g (K × p).
Eigen::MatrixXd middle(const Eigen::MatrixXd& g, std::size_t bandwidth) {
  const auto k = g.rows();
  Eigen::MatrixXd s = g.transpose() * g;
  for (std::size_t d = 1; d <= bandwidth && static_cast<Eigen::Index>(d) < k; ++d) {
    const auto lag = static_cast<Eigen::Index>(d);
    const double weight = 1.0 - static_cast<double>(d) / static_cast<double>(bandwidth + 1);
    const Eigen::MatrixXd cross = g.topRows(k - lag).transpose() * g.bottomRows(k - lag);
    s += weight * (cross + cross.transpose());
  }
  return s;
}

}  // namespace

bool fit_covariance(const LineResiduals& residuals, std::vector<double> x,
                    const std::vector<int>& free_index, std::size_t lines, FitCovariance& out) {
  const auto k = static_cast<Eigen::Index>(lines);
  const auto p = static_cast<Eigen::Index>(free_index.size());
  const double n = 2.0 * static_cast<double>(lines);
  if (!(n > static_cast<double>(p))) return false;
  Eigen::VectorXd r(2 * k);
  if (!residuals(x.data(), r.data()) || !r.allFinite()) return false;
  Eigen::MatrixXd jac(2 * k, p);
  if (!line_jacobian(residuals, x, free_index, jac)) return false;
  Eigen::VectorXd scale(p);
  for (Eigen::Index c = 0; c < p; ++c) {
    const double norm = jac.col(c).norm();
    if (!(norm > 0.0)) return false;
    scale(c) = 1.0 / norm;
  }
  jac *= scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(jac.transpose() * jac);
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eigen.eigenvalues();  // ascending
  if (!(lambda(0) > kMinReciprocalCondition * lambda(p - 1))) return false;
  const Eigen::MatrixXd h_inv =
      eigen.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  // g_k = J_kᵀ r_k over the line's real and imaginary rows.
  const Eigen::MatrixXd g = jac.topRows(k).array().colwise() * r.head(k).array() +
                            jac.bottomRows(k).array().colwise() * r.tail(k).array();
  const frf::LineCorrelation corr =
      frf::line_correlation({r.data(), static_cast<std::size_t>(r.size())},
                            static_cast<double>(lines) / kBandwidthCapDivisor);
  out.length = corr.length;
  out.bandwidth = std::min(
      2 * corr.lag, static_cast<std::size_t>(static_cast<double>(lines) / kBandwidthCapDivisor));
  out.matrix = scale.asDiagonal() * (h_inv * middle(g, out.bandwidth) * h_inv) *
               scale.asDiagonal() * (n / (n - static_cast<double>(p)));
  return out.matrix.allFinite();
}

}  // namespace match::detail
