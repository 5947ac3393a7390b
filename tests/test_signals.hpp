// SPDX-License-Identifier: GPL-3.0-or-later
// Test signals with closed-form responses: portable white noise, FIR filtering and its DTFT.
#pragma once

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <vector>

namespace frfkit::test {

/// splitmix64 with Box–Muller: a fixed, portable sequence for a given seed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  double normal() {
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    return r * std::cos(2.0 * std::numbers::pi * uniform());
  }

 private:
  std::uint64_t s_;
};

inline std::vector<double> white(std::size_t n, std::uint64_t seed, double sigma = 1.0) {
  Rng rng(seed);
  std::vector<double> x(n);
  for (double& v : x) v = sigma * rng.normal();
  return x;
}

/// y_k = Σ b_i u_{k−i}, with u_{k<0} = 0 (or, circular, u taken periodic in its length).
inline std::vector<double> fir(const std::vector<double>& b, const std::vector<double>& u,
                               bool circular = false) {
  const std::size_t n = u.size();
  std::vector<double> y(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (k >= i) {
        y[k] += b[i] * u[k - i];
      } else if (circular) {
        y[k] += b[i] * u[k + n - i];
      }
    }
  }
  return y;
}

/// The DTFT Σ b_i e^{−jωi} at f [Hz].
inline std::complex<double> dtft(const std::vector<double>& b, double f, double fs) {
  std::complex<double> h = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    h += b[i] * std::polar(1.0, -2.0 * std::numbers::pi * f / fs * static_cast<double>(i));
  }
  return h;
}

}  // namespace frfkit::test
