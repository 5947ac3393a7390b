// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <span>

namespace frf {

/// Options of excited_band.
struct ExcitedBandOptions {
  /// A DFT line is excited when its input power is within this many dB of the reference
  /// level (the input's strong lines, excited_band()); 20 dB by default.
  double threshold_db = 20.0;
  /// Throws InputError("", 0, "threshold_db", …) unless 0 < threshold_db ≤ 120.
  void validate() const;
};

/// The band an input record excites (docs/MATH.md §6.1).
struct ExcitedBand {
  double lo_hz = 0.0;  ///< the lowest excited DFT line
  double hi_hz = 0.0;  ///< the highest excited DFT line, below fs/2
  /// Excited lines over all lines in [lo_hz, hi_hz]: about 1 for a chirp or noise, the
  /// fraction of lines a multisine excites otherwise.
  double fill = 0.0;
  std::size_t lines = 0;  ///< the excited lines
};

/// The power above which a line of the periodogram `power` (its lines 0 < k < N/2) counts as
/// excited (docs/MATH.md §6.1): the ⌈K/1000⌉-th largest of its K values times
/// 10^(−threshold_db/10); 0 for an empty or all-zero one. Cost O(K).
double excitation_level(std::span<const double> power, double threshold_db);

/// The band that input `u` (sampled at `sample_rate_hz`) excites, read from its own spectrum,
/// for logs that do not state their excitation (docs/MATH.md §6.1): the periodogram
/// P(k) = |U(k)|² of the mean-free record on the lines 0 < k < N/2; the reference level is
/// its ⌈K/1000⌉-th largest value (K lines), so that a sweep over as little as 0.1 % of the
/// lines sets it and a single spike does not; a line is excited when P(k) is within
/// `threshold_db` of the reference, and the band runs from the lowest excited line to the
/// highest. nullopt for a record shorter than 8 samples or without a nonzero line. Throws
/// InputError for options out of range, a non-finite `sample_rate_hz` or sample. Cost: one
/// real FFT of the record. Thread safe.
///
/// ```cpp
/// const std::vector<double> u = frf::chirp({}, 1000.0);  // 0.1–20 Hz over 60 s
/// const std::optional<frf::ExcitedBand> band = frf::excited_band(u, 1000.0, {});
/// ```
std::optional<ExcitedBand> excited_band(std::span<const double> u, double sample_rate_hz,
                                        const ExcitedBandOptions& options);

}  // namespace frf
