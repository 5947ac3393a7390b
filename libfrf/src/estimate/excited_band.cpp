// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/excited_band.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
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

namespace {

// The longest periodogram excited_band takes (docs/MATH.md §6.1): 2^20 samples, 17 min at 1 kHz
// with lines 1 mHz apart. A longer record is read in segments of this length, so that its cost
// stays one FFT's length of memory (a 1e7-sample record took 1.4 s of fresh pages otherwise).
constexpr std::size_t kLongestPeriodogram = std::size_t{1} << 20;

// The periodogram of the mean-free `u` on lines 1 … (L−1)/2 of segments of length L: the whole
// record when it is at most kLongestPeriodogram samples long, else the sum over Hann-windowed
// segments of that length overlapping by half, the first starting half a segment before the
// record and the last ending after it (zeros outside it), so that the windows over every sample
// sum to 1 and the record's ends weigh as much as its middle; the window keeps a segment cut
// mid-sweep from leaking into the unexcited lines. Throws InputError for a non-finite sample.
std::vector<double> periodogram(std::span<const double> u, std::size_t& length) {
  const std::size_t n = u.size();
  length = std::min(n, kLongestPeriodogram);
  const std::size_t hop = length / 2;
  const std::size_t segments = n == length ? 1 : (n + hop - 1) / hop + 1;
  const double mean = std::accumulate(u.begin(), u.end(), 0.0) / static_cast<double>(n);
  if (!std::isfinite(mean)) throw InputError("", 0, "u", "must be finite");
  std::vector<double> window(length, 1.0);
  if (segments > 1) {
    for (std::size_t i = 0; i < length; ++i) {
      window[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                       static_cast<double>(length));
    }
  }
  const detail::RealBuffer in = detail::real_buffer(length);
  const detail::ComplexBuffer out = detail::complex_buffer(length / 2 + 1);
  const detail::R2cPlan plan(length, in.get(), out.get(), FFTW_ESTIMATE);
  std::vector<double> power((length - 1) / 2, 0.0);
  for (std::size_t s = 0; s < segments; ++s) {
    // Sample i of the segment is u[s·hop + i − hop] (none before the record's start).
    const std::size_t offset = segments == 1 ? 0 : hop;
    for (std::size_t i = 0; i < length; ++i) {
      const std::size_t j = s * hop + i;
      in[i] = j >= offset && j - offset < n ? (u[j - offset] - mean) * window[i] : 0.0;
    }
    plan.execute(in.get(), out.get());
    for (std::size_t k = 0; k < power.size(); ++k) power[k] += std::norm(out[k + 1]);
  }
  return power;
}

}  // namespace

std::optional<ExcitedBand> excited_band(std::span<const double> u, double sample_rate_hz,
                                        const ExcitedBandOptions& options) {
  options.validate();
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    throw InputError("", 0, "--fs",
                     "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  if (u.size() < 8) return std::nullopt;
  std::size_t length = 0;
  const std::vector<double> power = periodogram(u, length);
  // Lines 1 … K, strictly between DC and Nyquist.
  const std::size_t K = power.size();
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
  const double df = sample_rate_hz / static_cast<double>(length);
  return ExcitedBand{.lo_hz = static_cast<double>(first + 1) * df,
                     .hi_hz = static_cast<double>(last + 1) * df,
                     .fill = static_cast<double>(lines) / static_cast<double>(last - first + 1),
                     .lines = lines};
}

}  // namespace frf
