// SPDX-License-Identifier: GPL-3.0-or-later
// The sampled-data FRF of a rational G(s) under a zero- or first-order hold, by partial fractions
// (docs/MATH.md §6).
#include <cmath>
#include <complex>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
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

/// The partial fractions of G(s)/s^q = N/(s^e P), P = D and e = q when d_m = 0, else
/// P = Q = sD + d_m N and e = q − 1 (Q(0) = d_m N(0) ≠ 0): the simple poles p_i ≠ 0 of P with
/// residues r_i = N(p_i)/(P'(p_i) p_i^e), and the terms c_j/s^j (j = 1 … e) at s = 0, c_j the
/// coefficient t_{e−j} of the Taylor series of N/P at 0.
struct Fractions {
  std::vector<Complex> poles, residues;
  std::vector<double> c;  ///< c[j − 1] = c_j
};

// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, then d_m
Fractions fractions(std::span<const double> n, std::span<const double> d, double d_m, int q) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  std::vector<double> p(d.begin(), d.end());
  int e = q;
  if (d_m > 0.0) {
    p.assign(d.size() + 1, 0.0);  // Q = s D + d_m N, of degree m + 1
    for (std::size_t j = 0; j < d.size(); ++j) {
      p[j + 1] += d[j];
      p[j] += d_m * n[j];
    }
    e = q - 1;
  }
  Fractions f;
  f.poles = polynomial_roots(p);
  for (const Complex pole : f.poles) {
    f.residues.push_back(horner(n, pole) / (horner_derivative(p, pole) * std::pow(pole, e)));
  }
  std::vector<double> t(static_cast<std::size_t>(e), 0.0);  // Taylor of N/P at 0
  for (std::size_t k = 0; k < t.size(); ++k) {
    double v = k < n.size() ? n[k] : 0.0;
    for (std::size_t i = 1; i <= k && i < p.size(); ++i) v -= p[i] * t[k - i];
    t[k] = v / p[0];
  }
  for (int j = 1; j <= e; ++j) f.c.push_back(t[static_cast<std::size_t>(e - j)]);
  return f;
}

/// Z{1/s^j} at z⁻¹ = x for the sample period T (j = 1 … 4): x^{j−1}-weighted Eulerian numbers,
/// T^{j−1} x A_j(x)/((j − 1)! (1 − x)^j), and 1/(1 − x) for j = 1.
Complex pole_at_zero(int j, Complex x, double period_s) {
  const Complex one_minus = 1.0 - x;
  switch (j) {
    case 1:
      return 1.0 / one_minus;
    case 2:
      return period_s * x / (one_minus * one_minus);
    case 3:
      return period_s * period_s * x * (1.0 + x) / (2.0 * std::pow(one_minus, 3));
    case 4:
      return std::pow(period_s, 3) * x * (1.0 + 4.0 * x + x * x) / (6.0 * std::pow(one_minus, 4));
    default:
      throw std::invalid_argument("pole_at_zero: order " + std::to_string(j) + " outside 1…4");
  }
}

}  // namespace

bool sampled_frf(std::span<const double> n, std::span<const double> d, double d_m,
                 const SampledForm& form, std::span<const double> omega, std::span<Complex> out) {
  const bool zoh = form.hold == frf::Hold::zoh;
  const double T = form.period_s;
  const int order = form.sensor_order;
  if (order < 0 || order > 2) {
    throw std::invalid_argument("sampled_frf: sensor order " + std::to_string(order) +
                                " outside 0…2");
  }
  const Fractions f = fractions(n, d, d_m, order + (zoh ? 1 : 2));
  std::vector<Complex> decay(f.poles.size());
  for (std::size_t i = 0; i < f.poles.size(); ++i) decay[i] = std::exp(f.poles[i] * T);
  bool finite = true;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const Complex x = std::polar(1.0, -omega[k] * T);  // z⁻¹
    Complex sum = 0.0;
    for (std::size_t i = 0; i < f.poles.size(); ++i) sum += f.residues[i] / (1.0 - decay[i] * x);
    for (std::size_t j = 0; j < f.c.size(); ++j) {
      sum += f.c[j] * pole_at_zero(static_cast<int>(j) + 1, x, T);
    }
    // The hold: (1 − z⁻¹) for zoh, (1 − z⁻¹)²/(T z⁻¹) for foh; the sensor's conversion (jω)^r,
    // and for a zoh sensor the half-sample advance e^{jωT/2} (docs/MATH.md §6.5).
    const Complex one_minus = 1.0 - x;
    Complex v = zoh ? one_minus * sum : one_minus * one_minus / (T * x) * sum;
    if (order > 0) {
      v *= std::pow(Complex(0.0, omega[k]), order);
      if (zoh) v *= std::polar(1.0, 0.5 * omega[k] * T);
    }
    out[k] = v;
    finite = finite && std::isfinite(v.real()) && std::isfinite(v.imag());
  }
  return finite;
}

}  // namespace match::detail
