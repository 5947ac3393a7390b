// SPDX-License-Identifier: GPL-3.0-or-later
// The fit's log error at one line, ½ ln(a/b) and arg(x + jy), by a series near a fit and by libm
// away from it (docs/MATH.md §8.2). Private to libmatch.
#pragma once

#include <cmath>
#include <numbers>

namespace match::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The series' range: |t| ≤ 1/8 in odd_series (docs/MATH.md §8.2).
inline constexpr double kSeriesBound = 0.125;

/// The multiple of 2π that moves a phase difference a into (−π, π]; 0 (no libm call) when
/// it is there already, as it is near a fit.
inline double wrap_shift(double a) {
  if (a > -std::numbers::pi && a <= std::numbers::pi) return 0.0;
  return std::remainder(a, kTwoPi) - a;
}

/// t Σ_{k=0}^{10} (−1)^k u^k/(2k + 1): atan t for u = t², atanh t for u = −t², to t²¹
/// (truncation below 1e-21 relative for |t| ≤ 1/8), in Estrin's scheme (pairs, then u², u⁴, u⁸):
/// a short dependency chain instead of Horner's ten.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): t and u = ±t² of the series (docs/MATH.md
// §8.2)
inline double odd_series(double t, double u) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const auto c = [](int k) { return (k % 2 == 0 ? 1.0 : -1.0) / (2.0 * k + 1.0); };
  const double u2 = u * u;
  const double u4 = u2 * u2;
  const double q0 = (c(0) + c(1) * u) + (c(2) + c(3) * u) * u2;
  const double q1 = (c(4) + c(5) * u) + (c(6) + c(7) * u) * u2;
  const double q2 = (c(8) + c(9) * u) + c(10) * u2;
  return t * ((q0 + q1 * u4) + q2 * (u4 * u4));
}

/// Whether atan_ratio(y, x) is atan2(y, x): |y| ≤ x/8 (a phase error near a fit).
inline bool small_angle(double y, double x) { return std::abs(y) <= kSeriesBound * x; }

/// atan2(y, x) for small_angle(y, x), by odd_series in t = y/x: a few ulps, and several times
/// faster than libm's atan2, which sets and restores the rounding mode on every call.
inline double atan_ratio(double y, double x) {
  const double t = y / x;
  return odd_series(t, t * t);
}

/// Whether a, b > 0 are close enough for half_log_ratio: |a − b| ≤ (a + b)/8, a/b within
/// [7/9, 9/7] (a magnitude error near a fit).
inline bool near_ratio(double a, double b) { return std::abs(a - b) <= kSeriesBound * (a + b); }

/// ½ ln(a/b) = atanh((a − b)/(a + b)) for near_ratio(a, b), by odd_series: the difference a − b
/// taken before any rounding of a/b, so the error is a few units of 1e-16 absolute however large
/// ln a and ln b are.
inline double half_log_ratio(double a, double b) {
  const double t = (a - b) / (a + b);
  return odd_series(t, -t * t);
}

/// arg(x + jy) = atan2(y, x): atan_ratio where small_angle, libm elsewhere.
inline double phase_of(double y, double x) {
  return small_angle(y, x) ? atan_ratio(y, x) : std::atan2(y, x);
}

/// The magnitude error ln|num/den| − ln|Ĝ| from num2 = |num|², den2 = |den|², mag2 = |Ĝ|² and
/// log_mag = ln|Ĝ|: half_log_ratio(num2, den2 mag2) where near_ratio, libm elsewhere.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): |num|², |den|², |Ĝ|², ln|Ĝ| in the ratio's
// order (docs/MATH.md §8.2)
inline double log_magnitude_error(double num2, double den2, double mag2, double log_mag) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const double b = den2 * mag2;
  if (near_ratio(num2, b)) return half_log_ratio(num2, b);
  return 0.5 * std::log(num2 * (1.0 / den2)) - log_mag;
}

}  // namespace match::detail
