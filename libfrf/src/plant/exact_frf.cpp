// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/exact_frf.hpp"

#include <cmath>
#include <numbers>

#include "frf/error.hpp"

namespace frf {

std::vector<double> log_spaced_hz(double f0_hz, double f1_hz, std::size_t points) {
  std::vector<double> freq(points);
  for (std::size_t i = 0; i < points; ++i) {
    freq[i] =
        f0_hz * std::pow(f1_hz / f0_hz, static_cast<double>(i) / static_cast<double>(points - 1));
  }
  return freq;
}

void ExactFrfOptions::validate() const {
  if (!(f0_hz > 0.0)) {
    throw InputError("", 0, "--f0", "must be positive, got " + format_double(f0_hz));
  }
  if (!(f1_hz > f0_hz) || !std::isfinite(f1_hz)) {
    throw InputError(
        "", 0, "--f1",
        "must be above --f0 (" + format_double(f0_hz) + " Hz), got " + format_double(f1_hz));
  }
  if (points < 2) throw InputError("", 0, "--points", "must be at least 2");
  const bool sampled = sample_rate_hz != 0.0;
  if (sampled && !(sample_rate_hz > 0.0 && std::isfinite(sample_rate_hz))) {
    throw InputError("", 0, "--fs", "must be positive");
  }
  if (sampled && !(f1_hz < sample_rate_hz / 2)) {
    throw InputError("", 0, "--f1",
                     "must be below the Nyquist frequency " + format_double(sample_rate_hz / 2) +
                         " Hz, got " + format_double(f1_hz));
  }
}

Frf exact_frf(const StateSpace& system, const ExactFrfOptions& o) {
  o.validate();
  Eigen::Index row = 0;
  while (kAllSignals[static_cast<std::size_t>(row)] != o.output) ++row;
  Frf out;
  out.freq_hz = log_spaced_hz(o.f0_hz, o.f1_hz, o.points);
  std::vector<double> omega(out.freq_hz.size());
  for (std::size_t i = 0; i < omega.size(); ++i) omega[i] = 2.0 * std::numbers::pi * out.freq_hz[i];
  const Eigen::MatrixXcd G =
      o.sample_rate_hz != 0.0
          ? frequency_response(discretise(system, 1.0 / o.sample_rate_hz, o.hold), omega)
          : frequency_response(system, omega);
  out.G.reserve(omega.size());
  for (Eigen::Index i = 0; i < G.cols(); ++i) out.G.push_back(G(row, i));
  return out;
}

}  // namespace frf
