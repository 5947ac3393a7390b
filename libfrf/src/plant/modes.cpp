// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/modes.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace frf {
namespace {

// The eigenvalues of M with Im s > 0 as modes, computed in balanced coordinates (D⁻¹ M D has
// the same eigenvalues and keeps the small ones accurate). A rigid body's double eigenvalue at 0
// is a Jordan block, which rounding splits into a pair of order √ε times the matrix's scale
// (1e-7 rad/s on the thesis's chains): below kRigidBody of the largest |s| is not a mode.
constexpr double kRigidBody = 1e-6;
std::vector<Mode> oscillatory_modes(const Eigen::MatrixXd& M) {
  const Eigen::VectorXd d = balancing_scales(M);
  const Eigen::MatrixXd balanced = d.cwiseInverse().asDiagonal() * M * d.asDiagonal();
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(balanced, false).eigenvalues();
  const double scale = std::max(1.0, ev.cwiseAbs().maxCoeff());
  std::vector<Mode> out;
  for (const std::complex<double> s : ev) {
    if (s.imag() > 1e-12 * scale && std::abs(s) > kRigidBody * scale) {
      out.push_back({std::abs(s), -s.real() / std::abs(s)});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Mode& a, const Mode& b) { return a.omega_rad_s < b.omega_rad_s; });
  return out;
}

}  // namespace

std::vector<Mode> poles(const StateSpace& sys) {
  sys.check_dimensions();
  return oscillatory_modes(sys.A);
}

std::vector<Mode> zeros(const StateSpace& sys, Eigen::Index row) {
  sys.check_dimensions();
  if (row < 0 || row >= sys.outputs()) throw std::invalid_argument("zeros: no such output row");
  const double d = sys.D(row);
  if (d == 0.0) throw std::invalid_argument("zeros: the output has no direct feed-through");
  return oscillatory_modes(sys.A - sys.B * sys.C.row(row) / d);
}

}  // namespace frf
