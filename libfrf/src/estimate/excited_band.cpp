// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/excited_band.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numeric>
#include <vector>

#include "fftw_r2c.hpp"
#include "frf/error.hpp"

namespace frf {

void ExcitedBandOptions::validate() const {
  if (!(threshold_db > 0.0 && threshold_db <= 120.0)) {
    throw InputError("", 0, "threshold_db",
                     "must be above 0 and at most 120 dB, got " + format_double(threshold_db));
  }
}

double excitation_level(std::span<const double> power, double threshold_db) {
  if (power.empty()) return 0.0;
  std::vector<double> sorted(power.begin(), power.end());
  const std::size_t rank = (sorted.size() + 999) / 1000;  // the ⌈K/1000⌉-th largest
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank - 1),
                   sorted.end(), std::greater<>());
  return sorted[rank - 1] * std::pow(10.0, -threshold_db / 10.0);
}

std::optional<ExcitedBand> excited_band(std::span<const double> u, double sample_rate_hz,
                                        const ExcitedBandOptions& options) {
  options.validate();
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    throw InputError("", 0, "--fs",
                     "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  if (u.size() < 8) return std::nullopt;
  const double mean = std::accumulate(u.begin(), u.end(), 0.0) / static_cast<double>(u.size());
  std::vector<double> record(u.begin(), u.end());
  for (double& v : record) {
    if (!std::isfinite(v)) throw InputError("", 0, "u", "must be finite");
    v -= mean;
  }
  const std::vector<std::complex<double>> U = detail::real_dft(record);
  // Lines 1 … K, strictly between DC and Nyquist.
  const std::size_t K = (record.size() - 1) / 2;
  std::vector<double> power(K);
  for (std::size_t k = 0; k < K; ++k) power[k] = std::norm(U[k + 1]);
  const double threshold = excitation_level(power, options.threshold_db);
  if (!(threshold > 0.0)) return std::nullopt;
  const auto excited = [&](double p) { return p >= threshold; };
  const auto first =
      static_cast<std::size_t>(std::find_if(power.begin(), power.end(), excited) - power.begin());
  const auto last = K - 1 -
                    static_cast<std::size_t>(std::find_if(power.rbegin(), power.rend(), excited) -
                                             power.rbegin());
  const auto lines = static_cast<std::size_t>(
      std::count_if(power.begin() + static_cast<std::ptrdiff_t>(first),
                    power.begin() + static_cast<std::ptrdiff_t>(last) + 1, excited));
  const double df = sample_rate_hz / static_cast<double>(record.size());
  return ExcitedBand{.lo_hz = static_cast<double>(first + 1) * df,
                     .hi_hz = static_cast<double>(last + 1) * df,
                     .fill = static_cast<double>(lines) / static_cast<double>(last - first + 1),
                     .lines = lines};
}

}  // namespace frf
