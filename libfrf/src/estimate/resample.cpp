// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/resample.hpp"

#include <cmath>
#include <stdexcept>

#include "frf/error.hpp"

namespace frf {

TimeLog resample_to_mean_step(const TimeLog& log, ResampleReport* report) {
  const std::vector<double>& t = log.column("t");
  const std::size_t n = t.size();
  if (n < 2) throw std::invalid_argument("resample_to_mean_step: needs two samples");
  const double step = (t.back() - t.front()) / static_cast<double>(n - 1);
  ResampleReport rep;
  rep.step_s = step;
  TimeLog out;
  out.metadata = log.metadata;
  std::vector<double> grid(n);
  for (std::size_t k = 0; k < n; ++k) {
    grid[k] = t.front() + static_cast<double>(k) * step;
    const double jitter = std::abs(t[k] - grid[k]) / step;
    if (jitter > rep.worst_jitter) {
      rep.worst_jitter = jitter;
      rep.worst_row = k;
    }
  }
  grid.back() = t.back();
  for (std::size_t c = 0; c < log.names.size(); ++c) {
    if (log.names[c] == "t") {
      out.add_column("t", grid);
      continue;
    }
    const std::vector<double>& x = log.columns[c];
    std::vector<double> y(n);
    std::size_t j = 0;  // t[j] ≤ grid[k] < t[j+1]
    for (std::size_t k = 0; k < n; ++k) {
      while (j + 2 < n && t[j + 1] <= grid[k]) ++j;
      const double w = (grid[k] - t[j]) / (t[j + 1] - t[j]);
      y[k] = x[j] + w * (x[j + 1] - x[j]);
    }
    out.add_column(log.names[c], std::move(y));
  }
  out.set_meta("sample_rate_hz", format_double(1.0 / step));
  if (report != nullptr) *report = rep;
  return out;
}

}  // namespace frf
