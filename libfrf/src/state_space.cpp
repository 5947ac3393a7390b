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
  const Eigen::MatrixXd E = M.exp();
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

// C (sI − A)⁻¹ b + D for one complex s and input vector b.
Eigen::VectorXcd resolvent_response(const Eigen::MatrixXd& A, const Eigen::VectorXcd& b,
                                    const Eigen::MatrixXd& C, const Eigen::VectorXd& D, Complex s) {
  Eigen::MatrixXcd sI_A = -A.cast<Complex>();
  sI_A.diagonal().array() += s;
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(b);
  return C.cast<Complex>() * x + D.cast<Complex>();
}

}  // namespace

Eigen::MatrixXcd frequency_response(const StateSpace& sys, std::span<const double> omega_rad_s) {
  sys.check_dimensions();
  Eigen::MatrixXcd G(sys.outputs(), static_cast<Eigen::Index>(omega_rad_s.size()));
  const Eigen::VectorXcd b = sys.B.cast<Complex>();
  for (std::size_t i = 0; i < omega_rad_s.size(); ++i) {
    G.col(static_cast<Eigen::Index>(i)) =
        resolvent_response(sys.A, b, sys.C, sys.D, Complex(0.0, omega_rad_s[i]));
  }
  return G;
}

Eigen::MatrixXcd frequency_response(const DiscreteStateSpace& sys,
                                    std::span<const double> omega_rad_s) {
  Eigen::MatrixXcd G(sys.C.rows(), static_cast<Eigen::Index>(omega_rad_s.size()));
  for (std::size_t i = 0; i < omega_rad_s.size(); ++i) {
    const Complex z = std::polar(1.0, omega_rad_s[i] * sys.period_s);
    const Eigen::VectorXcd b =
        sys.Gamma0.cast<Complex>() + (z - 1.0) * sys.Gamma1.cast<Complex>();
    G.col(static_cast<Eigen::Index>(i)) = resolvent_response(sys.Phi, b, sys.C, sys.D, z);
  }
  return G;
}

}  // namespace frf
