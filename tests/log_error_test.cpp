// SPDX-License-Identifier: GPL-3.0-or-later
// The fit's log error at its series thresholds (docs/MATH.md §8.2): at |a − b| = (a + b)/8 and
// |y| = x/8 exactly, and one ulp either side, where log_magnitude_error and phase_of switch
// between odd_series and libm, against long double evaluations.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>

#include "match/log_error.hpp"

namespace {

using match::detail::half_log_ratio;
using match::detail::log_magnitude_error;
using match::detail::near_ratio;
using match::detail::odd_series;
using match::detail::phase_of;
using match::detail::small_angle;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Measured against long double at |t| = 1/8 and one ulp either side: the series within 0.86 ulp,
// atan2 within 0.26 ulp, the magnitude's libm form ½ ln(a (1/den2)) − ln|Ĝ| within 2.26 ulps (it
// rounds 1/den2, the product, the logarithm and ln|Ĝ|).
constexpr double kSeriesUlps = 1.0;
constexpr double kAtan2Ulps = 1.0;
constexpr double kLogUlps = 3.0;

/// The spacing of doubles at |v|.
double ulp(double v) { return std::nextafter(std::abs(v), kInf) - std::abs(v); }

/// |got − exact| ≤ `ulps` units in the last place of `exact` (rounded to double).
void expect_within(double got, long double exact, double ulps) {
  const auto e = static_cast<double>(exact);
  EXPECT_NEAR(got, e, ulps * ulp(e));
}

/// ½ ln(num2/(den2 mag2)), in long double.
long double exact_log_error(double num2, double den2, double mag2) {
  return 0.5L * std::log(static_cast<long double>(num2) /
                         (static_cast<long double>(den2) * static_cast<long double>(mag2)));
}

TEST(LogError, SeriesMatchesClosedFormsAtTheBound) {
  // atan(1/8) and ±atanh(1/8) = ±½ ln(9/7), the series' worst case.
  expect_within(odd_series(0.125, 0.125 * 0.125), std::atan(0.125L), kSeriesUlps);
  expect_within(odd_series(0.125, -0.125 * 0.125), 0.5L * std::log(9.0L / 7.0L), kSeriesUlps);
  expect_within(odd_series(-0.125, -0.125 * 0.125), -0.5L * std::log(9.0L / 7.0L), kSeriesUlps);
}

/// log_magnitude_error one ulp of num2 nearer (series), at (series) and one ulp farther (libm)
/// than |num2 − b| = (num2 + b)/8, b = den2 mag2, against long double.
void expect_magnitude_around(double num2, double den2, double mag2) {
  const double b = den2 * mag2;
  const double log_mag = 0.5 * std::log(mag2);  // as the fit's lines hold ln|Ĝ|
  const double nearer = std::nextafter(num2, b);
  const double farther = std::nextafter(num2, num2 > b ? kInf : 0.0);
  ASSERT_TRUE(near_ratio(nearer, b));
  ASSERT_TRUE(near_ratio(num2, b));
  ASSERT_FALSE(near_ratio(farther, b));
  for (const double a : {nearer, num2}) {
    SCOPED_TRACE(a);
    expect_within(log_magnitude_error(a, den2, mag2, log_mag), exact_log_error(a, den2, mag2),
                  kSeriesUlps);
    expect_within(half_log_ratio(a, b), exact_log_error(a, den2, mag2), kSeriesUlps);
  }
  expect_within(log_magnitude_error(farther, den2, mag2, log_mag),
                exact_log_error(farther, den2, mag2), kLogUlps);
}

TEST(LogError, MagnitudeAtTheThreshold) {
  // a/b = 9/7 and 7/9: |a − b| = (a + b)/8 exactly; |Ĝ|² = 1 keeps ln|Ĝ| = 0 exact.
  expect_magnitude_around(9.0, 7.0, 1.0);
  expect_magnitude_around(7.0, 9.0, 1.0);
  // |Ĝ|² = 2.5, ln|Ĝ| rounded: a/b = 22.5/17.5 and 17.5/22.5.
  expect_magnitude_around(22.5, 7.0, 2.5);
  expect_magnitude_around(17.5, 9.0, 2.5);
}

TEST(LogError, PhaseAtTheThreshold) {
  // |y| = x/8 exactly, for a small and a large scale and both signs.
  for (const double x : {8.0, 8.0e6}) {
    for (const double sign : {1.0, -1.0}) {
      const double y = sign * x / 8.0;
      const double nearer = std::nextafter(y, 0.0);           // series
      const double farther = std::nextafter(y, sign * kInf);  // libm
      ASSERT_TRUE(small_angle(nearer, x));
      ASSERT_TRUE(small_angle(y, x));
      ASSERT_FALSE(small_angle(farther, x));
      for (const double v : {nearer, y, farther}) {
        SCOPED_TRACE(v);
        const long double exact =
            std::atan2(static_cast<long double>(v), static_cast<long double>(x));
        expect_within(phase_of(v, x), exact, v == farther ? kAtan2Ulps : kSeriesUlps);
      }
    }
  }
}

TEST(LogError, FarFromAFitIsLibm) {
  // A factor e² in magnitude, a right angle and a half turn in phase: far outside the series.
  expect_within(log_magnitude_error(std::exp(2.0), 1.0, 1.0, 0.0), 1.0L, kLogUlps);
  expect_within(phase_of(1.0, 0.0), std::acos(0.0L), kAtan2Ulps);
  expect_within(phase_of(0.0, -1.0), std::acos(-1.0L), kAtan2Ulps);
}

}  // namespace
