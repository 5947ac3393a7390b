// SPDX-License-Identifier: GPL-3.0-or-later
// The truth for features and matching tests: a chain's poles (the free chain's modes) and
// zeros (the modes with the motor held: the motor acceleration FRF is collocated), from the
// eigenvalues of M, K, D assembled here independently of chain.cpp (docs/MATH.md §2–§4).
#pragma once

#include <algorithm>
#include <complex>
#include <cstddef>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "frf/chain.hpp"

namespace frfkit::test {

/// A zero or pole as natural frequency |s| [rad/s] and damping ratio ζ = −Re s/|s|.
struct Truth {
  double omega, zeta;
};

// Eigenvalues with Im > 0 of [0 I; −M⁻¹K −M⁻¹D], as |s| and ζ, sorted.
inline std::vector<Truth> modes(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                const Eigen::MatrixXd& D) {
  const Eigen::Index n = M.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -M.inverse() * K;
  A.bottomRightCorner(n, n) = -M.inverse() * D;
  std::vector<Truth> out;
  const Eigen::VectorXcd ev = A.eigenvalues();
  for (const std::complex<double> s : ev) {
    if (s.imag() > 1e-6) out.push_back({std::abs(s), -s.real() / std::abs(s)});
  }
  std::sort(out.begin(), out.end(), [](Truth a, Truth b) { return a.omega < b.omega; });
  return out;
}

// Poles (the free chain's modes) and zeros (the modes with the motor held, since the FRF is
// collocated) of a chain.
inline void chain_pairs(const frf::Chain& c, std::vector<Truth>& zeros, std::vector<Truth>& poles) {
  const auto N = static_cast<Eigen::Index>(c.inertias.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd K = M;
  Eigen::MatrixXd D = M;
  for (Eigen::Index i = 0; i < N; ++i) M(i, i) = c.inertias[static_cast<std::size_t>(i)];
  // Spring i joins inertias i and i+1: K = Σ k_i e_i e_iᵀ with the incidence vector
  // e_i = u_i − u_{i+1} (a weighted graph Laplacian), not chain.cpp's entry-by-entry stamps.
  for (std::size_t i = 0; i + 1 < c.inertias.size(); ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(N);
    e(static_cast<Eigen::Index>(i)) = 1.0;
    e(static_cast<Eigen::Index>(i) + 1) = -1.0;
    K += c.stiffnesses[i] * e * e.transpose();
    D += c.dampings[i] * e * e.transpose();
  }
  poles = modes(M, K, D);
  zeros = modes(M.bottomRightCorner(N - 1, N - 1), K.bottomRightCorner(N - 1, N - 1),
                D.bottomRightCorner(N - 1, N - 1));
}

}  // namespace frfkit::test
