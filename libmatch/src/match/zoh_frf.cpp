// SPDX-License-Identifier: GPL-3.0-or-later
// The zero-order-hold sampled-data FRF of a rational G(s) by partial fractions (docs/MATH.md §6).
#include <cmath>
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Eigenvalues>

#include "fit_model.hpp"

namespace match::detail {
namespace {

using Complex = std::complex<double>;

/// Σ c_j s^j by Horner.
Complex horner(std::span<const double> c, Complex s) {
  Complex v = 0.0;
  for (std::size_t j = c.size(); j-- > 0;) v = v * s + c[j];
  return v;
}

/// Σ j c_j s^{j−1}.
Complex horner_derivative(std::span<const double> c, Complex s) {
  Complex v = 0.0;
  for (std::size_t j = c.size(); j-- > 1;) v = v * s + static_cast<double>(j) * c[j];
  return v;
}

}  // namespace

std::vector<Complex> polynomial_roots(std::span<const double> c) {
  const auto m = static_cast<Eigen::Index>(c.size()) - 1;
  const double top = c.back();
  const double rho = std::pow(std::abs(c.front() / top), 1.0 / static_cast<double>(m));
  // In x = s/ρ the monic coefficients are c_j ρ^{j−m}/c_m: all O(1) for a chain's polynomials.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    companion(0, j) =
        -c[static_cast<std::size_t>(m - 1 - j)] * std::pow(rho, static_cast<double>(-1 - j)) / top;
    if (j + 1 < m) companion(j + 1, j) = 1.0;
  }
  const Eigen::VectorXcd x = Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
  std::vector<Complex> roots(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) {
    Complex s = rho * x(i);
    for (int step = 0; step < 2; ++step) {
      const Complex slope = horner_derivative(c, s);
      if (std::abs(slope) > 0.0) s -= horner(c, s) / slope;
    }
    roots[static_cast<std::size_t>(i)] = s;
  }
  return roots;
}

// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, d_m then the
// period T, as in §6's formula
bool zoh_frf(std::span<const double> n, std::span<const double> d, double d_m, double period_s,
             std::span<const Complex> z_inv, std::span<Complex> out) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  // Q = s D + d_m N, of degree m + 1.
  std::vector<double> q(d.size() + 1, 0.0);
  for (std::size_t j = 0; j < d.size(); ++j) {
    q[j + 1] += d[j];
    q[j] += d_m * n[j];
  }
  std::vector<Complex> poles;
  if (d_m > 0.0) {
    poles = polynomial_roots(q);
  } else {
    poles = polynomial_roots(d);
    poles.emplace_back(0.0);  // the rigid-body pole of G(s)/s
  }
  std::vector<Complex> residues(poles.size());
  std::vector<Complex> decay(poles.size());
  for (std::size_t i = 0; i < poles.size(); ++i) {
    residues[i] = horner(n, poles[i]) / horner_derivative(q, poles[i]);
    decay[i] = std::exp(poles[i] * period_s);
  }
  bool finite = true;
  for (std::size_t k = 0; k < z_inv.size(); ++k) {
    Complex sum = 0.0;
    for (std::size_t i = 0; i < poles.size(); ++i) sum += residues[i] / (1.0 - decay[i] * z_inv[k]);
    out[k] = (1.0 - z_inv[k]) * sum;
    finite = finite && std::isfinite(out[k].real()) && std::isfinite(out[k].imag());
  }
  return finite;
}

}  // namespace match::detail
