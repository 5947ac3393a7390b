// SPDX-License-Identifier: GPL-3.0-or-later
// The excited band read from an input's own spectrum (docs/MATH.md §6.1).
#include "frf/excited_band.hpp"

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "frf/error.hpp"
#include "frf/excitation.hpp"

namespace {

constexpr double kFs = 1000.0;

std::vector<double> with_noise(std::vector<double> u, double rms, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, rms);
  for (double& v : u) v += noise(rng);
  return u;
}

TEST(ExcitedBand, ALinearChirpWithNoiseOutsideItsBandGivesItsBand) {
  // The 60 s 0.1–20 Hz chirp of the thesis logs, noise at 40 dB under its rms (0.35) everywhere.
  const std::vector<double> u = with_noise(frf::chirp({}, kFs), 0.35e-2, 7);
  const auto band = frf::excited_band(u, kFs, {});
  ASSERT_TRUE(band.has_value());
  const double df = kFs / static_cast<double>(u.size());  // 1/60 Hz
  // The fades (1 s each) spread the ends by a few lines; measured 0.0167 and 20.42 Hz.
  EXPECT_NEAR(band->lo_hz, 0.1, 6 * df);
  EXPECT_NEAR(band->hi_hz, 20.0, 30 * df);
  EXPECT_GT(band->fill, 0.95);
}

TEST(ExcitedBand, ARecordLongerThanOnePeriodogramIsReadInSegments) {
  // A 30 min 2–20 Hz chirp with 10 s fades (1.8e6 samples) is read as five Hann segments of
  // 2^20 samples overlapping by half (docs/MATH.md §6.1), on their grid of kFs / 2^20. The
  // band matches the whole record's periodogram, numpy's on the same samples (u written out):
  //   P = abs(rfft(u - u.mean()))**2 on lines 1 … (N−1)/2, excited P ≥ 0.01 × the 900th largest
  // → 1.97111 … 20.0294 Hz; the segments give 1.97124 … 20.0157 Hz.
  const std::vector<double> u = with_noise(
      frf::chirp({.f0_hz = 2.0, .f1_hz = 20.0, .duration_s = 1800.0, .fade_s = 10.0}, kFs), 0.35e-2,
      11);
  const auto band = frf::excited_band(u, kFs, {});
  ASSERT_TRUE(band.has_value());
  EXPECT_NEAR(band->lo_hz, 1.97111, 0.001);
  EXPECT_NEAR(band->hi_hz, 20.0294, 0.02);
  EXPECT_GT(band->fill, 0.999);
  const double df = kFs / static_cast<double>(std::size_t{1} << 20);
  EXPECT_NEAR(band->lo_hz / df, std::round(band->lo_hz / df), 1e-9);
}

TEST(ExcitedBand, WhiteNoiseExcitesTheWholeBand) {
  const std::vector<double> u = with_noise(std::vector<double>(20000, 0.0), 1.0, 3);
  const auto band = frf::excited_band(u, kFs, {});
  ASSERT_TRUE(band.has_value());
  const double df = kFs / static_cast<double>(u.size());
  EXPECT_LE(band->lo_hz, 5 * df);
  EXPECT_GE(band->hi_hz, kFs / 2 - 5 * df);
  // P/mean of white noise is exponential: the 20 dB threshold under the top 0.1 % (about
  // 6.9 times the mean) leaves out the lines below 0.069 of the mean, 6.7 % of them.
  EXPECT_NEAR(band->fill, 0.933, 0.01);
}

TEST(ExcitedBand, AMultisineOnEveryLineOfItsPeriodFillsItsBand) {
  // Four periods of a 10 s multisine 1–50 Hz: every 4th line of the 40 s record is excited.
  const std::vector<double> period =
      frf::multisine({.f0_hz = 1.0, .f1_hz = 50.0, .duration_s = 10.0}, kFs);
  std::vector<double> u;
  for (int k = 0; k < 4; ++k) u.insert(u.end(), period.begin(), period.end());
  const auto band = frf::excited_band(u, kFs, {});
  ASSERT_TRUE(band.has_value());
  EXPECT_DOUBLE_EQ(band->lo_hz, 1.0);
  EXPECT_DOUBLE_EQ(band->hi_hz, 50.0);
  EXPECT_NEAR(band->fill, 0.25, 0.01);
  EXPECT_EQ(band->lines, 491U);  // 1.0, 1.1, …, 50.0 Hz
}

TEST(ExcitedBand, AConstantOrShortRecordHasNone) {
  EXPECT_FALSE(frf::excited_band(std::vector<double>(1000, 2.5), kFs, {}).has_value());
  EXPECT_FALSE(frf::excited_band(std::vector<double>{1, 2, 3}, kFs, {}).has_value());
}

TEST(ExcitedBand, BadOptionsAndInputAreInputErrors) {
  const std::vector<double> u = frf::chirp({}, kFs);
  EXPECT_THROW(frf::excited_band(u, kFs, {.threshold_db = 0.0}), frf::InputError);
  EXPECT_THROW(frf::excited_band(u, 0.0, {}), frf::InputError);
  std::vector<double> bad = u;
  bad[10] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(frf::excited_band(bad, kFs, {}), frf::InputError);
}

}  // namespace
