// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/line_correlation.hpp"

#include <algorithm>
#include <cstddef>
#include <span>

namespace frf {

LineCorrelation line_correlation(std::span<const double> r, double cap) {
  const std::size_t k = r.size() / 2;
  const std::span<const double> re = r.first(k);
  const std::span<const double> im = r.subspan(k, k);
  const auto lagged = [&](std::size_t d) {
    double sum = 0.0;
    for (std::size_t i = 0; i + d < k; ++i) sum += re[i] * re[i + d] + im[i] * im[i + d];
    return sum;
  };
  const double r0 = lagged(0);
  LineCorrelation out;
  if (!(r0 > 0.0)) return out;
  cap = std::max(1.0, cap);
  for (out.lag = 1; out.lag < k && out.length < cap; ++out.lag) {
    const double rho = lagged(out.lag) / r0;
    if (rho <= 0.0) break;
    out.length += 2.0 * rho;
  }
  out.length = std::min(out.length, cap);
  return out;
}

}  // namespace frf
