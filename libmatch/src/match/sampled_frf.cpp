// SPDX-License-Identifier: GPL-3.0-or-later
// The sampled-data FRF of a rational G(s) under a zero- or first-order hold, by partial fractions
// (docs/MATH.md §6).
#include <cmath>
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Eigenvalues>

#include "fit_model.hpp"
#include "frf/hold.hpp"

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

namespace {

/// The partial fractions of G(s)/s = N/Q (zoh) or G(s)/s² = N/(sQ) (foh), Q = sD + d_m N:
/// simple poles p_i ≠ 0 with residues r_i, and the terms c₁/s + c₂/s² at s = 0.
struct Fractions {
  std::vector<Complex> poles, residues;
  double c1 = 0.0, c2 = 0.0;
};

// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, then d_m
Fractions fractions(std::span<const double> n, std::span<const double> d, double d_m,
                    frf::Hold hold) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  std::vector<double> q(d.size() + 1, 0.0);  // Q = s D + d_m N, of degree m + 1
  for (std::size_t j = 0; j < d.size(); ++j) {
    q[j + 1] += d[j];
    q[j] += d_m * n[j];
  }
  Fractions f;
  const bool foh = hold == frf::Hold::foh;
  if (d_m > 0.0) {
    f.poles = polynomial_roots(q);  // Q(0) = d_m N(0) ≠ 0
    for (const Complex p : f.poles) {
      f.residues.push_back(horner(n, p) / (horner_derivative(q, p) * (foh ? p : 1.0)));
    }
    if (foh) f.c1 = n[0] / q[0];  // N/(sQ) at its simple pole 0
    return f;
  }
  // Q = sD: N/(sD) has a simple pole at 0 (zoh), N/(s²D) a double one (foh).
  f.poles = polynomial_roots(d);
  for (const Complex p : f.poles) {
    f.residues.push_back(horner(n, p) / (horner_derivative(d, p) * (foh ? p * p : p)));
  }
  if (foh) {
    f.c2 = n[0] / d[0];                                  // G(0)
    f.c1 = (n[1] * d[0] - n[0] * d[1]) / (d[0] * d[0]);  // G'(0)
  } else {
    f.c1 = n[0] / d[0];
  }
  return f;
}

}  // namespace

// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, d_m then the
// period T, as in §6's formula
bool sampled_frf(std::span<const double> n, std::span<const double> d, double d_m, double period_s,
                 frf::Hold hold, std::span<const Complex> z_inv, std::span<Complex> out) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const Fractions f = fractions(n, d, d_m, hold);
  std::vector<Complex> decay(f.poles.size());
  for (std::size_t i = 0; i < f.poles.size(); ++i) decay[i] = std::exp(f.poles[i] * period_s);
  bool finite = true;
  for (std::size_t k = 0; k < z_inv.size(); ++k) {
    const Complex x = z_inv[k];
    Complex sum = 0.0;
    for (std::size_t i = 0; i < f.poles.size(); ++i) sum += f.residues[i] / (1.0 - decay[i] * x);
    // Z{1/(s − p)} = 1/(1 − e^{pT} z⁻¹), Z{1/s} = 1/(1 − z⁻¹), Z{1/s²} = T z⁻¹/(1 − z⁻¹)²; times
    // (1 − z⁻¹) for zoh, (1 − z⁻¹)²/(T z⁻¹) for foh.
    if (hold == frf::Hold::foh) {
      const Complex one_minus = 1.0 - x;
      out[k] = f.c2 + one_minus / (period_s * x) * (f.c1 + one_minus * sum);
    } else {
      out[k] = f.c1 + (1.0 - x) * sum;
    }
    finite = finite && std::isfinite(out[k].real()) && std::isfinite(out[k].imag());
  }
  return finite;
}

}  // namespace match::detail
