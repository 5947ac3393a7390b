// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/sensor.hpp"

namespace frf {

std::vector<double> low_pass(std::span<const double> x, double cutoff_hz, double sample_rate_hz) {
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    fail("--fs", "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  if (!std::isfinite(cutoff_hz) || !(cutoff_hz > 0.0) || !(cutoff_hz < sample_rate_hz / 2.0)) {
    fail("--velocity-filter-hz",
         "must be positive and below fs/2 = " + format_double(sample_rate_hz / 2.0) + " Hz, got " +
             format_double(cutoff_hz));
  }
  // Bilinear transform prewarped at the cutoff, docs/MATH.md §6.4.
  const double gamma = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
  const double b = gamma / (1.0 + gamma);
  const double p = (1.0 - gamma) / (1.0 + gamma);
  std::vector<double> y(x.size());
  double y_prev = 0.0;
  double x_prev = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    y[k] = p * y_prev + b * (x[k] + x_prev);
    y_prev = y[k];
    x_prev = x[k];
  }
  return y;
}

}  // namespace frf
