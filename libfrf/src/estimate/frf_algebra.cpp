// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/frf_algebra.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "frf/error.hpp"

namespace frf {

Frf average_records(const std::vector<Frf>& parts) {
  Frf out = parts.front();
  if (parts.size() == 1) return out;
  const bool weighted = !out.std_re.empty();
  for (std::size_t i = 0; i < out.freq_hz.size(); ++i) {
    std::complex<double> sum = 0.0;
    double wsum = 0.0;
    for (const Frf& p : parts) {
      if (p.freq_hz.size() != out.freq_hz.size()) {
        throw InputError("", 0, "LOG", "the logs of one experiment must have equal length");
      }
      const double var = weighted ? p.std_re[i] * p.std_re[i] + p.std_im[i] * p.std_im[i] : 1.0;
      const double w = var > 0.0 ? 1.0 / var : 1.0;
      sum += w * p.G[i];
      wsum += w;
    }
    out.G[i] = sum / wsum;
    if (weighted) {
      out.std_re[i] = out.std_im[i] = std::sqrt(0.5 / wsum);
    }
  }
  out.set_meta("records", std::to_string(parts.size()));
  return out;
}

void differentiate(Frf& frf, int times) {
  if (times <= 0) return;
  for (std::size_t i = 0; i < frf.G.size(); ++i) {
    const std::complex<double> jw(0.0, 2.0 * std::numbers::pi * frf.freq_hz[i]);
    std::complex<double> factor = 1.0;
    for (int k = 0; k < times; ++k) factor *= jw;
    frf.G[i] *= factor;
    if (!frf.std_re.empty()) {
      frf.std_re[i] *= std::abs(factor);
      frf.std_im[i] *= std::abs(factor);
    }
  }
}

void advance(Frf& frf, double seconds) {
  for (std::size_t i = 0; i < frf.G.size(); ++i) {
    frf.G[i] *= std::polar(1.0, 2.0 * std::numbers::pi * frf.freq_hz[i] * seconds);
  }
}

void keep_band(Frf& frf, double lo_hz, double hi_hz) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (!(frf.freq_hz[i] >= lo_hz && frf.freq_hz[i] <= hi_hz)) continue;
    frf.freq_hz[kept] = frf.freq_hz[i];
    frf.G[kept] = frf.G[i];
    if (!frf.coherence.empty()) frf.coherence[kept] = frf.coherence[i];
    if (!frf.std_re.empty()) {
      frf.std_re[kept] = frf.std_re[i];
      frf.std_im[kept] = frf.std_im[i];
    }
    ++kept;
  }
  frf.freq_hz.resize(kept);
  frf.G.resize(kept);
  if (!frf.coherence.empty()) frf.coherence.resize(kept);
  if (!frf.std_re.empty()) {
    frf.std_re.resize(kept);
    frf.std_im.resize(kept);
  }
}

}  // namespace frf
