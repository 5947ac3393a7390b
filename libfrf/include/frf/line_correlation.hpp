// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <span>

namespace frf {

/// How far the errors of neighbouring FRF lines are correlated (docs/MATH.md §7, §8.4): LPM
/// windows, Welch leakage and smoothing make estimates on nearby lines share data.
struct LineCorrelation {
  /// The integrated autocorrelation length L = 1 + 2 Σ_{1 ≤ d < lag} ρ(d), within [1, cap].
  double length = 1.0;
  /// The first lag d ≥ 1 with ρ(d) ≤ 0 (Geyer's initial positive sequence ends there), or the lag
  /// at which L reached the cap.
  std::size_t lag = 1;
};

/// The correlation along the lines of residuals r stacked as the K real parts, then the K
/// imaginary parts (2K values): ρ(d) = Σ_k (re_k re_{k+d} + im_k im_{k+d}) / Σ_k (re_k² + im_k²).
/// L = 1 and lag 1 for residuals that are all zero. O(K · lag).
LineCorrelation line_correlation(std::span<const double> r, double cap);

}  // namespace frf
