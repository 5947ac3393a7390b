// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/sensor.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "frf/error.hpp"

namespace frf {
namespace {

/// Fills `out` with standard normal samples: std::mt19937_64 (fully specified by the standard),
/// 53-bit uniforms from its top bits and the Marsaglia polar method, so the sequence does not
/// depend on the standard library (std::normal_distribution does).
void fill_standard_normal(std::span<double> out, std::uint64_t seed) {
  const std::size_t n = out.size();
  std::mt19937_64 generator(seed);
  const auto uniform = [&generator] {  // in [−1, 1)
    return 2.0 * std::ldexp(static_cast<double>(generator() >> 11), -53) - 1.0;
  };
  for (std::size_t k = 0; k < n; k += 2) {
    double v1 = 0.0;
    double v2 = 0.0;
    double s = 0.0;
    do {
      v1 = uniform();
      v2 = uniform();
      s = v1 * v1 + v2 * v2;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    out[k] = v1 * factor;
    if (k + 1 < n) out[k + 1] = v2 * factor;
  }
}

}  // namespace

double rms(std::span<const double> x) {
  if (x.empty()) return 0.0;
  double sum = 0.0;
  for (const double v : x) sum += v * v;
  return std::sqrt(sum / static_cast<double>(x.size()));
}

void add_noise(std::span<double> x, double snr_db, std::uint64_t seed) {
  if (!std::isfinite(snr_db)) {
    throw InputError("", 0, "snr_db", "must be finite, got " + format_double(snr_db));
  }
  const double signal_rms = rms(x);
  if (signal_rms == 0.0) return;
  std::vector<double> noise(x.size());
  fill_standard_normal(noise, seed);
  const double scale = signal_rms / std::pow(10.0, snr_db / 20.0) / rms(noise);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += scale * noise[k];
}

EncoderSignals encoder(std::span<const double> pos, long counts, double sample_rate_hz) {
  if (counts <= 0) {
    throw InputError("", 0, "--encoder-counts", "must be positive, got " + std::to_string(counts));
  }
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    throw InputError("", 0, "--fs",
                     "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  const double step = 2.0 * std::numbers::pi / static_cast<double>(counts);
  const std::size_t n = pos.size();
  std::vector<double> c(n);  // whole counts, exact in a double
  for (std::size_t k = 0; k < n; ++k) c[k] = std::round(pos[k] / step);

  EncoderSignals out{std::vector<double>(n), std::vector<double>(n, 0.0),
                     std::vector<double>(n, 0.0)};
  for (std::size_t k = 0; k < n; ++k) out.pos[k] = c[k] * step;
  if (n >= 2) {
    const double vel_scale = step * sample_rate_hz;  // rad/s per count/sample
    out.vel[0] = (c[1] - c[0]) * vel_scale;
    out.vel[n - 1] = (c[n - 1] - c[n - 2]) * vel_scale;
    for (std::size_t k = 1; k + 1 < n; ++k) out.vel[k] = (c[k + 1] - c[k - 1]) * (0.5 * vel_scale);
  }
  if (n >= 3) {
    const double acc_scale = step * sample_rate_hz * sample_rate_hz;  // rad/s² per count/sample²
    out.acc[0] = (c[2] - 2.0 * c[1] + c[0]) * acc_scale;
    out.acc[n - 1] = (c[n - 1] - 2.0 * c[n - 2] + c[n - 3]) * acc_scale;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      out.acc[k] = (c[k + 1] - 2.0 * c[k] + c[k - 1]) * acc_scale;
    }
  }
  return out;
}

}  // namespace frf
