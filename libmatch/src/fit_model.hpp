// SPDX-License-Identifier: GPL-3.0-or-later
// The residuals of the full-FRF fit (MATH.md §8), shared by the Ceres solve (fit.cpp) and the
// NLopt search (global_search.cpp). Private to libmatch: Ceres stays out of public headers.
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <ceres/jet.h>

#include "match/params.hpp"

namespace match::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The lines of the band with a non-zero weight: ω [rad/s], ln|Ĝ|, arg Ĝ, √w_k and, for the
/// sampled-data model, z⁻¹ = e^{−jωT}.
struct FitLines {
  std::vector<double> omega, log_mag, phase, sqrt_w;
  std::vector<std::complex<double>> z_inv;
  double period_s = 0.0;
  std::size_t size() const { return omega.size(); }
};

/// The polynomials N(s), D(s) of G = N/D (MATH.md §2, §3), coefficients of s⁰ first, from the
/// parameters θ in FORMATS.md §4's order.
template <ModelType M>
struct Model;

template <>
struct Model<ModelType::two_mass> {
  static constexpr int kParams = 4;  // J_m, J_g, k_g, d_g
  static constexpr int kDegree = 2;
  static constexpr std::array<const char*, kParams> kNames{"J_m", "J_g", "k_g", "d_g"};
  static constexpr std::array<int, 1> kDampings{3};
  template <class T>
  static void polynomials(const T* p, T* n, T* d) {
    const T& J_m = p[0];
    const T& J_g = p[1];
    const T& k_g = p[2];
    const T& d_g = p[3];
    const T J_tot = J_m + J_g;
    n[0] = k_g;
    n[1] = d_g;
    n[2] = J_g;
    d[0] = J_tot * k_g;
    d[1] = J_tot * d_g;
    d[2] = J_m * J_g;
  }
};

template <>
struct Model<ModelType::three_mass> {
  static constexpr int kParams = 7;  // J_m, J_g, J_l, k_g, k_l, d_g, d_l
  static constexpr int kDegree = 4;
  static constexpr std::array<const char*, kParams> kNames{"J_m", "J_g", "J_l", "k_g",
                                                           "k_l", "d_g", "d_l"};
  static constexpr std::array<int, 2> kDampings{5, 6};
  template <class T>
  static void polynomials(const T* p, T* n, T* d) {
    const T& J_m = p[0];
    const T& J_g = p[1];
    const T& J_l = p[2];
    const T& k_g = p[3];
    const T& k_l = p[4];
    const T& d_g = p[5];
    const T& d_l = p[6];
    const T J_tot = J_m + J_g + J_l;
    n[4] = J_g * J_l;
    n[3] = J_g * d_l + J_l * d_g + J_l * d_l;
    n[2] = J_g * k_l + J_l * k_g + J_l * k_l + d_g * d_l;
    n[1] = d_g * k_l + d_l * k_g;
    n[0] = k_g * k_l;
    d[4] = J_m * n[4];
    d[3] = J_g * J_l * d_g + J_m * n[3];
    d[2] = J_g * J_l * k_g + J_m * (J_g * k_l + J_l * k_g + J_l * k_l) + J_tot * d_g * d_l;
    d[1] = J_tot * n[1];
    d[0] = J_tot * n[0];
  }
};

/// The layout of the variables x: log θ (FORMATS.md §4's order), then, with extras, the dead
/// time T_d [s] and the motor friction d_m [N·m·s/rad] (both ≥ 0, not logged: 0 is allowed).
template <ModelType M, bool kExtras>
struct Layout {
  static constexpr int kParams = Model<M>::kParams;
  static constexpr int kSize = kParams + (kExtras ? 2 : 0);
  static constexpr int kDelay = kParams;
  static constexpr int kFriction = kParams + 1;
};

inline double scalar(double v) { return v; }
template <int N>
double scalar(const ceres::Jet<double, N>& v) {
  return v.a;
}

/// The multiple of 2π that moves a phase difference a into (−π, π]; 0 (no libm call) when
/// it is there already, as it is near a fit.
inline double wrap_shift(double a) {
  if (a > -std::numbers::pi && a <= std::numbers::pi) return 0.0;
  return std::remainder(a, kTwoPi) - a;
}

/// The weighted residuals r_k = √w_k (log G_θ(jω_k) − log Ĝ_k), real parts in r[0, K),
/// imaginary parts (wrapped into (−π, π]) in r[K, 2K), for the continuous model, with
/// G_θ = N/D (MATH.md §2, §3), times e^{−jωT_d} and with motor friction G = sN/(sD + d_m N)
/// (fit.hpp) when kExtras. Real and imaginary parts by hand: std::complex<Jet> is unreliable.
template <ModelType M, bool kExtras>
struct ContinuousResiduals {
  using L = Layout<M, kExtras>;
  const FitLines* lines;

  template <class T>
  bool operator()(const T* x, T* r) const {
    using std::atan2;
    using std::exp;
    using std::log;
    constexpr int m = Model<M>::kDegree;
    std::array<T, L::kParams> p;
    for (int i = 0; i < L::kParams; ++i) p[i] = exp(x[i]);
    std::array<T, m + 1> n;
    std::array<T, m + 1> d;
    Model<M>::polynomials(p.data(), n.data(), d.data());
    const std::size_t k = lines->size();
    for (std::size_t i = 0; i < k; ++i) {
      const double w = lines->omega[i];
      // P(jω) = Σ c_j (jω)^j: even powers real with signs + − +, odd powers imaginary.
      T nr = n[0];
      T ni = n[1] * w;
      T dr = d[0];
      T di = d[1] * w;
      double wj = w;
      for (int j = 2; j <= m; ++j) {
        wj *= w;
        const double sw = (j / 2) % 2 == 0 ? wj : -wj;
        if (j % 2 == 0) {
          nr += n[j] * sw;
          dr += d[j] * sw;
        } else {
          ni += n[j] * sw;
          di += d[j] * sw;
        }
      }
      T phase_shift(0.0);
      if constexpr (kExtras) {
        // sN / (sD + d_m N) with s = jω.
        const T& d_m = x[L::kFriction];
        const T snr = -w * ni;
        const T sni = w * nr;
        const T qr = -w * di + d_m * nr;
        const T qi = w * dr + d_m * ni;
        nr = snr;
        ni = sni;
        dr = qr;
        di = qi;
        phase_shift = w * x[L::kDelay];
      }
      // log(N/D): ½ ln(|N|²/|D|²) + j arg(N conj D).
      const T re = 0.5 * log((nr * nr + ni * ni) / (dr * dr + di * di)) - lines->log_mag[i];
      T im = atan2(ni * dr - nr * di, nr * dr + ni * di) - phase_shift - lines->phase[i];
      im += wrap_shift(scalar(im));
      r[i] = lines->sqrt_w[i] * re;
      r[i + k] = lines->sqrt_w[i] * im;
    }
    return true;
  }
};

/// Roots of Σ c_j s^j (coefficients of s⁰ first, c_0 ≠ 0, top coefficient ≠ 0): eigenvalues of
/// the companion matrix in s/ρ, ρ = |c_0/c_m|^{1/m}, then two Newton steps on the polynomial.
std::vector<std::complex<double>> polynomial_roots(std::span<const double> c);

/// The sampled-data FRF at z_k = e^{jω_k T} of G = sN/(sD + d_m N) (d_m = 0: G = N/D) with the
/// input held by a zero-order hold (MATH.md §6), by partial fractions:
/// G(s)/s = N(s)/Q(s) = Σ_i r_i/(s − p_i), Q = sD + d_m N (a pole at 0 when d_m = 0),
/// r_i = N(p_i)/Q'(p_i), G_zoh(z) = (1 − z⁻¹) Σ_i r_i/(1 − e^{p_i T} z⁻¹). Writes `out` (one
/// value per line); returns false when a value is not finite (repeated poles).
bool zoh_frf(std::span<const double> n, std::span<const double> d, double d_m, double period_s,
             std::span<const std::complex<double>> z_inv, std::span<std::complex<double>> out);

/// The residuals of ContinuousResiduals for the zero-order-hold sampled-data model (zoh_frf),
/// times e^{−jωT_d} with the delay extra. Double only (numeric derivatives).
template <ModelType M, bool kExtras>
struct ZohResiduals {
  using L = Layout<M, kExtras>;
  const FitLines* lines;

  bool operator()(const double* x, double* r) const {
    constexpr int m = Model<M>::kDegree;
    std::array<double, L::kParams> p;
    for (int i = 0; i < L::kParams; ++i) p[i] = std::exp(x[i]);
    std::array<double, m + 1> n;
    std::array<double, m + 1> d;
    Model<M>::polynomials(p.data(), n.data(), d.data());
    const double d_m = kExtras ? x[L::kFriction] : 0.0;
    const double delay = kExtras ? x[L::kDelay] : 0.0;
    const std::size_t k = lines->size();
    std::vector<std::complex<double>> g(k);
    if (!zoh_frf(n, d, d_m, lines->period_s, lines->z_inv, g)) return false;
    for (std::size_t i = 0; i < k; ++i) {
      const std::complex<double> e = std::log(g[i]);
      const double im = e.imag() - lines->omega[i] * delay - lines->phase[i];
      r[i] = lines->sqrt_w[i] * (e.real() - lines->log_mag[i]);
      r[i + k] = lines->sqrt_w[i] * (im + wrap_shift(im));
    }
    return true;
  }
};

/// The outcome of global_search.
struct SearchResult {
  bool converged = false;
  int evaluations = 0;  ///< objective evaluations, global and local stages together
  std::string message;
};

/// Bounded global minimisation of cost(x) over lower ≤ x ≤ upper (NLopt): GN_DIRECT_L, then
/// LN_BOBYQA polishing the better of its best point and the start `x` (MATH.md §8). `x` is the
/// start on entry and the solution on return. A cost that cannot be evaluated is +∞.
SearchResult global_search(const std::function<double(const double*)>& cost, std::vector<double>& x,
                           const std::vector<double>& lower, const std::vector<double>& upper);

}  // namespace match::detail
