// SPDX-License-Identifier: GPL-3.0-or-later
// Periodic excitation (docs/MATH.md §6.3): the period read from the record, and the per-period
// FRF against FIR systems whose response is known exactly.
#include "frf/periodic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "estimate/fftw_r2c.hpp"
#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/metadata.hpp"
#include "test_signals.hpp"

namespace {

using frfkit::test::dtft;
using frfkit::test::fir;
using frfkit::test::white;

constexpr double kFs = 1000.0;
const std::vector<double> kFir = {0.5, 1.0, -0.3, 0.2};

/// An odd multisine of one period (2000 samples: lines every 0.5 Hz, odd bins in 1–100 Hz).
std::vector<double> odd_period() {
  frf::MultisineOptions o;
  o.f0_hz = 1.0;
  o.f1_hz = 100.0;
  o.duration_s = 2.0;
  o.odd_lines = true;
  return frf::multisine(o, kFs);
}

frf::PeriodicOptions periods_of(std::size_t samples) {
  frf::PeriodicOptions o;
  o.period_samples = samples;
  return o;
}

/// Periods of 2000 samples, `skip` of them skipped, lines in [f0, f1] Hz.
frf::PeriodicOptions band(std::optional<std::size_t> skip, double f0, double f1) {
  frf::PeriodicOptions o = periods_of(2000);
  o.skip_periods = skip;
  o.f0_hz = f0;
  o.f1_hz = f1;
  return o;
}

std::vector<double> plus(std::vector<double> x, const std::vector<double>& noise) {
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += noise[k];
  return x;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DetectPeriodTest, FindsTheRepetitionOfANoisyMultisineAndOfARepeatedSweep) {
  const std::vector<double> u = frf::repeat_periods(odd_period(), 5);
  const auto p = frf::detect_period(plus(u, white(u.size(), 3, 0.05)));
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->samples, 2000U);
  EXPECT_EQ(p->count, 5U);
  // The noise is not repeated: ρ ≈ var u / (var u + σ²) (measured 0.9723 against 0.9728).
  double power = 0.0;
  for (const double v : u) power += v * v / static_cast<double>(u.size());
  EXPECT_NEAR(p->correlation, power / (power + 0.05 * 0.05), 1e-3);

  frf::ChirpOptions c;
  c.sweep = frf::Sweep::log;
  c.f0_hz = 0.5;
  c.f1_hz = 30.0;
  c.duration_s = 7.3;  // 7300 samples: not a power of two or a multiple of the FFT's length
  const std::vector<double> sweeps = frf::repeat_periods(frf::chirp(c, kFs), 3);
  const auto q = frf::detect_period(sweeps);
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(q->samples, 7300U);
  EXPECT_EQ(q->count, 3U);
}

TEST(DetectPeriodTest, ASingleChirpWhiteNoiseAndShortRecordsHaveNone) {
  EXPECT_FALSE(frf::detect_period(frf::chirp({}, kFs)).has_value());
  EXPECT_FALSE(frf::detect_period(white(20000, 7)).has_value());
  EXPECT_FALSE(frf::detect_period(std::vector<double>(15, 1.0)).has_value());
  EXPECT_FALSE(frf::detect_period(std::vector<double>(1000, 2.0)).has_value());  // constant
  // A record holding one period and a half repeats nothing twice.
  std::vector<double> u = odd_period();
  u.insert(u.end(), u.begin(), u.begin() + 1000);
  EXPECT_FALSE(frf::detect_period(u).has_value());
}

// Noise-free, the per-period ratio is the FIR's DTFT on the excited (odd) lines only, with
// zero spread: the first period (the FIR's transient from rest) is skipped by default.
TEST(PeriodicFrfTest, IsExactOnTheExcitedLinesOnlyWithoutNoise) {
  const std::vector<double> u = frf::repeat_periods(odd_period(), 4);
  const std::vector<double> y = fir(kFir, u);
  const frf::Frf g = frf::periodic_frf(u, y, kFs, periods_of(2000));
  ASSERT_EQ(g.freq_hz.size(), 99U);  // the odd bins 3, 5, … 199 of 1–100 Hz (0.5 Hz apart)
  EXPECT_DOUBLE_EQ(g.freq_hz.front(), 1.5);
  EXPECT_DOUBLE_EQ(g.freq_hz.back(), 99.5);
  for (std::size_t i = 0; i < g.G.size(); ++i) {
    const std::complex<double> exact = dtft(kFir, g.freq_hz[i], kFs);
    EXPECT_LT(std::abs(g.G[i] - exact), 1e-12 * std::abs(exact)) << g.freq_hz[i];
    EXPECT_LT(g.std_re[i], 1e-12 * std::abs(exact));
    EXPECT_GT(g.coherence[i], 1.0 - 1e-12);
  }
  EXPECT_EQ(frf::find_meta(g.metadata, "estimator"), "periodic");
  EXPECT_EQ(frf::find_meta(g.metadata, "periods"), "3");
  EXPECT_EQ(frf::find_meta(g.metadata, "periods_skipped"), "1");
  EXPECT_EQ(frf::find_meta(g.metadata, "period_samples"), "2000");
}

/// |U(k)|² of one period at f [Hz], by the DFT sum.
double line_power(const std::vector<double>& period, double f) {
  std::complex<double> sum = 0.0;
  for (std::size_t n = 0; n < period.size(); ++n) {
    sum += period[n] * std::polar(1.0, -2.0 * std::numbers::pi * f / kFs * static_cast<double>(n));
  }
  return std::norm(sum);
}

// Output noise of variance σ² gives E|V(k)|² = L σ² on a line of an L-sample period, so the
// mean of P periods has var Ĝ = L σ² / (P |U(k)|²). Over 99 lines and 20 noise records, the
// variance stated from the spread between periods (2(P − 1) = 14 real degrees of freedom a
// line: standard error √(2/14)/√1980 = 0.85 %) averages to it, measured 1.006, and so does the
// estimates' actual scatter around the DTFT (2 degrees of freedom a line: 2.2 %), measured 0.973.
TEST(PeriodicFrfTest, ItsVarianceFromTheSpreadBetweenPeriodsMatchesTheNoise) {
  const std::vector<double> period = odd_period();
  const std::vector<double> u = frf::repeat_periods(period, 9);  // 8 used
  const std::vector<double> clean = fir(kFir, u);
  const double sigma = 0.05;
  double stated = 0.0;
  double actual = 0.0;
  double analytic = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const frf::Frf g =
        frf::periodic_frf(u, plus(clean, white(u.size(), seed, sigma)), kFs, periods_of(2000));
    ASSERT_EQ(g.freq_hz.size(), 99U);
    for (std::size_t i = 0; i < g.G.size(); ++i) {
      stated += 2.0 * g.std_re[i] * g.std_re[i];
      actual += std::norm(g.G[i] - dtft(kFir, g.freq_hz[i], kFs));
      analytic += 2000.0 * sigma * sigma / (8.0 * line_power(period, g.freq_hz[i]));
    }
  }
  EXPECT_NEAR(stated / analytic, 1.0, 0.015);
  EXPECT_NEAR(actual / analytic, 1.0, 0.05);
}

// A position drifting with a constant speed (a + b k on top of the periodic response) leaves the
// estimate exact: the drift is removed from the period means (docs/MATH.md §6.3).
TEST(PeriodicFrfTest, ALinearDriftOfTheOutputDoesNotBiasIt) {
  const std::vector<double> u = frf::repeat_periods(odd_period(), 4);
  std::vector<double> y = fir(kFir, u);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += 3.0 + 1e-3 * static_cast<double>(k);
  const frf::Frf g = frf::periodic_frf(u, y, kFs, periods_of(2000));
  for (std::size_t i = 0; i < g.G.size(); ++i) {
    const std::complex<double> exact = dtft(kFir, g.freq_hz[i], kFs);
    EXPECT_LT(std::abs(g.G[i] - exact), 1e-9 * std::abs(exact)) << g.freq_hz[i];
  }
}

TEST(PeriodicFrfTest, TheBandAndTheSkippedPeriodsAreTheCallersToChoose) {
  const std::vector<double> u = frf::repeat_periods(odd_period(), 3);
  const std::vector<double> y = fir(kFir, u);
  const frf::Frf g = frf::periodic_frf(u, y, kFs, band(0, 10.0, 20.0));
  EXPECT_EQ(frf::find_meta(g.metadata, "periods"), "3");
  ASSERT_EQ(g.freq_hz.size(), 10U);  // 10.5, 11.5, … 19.5 Hz
  EXPECT_DOUBLE_EQ(g.freq_hz.front(), 10.5);
  // Without skipping, the first period's transient from rest shows as spread.
  EXPECT_GT(g.std_re.front(), 0.0);
}

TEST(PeriodicFrfTest, RefusesWhatItCannotEstimate) {
  const std::vector<double> u = frf::repeat_periods(odd_period(), 3);
  const std::vector<double> y = fir(kFir, u);
  EXPECT_EQ(message_of([&] { (void)frf::periodic_frf(u, y, kFs, periods_of(4)); }),
            "period: must be at least 8 samples, got 4");
  EXPECT_EQ(message_of([&] { (void)frf::periodic_frf(u, y, kFs, periods_of(4000)); }),
            "period: needs at least 2 periods of 4000 samples after 0 skipped; the record holds 1");
  EXPECT_EQ(message_of([&] {
              (void)frf::periodic_frf(u, std::vector<double>(10, 0.0), kFs, periods_of(2000));
            }),
            "y: must have as many samples as the input");
  EXPECT_EQ(message_of([&] { (void)frf::periodic_frf(u, y, kFs, band(std::nullopt, 0.0, 500.0)); }),
            "--f1: must be below the Nyquist frequency 500 Hz, got 500");
  EXPECT_EQ(
      message_of([&] { (void)frf::periodic_frf(u, y, kFs, band(std::nullopt, 200.0, 300.0)); }),
      "u: excites no line in the band");
}

TEST(ExcitationTest, RepeatedPeriodsAndTheirMetadata) {
  EXPECT_EQ(frf::repeat_periods({1.0, 2.0}, 3), (std::vector<double>{1, 2, 1, 2, 1, 2}));
  EXPECT_EQ(message_of([] { (void)frf::repeat_periods({1.0}, 0); }),
            "--periods: must be between 1 and 10000, got 0");
  frf::Metadata m;
  frf::set_meta(m, "excitation",
                "multisine schroeder f0_hz=1 f1_hz=100 duration_s=2 lines=99 periods=4");
  EXPECT_EQ(frf::stated_period(m, 1000.0), 2000U);
  frf::set_meta(m, "excitation", "chirp linear f0_hz=1 f1_hz=100 duration_s=2");
  EXPECT_FALSE(frf::stated_period(m, 1000.0).has_value());
  frf::MultisineOptions o;
  o.f0_hz = 1.0;
  o.f1_hz = 3.0;
  o.duration_s = 2.0;
  o.odd_lines = true;
  EXPECT_EQ(frf::multisine_lines(o, 1000.0), (std::vector<std::size_t>{3, 5}));
}

}  // namespace

// The smallest 2^a 3^b 5^c ≥ n, as Python finds it by brute force:
// min(2**a * 3**b * 5**c for a in range(40) for b in range(26) for c in range(18)
//     if 2**a * 3**b * 5**c >= n)
TEST(FastFftLengthTest, IsTheSmallestFiveSmoothLengthAtLeastN) {
  const std::vector<std::pair<std::size_t, std::size_t>> cases{
      {1, 1}, {7, 8}, {11, 12}, {97, 100}, {120002, 121500}, {1000001, 1012500}};
  for (const auto& [n, length] : cases) {
    EXPECT_EQ(frf::detail::fast_fft_length(n), length) << "n = " << n;
  }
}
