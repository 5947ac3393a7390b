// SPDX-License-Identifier: GPL-3.0-or-later
// The sampled-data FRF of a rational G(s) under a zero- or first-order hold, by partial fractions
// (docs/MATH.md §6).
#include <cmath>
#include <complex>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "fit_model.hpp"
#include "frf/hold.hpp"

namespace match::detail {
namespace {

using Complex = std::complex<double>;

/// 1/z as z̄/|z|², without the library division's checks for infinities (z is finite here, and a
/// zero gives a non-finite value that the callers check).
Complex reciprocal(Complex z) { return std::conj(z) / std::norm(z); }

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
  std::vector<double> p;  ///< P's coefficients
  int e = 0;              ///< the order of the pole at s = 0
  std::vector<Complex> poles, residues;
  std::vector<double> t;  ///< the Taylor coefficients of N/P at 0, t_0 … t_{e−1}
  std::vector<double> c;  ///< c[j − 1] = c_j = t_{e−j}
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
  f.t.assign(static_cast<std::size_t>(e), 0.0);  // Taylor of N/P at 0
  for (std::size_t k = 0; k < f.t.size(); ++k) {
    double v = k < n.size() ? n[k] : 0.0;
    for (std::size_t i = 1; i <= k && i < p.size(); ++i) v -= p[i] * f.t[k - i];
    f.t[k] = v / p[0];
  }
  for (int j = 1; j <= e; ++j) f.c.push_back(f.t[static_cast<std::size_t>(e - j)]);
  f.p = std::move(p);
  f.e = e;
  return f;
}

/// Z{1/s^j} at z⁻¹ = x for the sample period T (j = 1 … 4): x^{j−1}-weighted Eulerian numbers,
/// T^{j−1} x A_j(x)/((j − 1)! (1 − x)^j), and 1/(1 − x) for j = 1.
Complex pole_at_zero(int j, Complex x, double period_s) {
  const Complex r = reciprocal(1.0 - x);
  switch (j) {
    case 1:
      return r;
    case 2:
      return period_s * x * r * r;
    case 3:
      return period_s * period_s * x * (1.0 + x) * (r * r * r) / 2.0;
    case 4:
      return std::pow(period_s, 3) * x * (1.0 + 4.0 * x + x * x) * ((r * r) * (r * r)) / 6.0;
    default:
      throw std::invalid_argument("pole_at_zero: order " + std::to_string(j) + " outside 1…4");
  }
}

/// The order q of the fractions of G/s^q for `form`: the sensor order plus 1 (zoh) or 2 (foh).
int fraction_order(const SampledForm& form) {
  const int order = form.sensor_order;
  if (order < 0 || order > 2) {
    throw std::invalid_argument("sampled_frf: sensor order " + std::to_string(order) +
                                " outside 0…2");
  }
  return order + (form.hold == frf::Hold::zoh ? 1 : 2);
}

/// The sampled-data FRF at z⁻¹ = x from the sum S of the fractions' z-transforms there: the
/// hold, (1 − z⁻¹) for zoh, (1 − z⁻¹)²/(T z⁻¹) for foh; the sensor's conversion (jω)^r, and for
/// a zoh sensor the half-sample advance e^{jωT/2} (docs/MATH.md §6.5).
Complex held(Complex sum, Complex x, double omega, const SampledForm& form) {
  const bool zoh = form.hold == frf::Hold::zoh;
  const double T = form.period_s;
  const Complex one_minus = 1.0 - x;
  Complex v = zoh ? one_minus * sum : one_minus * one_minus / (T * x) * sum;
  if (form.sensor_order > 0) {
    v *= std::pow(Complex(0.0, omega), form.sensor_order);
    if (zoh) v *= std::polar(1.0, 0.5 * omega * T);
  }
  return v;
}

bool finite(Complex v) { return std::isfinite(v.real()) && std::isfinite(v.imag()); }

/// Z{Σ c_j/s^j} at z⁻¹ = x.
Complex pole_at_zero_sum(const std::vector<double>& c, Complex x, double period_s) {
  Complex sum = 0.0;
  for (std::size_t j = 0; j < c.size(); ++j) {
    sum += c[j] * pole_at_zero(static_cast<int>(j) + 1, x, period_s);
  }
  return sum;
}

}  // namespace

bool sampled_frf(std::span<const double> n, std::span<const double> d, double d_m,
                 const SampledForm& form, std::span<const double> omega, std::span<Complex> out) {
  const double T = form.period_s;
  const Fractions f = fractions(n, d, d_m, fraction_order(form));
  std::vector<Complex> decay(f.poles.size());
  for (std::size_t i = 0; i < f.poles.size(); ++i) decay[i] = std::exp(f.poles[i] * T);
  bool all_finite = true;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const Complex x = std::polar(1.0, -omega[k] * T);  // z⁻¹
    Complex sum = pole_at_zero_sum(f.c, x, T);
    // As sampled_frf_log_derivatives sums them: the same residuals with and without a Jacobian.
    for (std::size_t i = 0; i < f.poles.size(); ++i) {
      sum += f.residues[i] * reciprocal(1.0 - decay[i] * x);
    }
    out[k] = held(sum, x, omega[k], form);
    all_finite = all_finite && finite(out[k]);
  }
  return all_finite;
}

namespace {

/// Σ_j a(j, l) s^j for each column l of a.
Eigen::RowVectorXcd horner_columns(const Eigen::MatrixXd& a, Complex s) {
  Eigen::RowVectorXcd v = Eigen::RowVectorXcd::Zero(a.cols());
  for (Eigen::Index j = a.rows(); j-- > 0;) v = v * s + a.row(j).cast<Complex>();
  return v;
}

/// Σ_j j a(j, l) s^{j−1} for each column l of a.
Eigen::RowVectorXcd horner_columns_derivative(const Eigen::MatrixXd& a, Complex s) {
  Eigen::RowVectorXcd v = Eigen::RowVectorXcd::Zero(a.cols());
  for (Eigen::Index j = a.rows(); j-- > 1;) {
    v = v * s + static_cast<double>(j) * a.row(j).cast<Complex>();
  }
  return v;
}

/// The derivatives of the fractions by the P variables: per pole i (rows) of the pole, its
/// residue and the terms at s = 0.
struct FractionDerivatives {
  Eigen::MatrixXcd pole, residue;
  Eigen::MatrixXd c;  ///< row j − 1: c_j
};

/// The derivatives of P's coefficients: D's, or Q = sD + d_m N's.
Eigen::MatrixXd polynomial_derivatives(std::span<const double> n, double d_m,
                                       const CoefficientDerivatives& dc, std::size_t size) {
  if (d_m <= 0.0) return dc.d;
  Eigen::MatrixXd dp = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(size), dc.d.cols());
  for (Eigen::Index j = 0; j < dc.d.rows(); ++j) {
    dp.row(j + 1) += dc.d.row(j);
    dp.row(j) += d_m * dc.n.row(j) + n[static_cast<std::size_t>(j)] * dc.d_m;
  }
  return dp;
}

// NOLINTBEGIN(bugprone-easily-swappable-parameters): N then D of docs/MATH.md §2–§3, then d_m
FractionDerivatives fraction_derivatives(std::span<const double> n, double d_m, const Fractions& f,
                                         const CoefficientDerivatives& dc) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const Eigen::MatrixXd dp = polynomial_derivatives(n, d_m, dc, f.p.size());
  const auto count = static_cast<Eigen::Index>(f.poles.size());
  FractionDerivatives out{Eigen::MatrixXcd(count, dc.n.cols()),
                          Eigen::MatrixXcd(count, dc.n.cols()), Eigen::MatrixXd()};
  std::vector<double> p2(f.p.size() > 1 ? f.p.size() - 1 : 1, 0.0);  // P'
  for (std::size_t j = 1; j < f.p.size(); ++j) p2[j - 1] = static_cast<double>(j) * f.p[j];
  for (Eigen::Index i = 0; i < count; ++i) {
    const Complex s = f.poles[static_cast<std::size_t>(i)];
    const Complex r = f.residues[static_cast<std::size_t>(i)];
    const Complex p1 = horner_derivative(f.p, s);
    const Eigen::RowVectorXcd dpole = -horner_columns(dp, s) / p1;  // P(p_i) = 0
    const Complex denominator = p1 * std::pow(s, f.e);
    // r_i = N(p_i)/(P'(p_i) p_i^e): each factor's change, the pole's move included.
    out.pole.row(i) = dpole;
    out.residue.row(i) =
        (horner_columns(dc.n, s) + horner_derivative(n, s) * dpole) / denominator -
        r * ((horner_columns_derivative(dp, s) + horner_derivative(p2, s) * dpole) / p1 +
             static_cast<double>(f.e) * dpole / s);
  }
  // The Taylor recurrence t_k = (n_k − Σ_{i≥1} p_i t_{k−i}) / p_0, differentiated.
  const auto e = static_cast<Eigen::Index>(f.t.size());
  Eigen::MatrixXd dt = Eigen::MatrixXd::Zero(e, dc.n.cols());
  for (Eigen::Index k = 0; k < e; ++k) {
    Eigen::RowVectorXd v =
        k < dc.n.rows() ? Eigen::RowVectorXd(dc.n.row(k)) : Eigen::RowVectorXd::Zero(dc.n.cols());
    v -= f.t[static_cast<std::size_t>(k)] * dp.row(0);
    for (Eigen::Index i = 1; i <= k && i < dp.rows(); ++i) {
      v -= dp.row(i) * f.t[static_cast<std::size_t>(k - i)] +
           f.p[static_cast<std::size_t>(i)] * dt.row(k - i);
    }
    dt.row(k) = v / f.p[0];
  }
  out.c = dt.colwise().reverse();  // c_j = t_{e−j}
  return out;
}

}  // namespace

bool sampled_frf_log_derivatives(std::span<const double> n, std::span<const double> d, double d_m,
                                 const CoefficientDerivatives& dc, const SampledForm& form,
                                 std::span<const double> omega, std::span<Complex> out,
                                 Eigen::MatrixXcd& d_log) {
  const double T = form.period_s;
  const Fractions f = fractions(n, d, d_m, fraction_order(form));
  const FractionDerivatives df = fraction_derivatives(n, d_m, f, dc);
  const auto poles = static_cast<Eigen::Index>(f.poles.size());
  Eigen::VectorXcd decay(poles);
  Eigen::VectorXcd residues(poles);
  for (Eigen::Index i = 0; i < poles; ++i) {
    decay(i) = std::exp(f.poles[static_cast<std::size_t>(i)] * T);
    residues(i) = f.residues[static_cast<std::size_t>(i)];
  }
  // Per pole, what multiplies 1/(1 − a_i x) and x/(1 − a_i x)², a_i = e^{p_i T}: dr_i and
  // r_i da_i = r_i T a_i dp_i. Per line those weights (rows of W and U) and the z-transforms of
  // the terms at s = 0 (Z), so that dS = W dr + U r da + Z dc is three products over all lines.
  const Eigen::MatrixXcd d_decay = (T * residues.cwiseProduct(decay)).asDiagonal() * df.pole;
  const auto lines = static_cast<Eigen::Index>(omega.size());
  Eigen::MatrixXcd W(lines, poles);
  Eigen::MatrixXcd U(lines, poles);
  Eigen::MatrixXd Z_re(lines, df.c.rows());
  Eigen::MatrixXd Z_im(lines, df.c.rows());
  Eigen::VectorXcd inverse_sum(lines);
  bool all_finite = true;
  for (Eigen::Index k = 0; k < lines; ++k) {
    const double w = omega[static_cast<std::size_t>(k)];
    const Complex x = std::polar(1.0, -w * T);  // z⁻¹
    Complex sum = 0.0;
    for (Eigen::Index j = 0; j < df.c.rows(); ++j) {
      const Complex z = pole_at_zero(static_cast<int>(j) + 1, x, T);
      sum += f.c[static_cast<std::size_t>(j)] * z;
      Z_re(k, j) = z.real();
      Z_im(k, j) = z.imag();
    }
    for (Eigen::Index i = 0; i < poles; ++i) {
      const Complex q = reciprocal(1.0 - decay(i) * x);
      W(k, i) = q;
      U(k, i) = x * q * q;
      sum += residues(i) * q;
    }
    inverse_sum(k) = reciprocal(sum);
    out[static_cast<std::size_t>(k)] = held(sum, x, w, form);
    all_finite = all_finite && finite(out[static_cast<std::size_t>(k)]);
  }
  d_log.noalias() = W * df.residue;
  d_log.noalias() += U * d_decay;
  d_log.real() += Z_re * df.c;
  d_log.imag() += Z_im * df.c;
  // d ln G = dS/S: the hold and the sensor do not depend on the variables.
  d_log = inverse_sum.asDiagonal() * d_log;
  all_finite = all_finite && d_log.allFinite();
  return all_finite;
}

}  // namespace match::detail
