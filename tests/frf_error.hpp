// SPDX-License-Identifier: GPL-3.0-or-later
// The FRF error measure of docs/MATH.md §6 against a chain's exact sampled-data FRF.
#pragma once

#include <algorithm>
#include <complex>
#include <numbers>
#include <vector>

#include "frf/chain.hpp"
#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "frf/state_space.hpp"

namespace frfkit::test {

/// Median over the estimate's lines in [lo_hz, hi_hz] of |Ĝ − G|/|G|, G the acc_m row of the
/// chain's FRF discretised with `hold` at `fs`.
inline double median_error(const frf::Frf& est, const frf::Chain& chain, frf::Hold hold, double fs,
                           double lo_hz, double hi_hz) {
  constexpr Eigen::Index kAccM = 2;  // chain.hpp, kChainOutputs
  std::vector<double> omega;
  std::vector<std::complex<double>> g;
  for (std::size_t i = 0; i < est.freq_hz.size(); ++i) {
    if (est.freq_hz[i] >= lo_hz && est.freq_hz[i] <= hi_hz) {
      omega.push_back(2.0 * std::numbers::pi * est.freq_hz[i]);
      g.push_back(est.G[i]);
    }
  }
  const Eigen::MatrixXcd G = frf::frequency_response(
      frf::discretise(frf::physical_state_space(chain), 1.0 / fs, hold), omega);
  std::vector<double> err(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    const std::complex<double> truth = G(kAccM, static_cast<Eigen::Index>(i));
    err[i] = std::abs(g[i] - truth) / std::abs(truth);
  }
  const auto mid = err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2);
  std::nth_element(err.begin(), mid, err.end());
  return *mid;
}

}  // namespace frfkit::test
