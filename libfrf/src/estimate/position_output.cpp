// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/position_output.hpp"

#include <cmath>
#include <numbers>

namespace frf {

std::vector<double> second_difference(std::span<const double> x, double sample_rate_hz) {
  const std::size_t n = x.size();
  std::vector<double> a(n, 0.0);
  if (n < 3) return a;
  const double scale = sample_rate_hz * sample_rate_hz;
  for (std::size_t k = 1; k + 1 < n; ++k) a[k] = (x[k + 1] - 2.0 * x[k] + x[k - 1]) * scale;
  a[0] = a[1];
  a[n - 1] = a[n - 2];
  return a;
}

void undo_second_difference(Frf& frf, double sample_rate_hz) {
  for (std::size_t i = 0; i < frf.G.size(); ++i) {
    const double half = std::numbers::pi * frf.freq_hz[i] / sample_rate_hz;  // ωT/2
    const double factor = half * half / (std::sin(half) * std::sin(half));
    frf.G[i] *= factor;
    if (!frf.std_re.empty()) {
      frf.std_re[i] *= factor;
      frf.std_im[i] *= factor;
    }
  }
}

}  // namespace frf
