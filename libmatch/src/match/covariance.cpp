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
constexpr double kBandwidthCapDivisor = 10.0;  // b ≤ K/10

/// The Newey–West middle S = Σ_{|d| ≤ b} (1 − |d|/(b + 1)) Σ_k g_k g_{k+d}ᵀ of scores g (K × p),
/// as (1/(b + 1)) Σ_m s_m s_mᵀ over the sums s_m of g over the windows [m, m + b] (g taken as 0
/// outside its K rows, m = −b … K − 1): a pair of lines d apart shares b + 1 − |d| windows, so
/// the two are the same, in O(K p²) instead of O(K p² b).
Eigen::MatrixXd middle(const Eigen::MatrixXd& g, std::size_t bandwidth) {
  const auto k = g.rows();
  const auto b = static_cast<Eigen::Index>(bandwidth);
  Eigen::MatrixXd prefix = Eigen::MatrixXd::Zero(k + 1, g.cols());
  for (Eigen::Index i = 0; i < k; ++i) prefix.row(i + 1) = prefix.row(i) + g.row(i);
  Eigen::MatrixXd windows(k + b, g.cols());
  for (Eigen::Index m = -b; m < k; ++m) {
    windows.row(m + b) =
        prefix.row(std::min(m + b + 1, k)) - prefix.row(std::max<Eigen::Index>(m, 0));
  }
  return windows.transpose() * windows / static_cast<double>(b + 1);
}

}  // namespace

bool fit_covariance(const LineResiduals& residuals, const LineJacobian& jacobian,
                    std::vector<double> x, const std::vector<int>& free_index, std::size_t lines,
                    Eigen::MatrixXd& out) {
  const auto k = static_cast<Eigen::Index>(lines);
  const auto p = static_cast<Eigen::Index>(free_index.size());
  const double n = 2.0 * static_cast<double>(lines);
  if (!(n > static_cast<double>(p))) return false;
  Eigen::VectorXd r(2 * k);
  if (!residuals(x.data(), r.data()) || !r.allFinite()) return false;
  Eigen::MatrixXd all;
  if (!jacobian(x.data(), all) || !all.allFinite()) return false;
  Eigen::MatrixXd jac(2 * k, p);
  for (Eigen::Index c = 0; c < p; ++c)
    jac.col(c) = all.col(free_index[static_cast<std::size_t>(c)]);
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
  const std::size_t bandwidth = std::min(
      2 * corr.lag, static_cast<std::size_t>(static_cast<double>(lines) / kBandwidthCapDivisor));
  out = scale.asDiagonal() * (h_inv * middle(g, bandwidth) * h_inv) * scale.asDiagonal() *
        (n / (n - static_cast<double>(p)));
  return out.allFinite();
}

}  // namespace match::detail
