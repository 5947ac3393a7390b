// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/state_space.hpp"

#include <stdexcept>

#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

namespace frf {

void StateSpace::check_dimensions() const {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.size() != n || C.cols() != n || D.size() != C.rows()) {
    throw std::invalid_argument("StateSpace: inconsistent dimensions of A, B, C, D");
  }
}

Eigen::VectorXd balancing_scales(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0;  // column i of B, off the diagonal
      double r = 0.0;  // row i of B, off the diagonal
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == i) continue;
        c += std::abs(A(j, i)) * d(i) / d(j);
        r += std::abs(A(i, j)) * d(j) / d(i);
      }
      if (c == 0.0 || r == 0.0) continue;
      const double sum = c + r;
      double f = 1.0;  // d_i ← f d_i scales column i by f and row i by 1/f
      while (c < r / 2.0) {
        f *= 2.0;
        c *= 4.0;
      }
      while (c >= r * 2.0) {
        f /= 2.0;
        c /= 4.0;
      }
      if ((c + r) / f < 0.95 * sum) {
        d(i) *= f;
        changed = true;
      }
    }
  }
  return d;
}

DiscreteStateSpace discretise(const StateSpace& sys, double period_s, Hold hold) {
  sys.check_dimensions();
  if (!(period_s > 0.0)) throw std::invalid_argument("discretise: period must be positive");
  const Eigen::Index n = sys.states();
  // exp([[A, B, 0], [0, 0, 1], [0, 0, 0]] T) = [[Φ, Γ0, Γb], [0, 1, T], [0, 0, 1]],
  // Γb = ∫_0^T e^{Aσ} (T − σ) dσ B (Van Loan's block exponential).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2, n + 2);
  M.topLeftCorner(n, n) = sys.A * period_s;
  M.block(0, n, n, 1) = sys.B * period_s;
  M(n, n + 1) = period_s;
  // Balanced, exp(M) = D exp(D⁻¹ M D) D⁻¹ needs far fewer squarings on a stiff chain
  // (‖AT‖ 1e4 → ~10), which keeps the rigid-body block exact to rounding.
  const Eigen::VectorXd scale = balancing_scales(M);
  const Eigen::MatrixXd Mb = scale.cwiseInverse().asDiagonal() * M * scale.asDiagonal();
  const Eigen::MatrixXd E =
      scale.asDiagonal() * Eigen::MatrixXd(Mb.exp()) * scale.cwiseInverse().asDiagonal();
  DiscreteStateSpace d;
  d.Phi = E.topLeftCorner(n, n);
  d.Gamma0 = E.block(0, n, n, 1);
  d.Gamma1 = hold == Hold::foh ? Eigen::VectorXd(E.block(0, n + 1, n, 1) / period_s)
                               : Eigen::VectorXd::Zero(n);
  d.C = sys.C;
  d.D = sys.D;
  d.period_s = period_s;
  d.hold = hold;
  return d;
}

namespace {

using Complex = std::complex<double>;

// C (sI − A)⁻¹ b + D for one complex s and input vector b, solved in balanced coordinates
// x = diag(d) x̃ (C D (sI − D⁻¹AD)⁻¹ D⁻¹ b), which keeps small responses accurate.
Eigen::VectorXcd resolvent_response(const Eigen::MatrixXd& A, const Eigen::VectorXd& d,
                                    const Eigen::VectorXcd& b, const Eigen::MatrixXd& C,
                                    const Eigen::VectorXd& D, Complex s) {
  Eigen::MatrixXcd sI_A = -(d.cwiseInverse().asDiagonal() * A * d.asDiagonal()).cast<Complex>();
  sI_A.diagonal().array() += s;
  const Eigen::VectorXcd x =
      sI_A.partialPivLu().solve(d.cwiseInverse().cast<Complex>().asDiagonal() * b);
  return (C * d.asDiagonal()).cast<Complex>() * x + D.cast<Complex>();
}

}  // namespace

Eigen::MatrixXcd frequency_response(const StateSpace& sys, std::span<const double> omega_rad_s) {
  sys.check_dimensions();
  Eigen::MatrixXcd G(sys.outputs(), static_cast<Eigen::Index>(omega_rad_s.size()));
  const Eigen::VectorXcd b = sys.B.cast<Complex>();
  const Eigen::VectorXd d = balancing_scales(sys.A);
  for (std::size_t i = 0; i < omega_rad_s.size(); ++i) {
    G.col(static_cast<Eigen::Index>(i)) =
        resolvent_response(sys.A, d, b, sys.C, sys.D, Complex(0.0, omega_rad_s[i]));
  }
  return G;
}

Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys,
                                    std::span<const double> omega_rad_s) {
  Eigen::MatrixXcd G(sys.C.rows(), static_cast<Eigen::Index>(omega_rad_s.size()));
  const Eigen::VectorXd d = balancing_scales(sys.Phi);
  for (std::size_t i = 0; i < omega_rad_s.size(); ++i) {
    const Complex z = std::polar(1.0, omega_rad_s[i] * sys.period_s);
    const Eigen::VectorXcd b = sys.Gamma0.cast<Complex>() + (z - 1.0) * sys.Gamma1.cast<Complex>();
    G.col(static_cast<Eigen::Index>(i)) = resolvent_response(sys.Phi, d, b, sys.C, sys.D, z);
  }
  return G;
}

}  // namespace frf
