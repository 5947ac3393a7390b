// SPDX-License-Identifier: GPL-3.0-or-later
// The automatic analysis band: where an estimate's noise stays below the response
// (docs/MATH.md §7.1).
#include "frf/analysis_band.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include <gtest/gtest.h>

#include "match/params.hpp"

namespace {

// Fig 2.10's three-mass plant on 1200 lines 1/60 Hz apart from 0.1 Hz, with std `rel` of |G|
// per line (split over re and im), and a corrupted stretch [bad_lo, bad_hi] Hz where G jumps
// tenfold from line to line with std unchanged (a distortion the estimator's noise model does
// not see).
frf::Frf plant_frf(double rel, double bad_lo = 0.0, double bad_hi = 0.0) {
  const match::ThreeMassParams p{
      .J_m = 0.006, .J_g = 0.03, .J_l = 0.06, .k_g = 5, .k_l = 5, .d_g = 0.03, .d_l = 0.03};
  frf::Frf out;
  for (int k = 6; k < 1206; ++k) {
    const double f = k / 60.0;
    std::complex<double> g = p.motor_frf({0.0, 2.0 * std::numbers::pi * f});
    if (f >= bad_lo && f <= bad_hi) g *= (k % 2 == 0 ? 2.0 : 0.2);
    out.freq_hz.push_back(f);
    out.G.push_back(g);
    out.std_re.push_back(rel * std::abs(g) / std::numbers::sqrt2);
    out.std_im.push_back(rel * std::abs(g) / std::numbers::sqrt2);
  }
  return out;
}

TEST(AnalysisBand, AGoodEstimateKeepsItsWholeRangeNotchesIncluded) {
  // The anti-resonance at 0.962 Hz (ζ 0.018) drops |G| 25-fold; the level is the median within a
  // factor 1.5 around it, so the notch does not end the band.
  const frf::Frf frf = plant_frf(0.05);
  const frf::AnalysisBand band = frf::analysis_band(frf);
  EXPECT_EQ(band.lo_hz, frf.freq_hz.front());
  EXPECT_EQ(band.hi_hz, frf.freq_hz.back());
  EXPECT_EQ(band.reason.rfind("whole FRF: every line has noise at most 1 of the level", 0), 0U)
      << band.reason;
}

TEST(AnalysisBand, ALightlyDampedResonanceKeepsTheBandOpen) {
  // A two-mass plant with ζ about 0.005 at its 5 Hz resonance: the peak spans a few lines, where
  // neighbouring lines differ most, and is judged by its own height (measured: the bundled
  // beam_fem log, ζ 0.007, once ended its band at 3.1 Hz, just below its first resonance).
  const match::TwoMassParams p{.J_m = 0.006, .J_g = 0.03, .k_g = 5.0, .d_g = 0.0015};
  frf::Frf frf;
  for (int k = 6; k < 1206; ++k) {
    const double f = k / 60.0;
    const std::complex<double> g = p.motor_frf({0.0, 2.0 * std::numbers::pi * f});
    frf.freq_hz.push_back(f);
    frf.G.push_back(g);
    frf.std_re.push_back(0.01 * std::abs(g) / std::numbers::sqrt2);
    frf.std_im.push_back(0.01 * std::abs(g) / std::numbers::sqrt2);
  }
  const frf::AnalysisBand band = frf::analysis_band(frf);
  EXPECT_EQ(band.lo_hz, frf.freq_hz.front());
  EXPECT_EQ(band.hi_hz, frf.freq_hz.back());
}

TEST(AnalysisBand, ACorruptedTopEndsTheBandBelowIt) {
  const frf::Frf frf = plant_frf(0.01, 17.0, 30.0);
  const frf::AnalysisBand band = frf::analysis_band(frf);
  EXPECT_EQ(band.lo_hz, frf.freq_hz.front());
  // The running median (13 lines: w = 1200/200 = 6) turns at the stretch's start, 17 Hz.
  EXPECT_NEAR(band.hi_hz, 17.0, 7.0 / 60.0);
  EXPECT_EQ(band.reason.rfind("the widest run of lines with noise at most 1", 0), 0U)
      << band.reason;
}

TEST(AnalysisBand, NoiseAboveTheResponseEverywhereKeepsTheWholeRangeAndSaysSo) {
  // White output noise twice the largest |G|: above the response's level on every line.
  frf::Frf frf = plant_frf(0.0);
  double largest = 0.0;
  for (const auto& g : frf.G) largest = std::max(largest, std::abs(g));
  std::fill(frf.std_re.begin(), frf.std_re.end(), 2.0 * largest / std::numbers::sqrt2);
  std::fill(frf.std_im.begin(), frf.std_im.end(), 2.0 * largest / std::numbers::sqrt2);
  const frf::AnalysisBand band = frf::analysis_band(frf);
  EXPECT_EQ(band.lo_hz, frf.freq_hz.front());
  EXPECT_EQ(band.hi_hz, frf.freq_hz.back());
  EXPECT_EQ(band.reason.rfind("whole FRF: no run of lines has", 0), 0U) << band.reason;
}

TEST(AnalysisBand, AnFrfWithoutStdKeepsItsWholeRange) {
  frf::Frf frf = plant_frf(0.0, 17.0, 30.0);
  frf.std_re.clear();
  frf.std_im.clear();
  const frf::AnalysisBand band = frf::analysis_band(frf);
  EXPECT_EQ(band.hi_hz, frf.freq_hz.back());
  EXPECT_EQ(band.reason, "whole FRF: it carries no standard deviation");
}

}  // namespace
