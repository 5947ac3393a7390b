// SPDX-License-Identifier: GPL-3.0-or-later
// The text and figures libfrf, libmatch and the apps share: numbers in messages (six significant
// digits; files keep the shortest round trip of frf::format_double), the FIELD: REASON failure of
// an option check, a band's text and slack, the coherence weight and the rms error figures
// (docs/MATH.md §8).
#pragma once

#include <cstddef>
#include <string>

namespace frf {

/// Relative slack at an FRF's first and last line: a band [lo, hi] holds the lines in
/// [lo (1 − kBandTolerance), hi (1 + kBandTolerance)].
inline constexpr double kBandTolerance = 1e-9;

/// docs/MATH.md §8: the weight γ²/(1 − min(γ², kMaxWeightCoherence)) stays finite at γ² = 1.
inline constexpr double kMaxWeightCoherence = 0.999;

/// `v` with six significant digits (printf's %g), the one rule for numbers in messages.
std::string num(double v);

/// "LO–HI Hz" with num's digits.
std::string band_text(double lo_hz, double hi_hz);

/// Throws InputError("", 0, field, reason): an option's or an input's check failed.
[[noreturn]] void fail(const std::string& field, const std::string& reason);

/// The line weight of coherence γ² (docs/MATH.md §8): γ²/(1 − min(γ², kMaxWeightCoherence)).
double coherence_weight(double coherence);

/// The rms error figures of n log errors e = log(G/Ĝ) (docs/MATH.md §8) from Σ Re(e)² and
/// Σ Im(e)².
struct RmsFigures {
  double log = 0.0;  ///< rms |e|
  double db = 0.0;   ///< rms magnitude error [dB]
  double deg = 0.0;  ///< rms phase error [deg]
};
RmsFigures rms_figures(double sum_re2, double sum_im2, std::size_t n);

}  // namespace frf
