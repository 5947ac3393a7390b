// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/analysis_band.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "common/text.hpp"

namespace frf {
namespace {

/// The largest noise-to-level ratio of a line in the band: beyond it the noise is as large as
/// the response, and the line carries nothing.
constexpr double kMaxNoiseToLevel = 1.0;
/// The level of |G| at a line: the median of |G| within this factor of the line's frequency,
/// either way, so that neither an anti-resonance's notch nor a resonance's peak sets it.
constexpr double kLevelSpan = 1.5;
/// Lines an FRF needs before the spread between neighbours measures noise rather than the
/// response's own curvature.
constexpr std::size_t kMinLinesForSpread = 100;

/// The running median of `x` over 2w + 1 values (fewer at the ends).
std::vector<double> running_median(const std::vector<double>& x, std::size_t w) {
  std::vector<double> out(x.size());
  std::vector<double> window;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t lo = i >= w ? i - w : 0;
    const std::size_t hi = std::min(x.size(), i + w + 1);
    window.assign(x.begin() + static_cast<std::ptrdiff_t>(lo),
                  x.begin() + static_cast<std::ptrdiff_t>(hi));
    const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
    std::nth_element(window.begin(), mid, window.end());
    out[i] = *mid;
  }
  return out;
}

/// The noise of each line over the level of |G| there, the larger of |G| and its median around
/// the line (kLevelSpan; so that a resonance's peak, where lines differ most, is judged by its
/// own height): the noise is the larger of the
/// estimate's own std √(std_re² + std_im²) and the spread between neighbouring lines,
/// |G(k+1) − 2 G(k) + G(k−1)| / √6 (the second difference of white noise has variance 6σ²; on
/// FRFs of kMinLinesForSpread lines or more), so that a distortion the estimator's noise model
/// misses (an encoder's quantisation, correlated with the signal) counts too.
std::vector<double> noise_to_level(const Frf& frf) {
  const std::size_t n = frf.freq_hz.size();
  std::vector<double> magnitude(n);
  // |Ĝ| less its noise, √max(|Ĝ|² − σ², 0): E|Ĝ|² = |G|² + σ², so where the noise is as large
  // as the response |Ĝ| itself would overstate the level and the band run on into noise.
  for (std::size_t i = 0; i < n; ++i) {
    const double var = frf.std_re[i] * frf.std_re[i] + frf.std_im[i] * frf.std_im[i];
    magnitude[i] = std::sqrt(std::max(std::norm(frf.G[i]) - var, 0.0));
  }
  std::vector<double> out(n);
  std::vector<double> window;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (frf.freq_hz[lo] * kLevelSpan < frf.freq_hz[i]) ++lo;
    while (hi + 1 < n && frf.freq_hz[hi + 1] <= frf.freq_hz[i] * kLevelSpan) ++hi;
    window.assign(magnitude.begin() + static_cast<std::ptrdiff_t>(lo),
                  magnitude.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
    const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
    std::nth_element(window.begin(), mid, window.end());
    const std::size_t k = std::clamp<std::size_t>(i, 1, n - 2);  // n ≥ 3 (check_frf)
    const double spread =
        n < kMinLinesForSpread
            ? 0.0
            : std::abs(frf.G[k + 1] - 2.0 * frf.G[k] + frf.G[k - 1]) / std::sqrt(6.0);
    out[i] =
        std::max(std::hypot(frf.std_re[i], frf.std_im[i]), spread) / std::max(magnitude[i], *mid);
  }
  return out;
}

}  // namespace

AnalysisBand analysis_band(const Frf& frf) {
  const double first = frf.freq_hz.front();
  const double last = frf.freq_hz.back();
  if (frf.std_re.empty()) return {first, last, "whole FRF: it carries no standard deviation"};
  const std::size_t w = std::max<std::size_t>(2, frf.freq_hz.size() / 200);
  const std::vector<double> ratio = running_median(noise_to_level(frf), w);
  const auto ok = [&](std::size_t i) { return ratio[i] <= kMaxNoiseToLevel; };
  // The widest run of qualifying lines, in octaves.
  double best = 0.0;
  std::size_t best_lo = 0, best_hi = 0;
  for (std::size_t i = 0; i < ratio.size(); ++i) {
    if (!ok(i)) continue;
    std::size_t j = i;
    while (j + 1 < ratio.size() && ok(j + 1)) ++j;
    const double octaves = std::log2(frf.freq_hz[j] / frf.freq_hz[i]);
    if (octaves > best) std::tie(best, best_lo, best_hi) = std::make_tuple(octaves, i, j);
    i = j;
  }
  const std::string rule = "noise at most " + num(kMaxNoiseToLevel) +
                           " of the level of |G| (running median over " +
                           std::to_string(2 * w + 1) + " lines)";
  if (!(best > 0.0)) return {first, last, "whole FRF: no run of lines has " + rule};
  if (best_lo == 0 && best_hi + 1 == ratio.size()) {
    return {first, last, "whole FRF: every line has " + rule};
  }
  return {frf.freq_hz[best_lo], frf.freq_hz[best_hi], "the widest run of lines with " + rule};
}

}  // namespace frf
