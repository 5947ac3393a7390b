// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/excitation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "frf/error.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

/// The sweep law's phase φ(t) [rad], written out independently of the library (ChirpOptions).
double analytic_phase(const frf::ChirpOptions& o, double t) {
  const double period = o.duration_s;
  if (o.sweep == frf::Sweep::linear) {
    return 2.0 * kPi * (o.f0_hz * t + (o.f1_hz - o.f0_hz) * t * t / (2.0 * period));
  }
  const double r = o.f1_hz / o.f0_hz;
  return 2.0 * kPi * o.f0_hz * period * (std::pow(r, t / period) - 1.0) / std::log(r);
}

/// The sweep law's instantaneous frequency f(t) [Hz].
double analytic_frequency(const frf::ChirpOptions& o, double t) {
  const double x = t / o.duration_s;
  if (o.sweep == frf::Sweep::linear) return o.f0_hz + (o.f1_hz - o.f0_hz) * x;
  return o.f0_hz * std::pow(o.f1_hz / o.f0_hz, x);
}

/// Times [s] where the record changes sign, by linear interpolation between samples.
std::vector<double> zero_crossings(const std::vector<double>& u, double fs) {
  std::vector<double> out;
  for (std::size_t k = 1; k + 1 < u.size(); ++k) {
    if ((u[k] < 0.0) != (u[k + 1] < 0.0)) {
      out.push_back((static_cast<double>(k) + u[k] / (u[k] - u[k + 1])) / fs);
    }
  }
  return out;
}

/// A plain DFT X_m = Σ u_n e^{−j2πmn/N} at bin m.
std::complex<double> dft_bin(const std::vector<double>& u, std::size_t m) {
  const std::size_t n = u.size();
  std::complex<double> sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double angle = -2.0 * kPi * static_cast<double>((m * k) % n) / static_cast<double>(n);
    sum += u[k] * std::complex<double>(std::cos(angle), std::sin(angle));
  }
  return sum;
}

/// `a − b` wrapped into (−π, π].
double wrap(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

std::string chirp_error(const frf::ChirpOptions& o, double fs) {
  try {
    o.validate(fs);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string multisine_error(const frf::MultisineOptions& o, double fs) {
  try {
    o.validate(fs);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

// ---------------------------------------------------------------------------------- sweep names

TEST(ExcitationSweep, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const frf::Sweep s : {frf::Sweep::linear, frf::Sweep::log}) {
    EXPECT_EQ(frf::sweep_from_string(frf::to_string(s)), s);
  }
  EXPECT_EQ(frf::to_string(frf::Sweep::linear), "linear");
  EXPECT_EQ(frf::to_string(frf::Sweep::log), "log");
  EXPECT_FALSE(frf::sweep_from_string("logarithmic").has_value());
  EXPECT_FALSE(frf::sweep_from_string("").has_value());
}

// ----------------------------------------------------------------------------------------- chirp

TEST(Chirp, HasRoundDurationTimesSampleRateSamples) {
  frf::ChirpOptions o;
  EXPECT_EQ(frf::chirp(o, 1000.0).size(), 60000U);
  o.duration_s = 2.5;
  o.fade_s = 0.0;
  o.f0_hz = 1.0;
  o.f1_hz = 10.0;
  EXPECT_EQ(frf::chirp(o, 100.0).size(), 250U);
  o.duration_s = 0.0123;  // 12.3 samples at 1 kHz → 12
  EXPECT_EQ(frf::chirp(o, 1000.0).size(), 12U);
  o.duration_s = 0.0127;  // 12.7 → 13
  EXPECT_EQ(frf::chirp(o, 1000.0).size(), 13U);
}

// Consecutive zero crossings are half a cycle apart, so 1/(2Δt) is the mean instantaneous
// frequency over [t_i, t_i+1]. For a linear sweep that mean is exactly f at the midpoint.
// Linear interpolation puts a crossing within about (ωh)²/6 of a step of the true one (ωh ≤ 0.013
// here), i.e. a relative error in Δt below 1e-7; 1e-5 leaves a wide margin.
TEST(Chirp, LinearInstantaneousFrequencyFollowsTheSweepLaw) {
  frf::ChirpOptions o;
  o.sweep = frf::Sweep::linear;
  o.f0_hz = 0.5;
  o.f1_hz = 20.0;
  o.duration_s = 10.0;
  o.fade_s = 0.5;
  const double fs = 10000.0;
  const std::vector<double> crossings = zero_crossings(frf::chirp(o, fs), fs);
  ASSERT_GT(crossings.size(), 100U);
  for (const double target : {1.0, 3.0, 5.0, 7.0, 9.0}) {
    const auto it = std::lower_bound(crossings.begin(), crossings.end(), target);
    ASSERT_TRUE(it != crossings.end() && std::next(it) != crossings.end());
    const double mid = 0.5 * (*it + *std::next(it));
    const double measured = 0.5 / (*std::next(it) - *it);
    const double expected = analytic_frequency(o, mid);
    EXPECT_NEAR(measured / expected, 1.0, 1e-5) << "t = " << mid;
  }
}

// For f(t) = f0 r^(t/T) = f0 e^{κt} the mean over an interval Δ around m is f(m)·sinh(κΔ/2)/(κΔ/2)
// (about 0.3 % above f(m) at the 0.7 Hz end here); same interpolation margin as above.
TEST(Chirp, LogInstantaneousFrequencyFollowsTheSweepLaw) {
  frf::ChirpOptions o;
  o.sweep = frf::Sweep::log;
  o.f0_hz = 0.5;
  o.f1_hz = 20.0;
  o.duration_s = 10.0;
  o.fade_s = 0.5;
  const double fs = 10000.0;
  const double kappa = std::log(o.f1_hz / o.f0_hz) / o.duration_s;
  const std::vector<double> crossings = zero_crossings(frf::chirp(o, fs), fs);
  ASSERT_GT(crossings.size(), 50U);
  for (const double target : {1.0, 3.0, 5.0, 7.0, 9.0}) {
    const auto it = std::lower_bound(crossings.begin(), crossings.end(), target);
    ASSERT_TRUE(it != crossings.end() && std::next(it) != crossings.end());
    const double delta = *std::next(it) - *it;
    const double mid = 0.5 * (*it + *std::next(it));
    const double x = 0.5 * kappa * delta;
    const double expected = analytic_frequency(o, mid) * std::sinh(x) / x;
    EXPECT_NEAR(0.5 / delta / expected, 1.0, 1e-5) << "t = " << mid;
  }
}

TEST(Chirp, EqualsAmplitudeTimesSineOfAnalyticPhaseAwayFromTheFades) {
  for (const frf::Sweep sweep : {frf::Sweep::linear, frf::Sweep::log}) {
    frf::ChirpOptions o;
    o.sweep = sweep;
    o.f0_hz = 0.2;
    o.f1_hz = 40.0;
    o.duration_s = 20.0;
    o.amplitude = 0.7;
    o.fade_s = 2.0;
    const double fs = 500.0;
    const std::vector<double> u = frf::chirp(o, fs);
    std::size_t checked = 0;
    for (std::size_t k = 0; k < u.size(); ++k) {
      const double t = static_cast<double>(k) / fs;
      if (t < o.fade_s || t > o.duration_s - o.fade_s) continue;
      ASSERT_NEAR(u[k], o.amplitude * std::sin(analytic_phase(o, t)), 1e-9)
          << frf::to_string(sweep) << " k = " << k;
      ++checked;
    }
    EXPECT_EQ(checked, 8001U);  // t = 2 … 18 s inclusive at 500 Hz
  }
}

// Inside the fades u/(A sin φ) is the raised cosine ½(1 − cos(π t/fade)) going in and its mirror
// ½(1 − cos(π (T − t)/fade)) going out; checked where |sin φ| ≥ 0.1 so the ratio is well defined.
TEST(Chirp, FadesAreRaisedCosinesFromZero) {
  frf::ChirpOptions o;
  o.f0_hz = 1.0;
  o.f1_hz = 30.0;
  o.duration_s = 8.0;
  o.amplitude = 0.5;
  o.fade_s = 1.5;
  const double fs = 1000.0;
  const std::vector<double> u = frf::chirp(o, fs);
  EXPECT_EQ(u.front(), 0.0);
  std::size_t in = 0;
  std::size_t out = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    const double carrier = o.amplitude * std::sin(analytic_phase(o, t));
    if (std::abs(carrier) < 0.1 * o.amplitude) continue;
    if (t < o.fade_s) {
      EXPECT_NEAR(u[k] / carrier, 0.5 * (1.0 - std::cos(kPi * t / o.fade_s)), 1e-9) << "t = " << t;
      ++in;
    } else if (t > o.duration_s - o.fade_s) {
      EXPECT_NEAR(u[k] / carrier, 0.5 * (1.0 - std::cos(kPi * (o.duration_s - t) / o.fade_s)), 1e-9)
          << "t = " << t;
      ++out;
    }
  }
  EXPECT_GT(in, 1000U);
  EXPECT_GT(out, 1000U);
  // The envelope starts from 0: the first 1 % of the fade stays below ½(1 − cos(0.01π)) ≈ 2.5e-4.
  for (std::size_t k = 0; k < 15; ++k) EXPECT_LE(std::abs(u[k]), 2.5e-4 * o.amplitude);
}

TEST(Chirp, ZeroFadeIsThePlainSweep) {
  frf::ChirpOptions o;
  o.sweep = frf::Sweep::log;
  o.f0_hz = 2.0;
  o.f1_hz = 50.0;
  o.duration_s = 3.0;
  o.fade_s = 0.0;
  const double fs = 1000.0;
  const std::vector<double> u = frf::chirp(o, fs);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    ASSERT_NEAR(u[k], o.amplitude * std::sin(analytic_phase(o, t)), 1e-9) << "k = " << k;
  }
  // Unfaded to the end: the last 100 samples (five 50 Hz cycles of 20 samples) reach the full
  // amplitude to within the sampling of the crest, cos(π/20) ≈ 0.988.
  double tail_peak = 0.0;
  for (std::size_t k = u.size() - 100; k < u.size(); ++k) {
    tail_peak = std::max(tail_peak, std::abs(u[k]));
  }
  EXPECT_GE(tail_peak, 0.98 * o.amplitude);
}

TEST(Chirp, DescribeWritesTheLogMetadataOfFormatsSection1) {
  frf::ChirpOptions o;
  EXPECT_EQ(frf::describe(o),
            "chirp linear f0_hz=0.1 f1_hz=20 duration_s=60 amplitude_Nm=0.5 fade_s=1");
  o.sweep = frf::Sweep::log;
  o.f0_hz = 0.25;
  o.f1_hz = 123.5;
  o.duration_s = 30.0;
  o.amplitude = 1.0 / 3.0;
  o.fade_s = 0.0;
  EXPECT_EQ(frf::describe(o),
            "chirp log f0_hz=0.25 f1_hz=123.5 duration_s=30 amplitude_Nm=0.3333333333333333 "
            "fade_s=0");
}

// ------------------------------------------------------------------------------ chirp validation

TEST(ChirpValidation, DefaultsAreValidAtOneKilohertz) {
  EXPECT_EQ(chirp_error(frf::ChirpOptions{}, 1000.0), "no error");
}

TEST(ChirpValidation, EndFrequencyMustBeBelowNyquist) {
  frf::ChirpOptions o;
  o.f1_hz = 600.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f1: must be below the Nyquist frequency 500 Hz, got 600");
  o.f1_hz = 500.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f1: must be below the Nyquist frequency 500 Hz, got 500");
}

TEST(ChirpValidation, EndFrequencyMustBeAboveStartFrequency) {
  frf::ChirpOptions o;
  o.f1_hz = 0.05;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f1: must be above --f0 (0.1 Hz), got 0.05");
  o.f1_hz = 0.1;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f1: must be above --f0 (0.1 Hz), got 0.1");
}

TEST(ChirpValidation, StartFrequencyMustBePositiveForLogAndNonNegativeForLinear) {
  frf::ChirpOptions o;
  o.f0_hz = 0.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "no error");
  o.f0_hz = -1.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f0: must be non-negative, got -1");
  o.sweep = frf::Sweep::log;
  o.f0_hz = 0.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f0: must be positive for a log sweep, got 0");
}

TEST(ChirpValidation, DurationMustBePositiveAndSpanAFewSamples) {
  frf::ChirpOptions o;
  o.fade_s = 0.0;
  o.duration_s = 0.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--duration: must be positive, got 0");
  o.duration_s = -2.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--duration: must be positive, got -2");
  o.duration_s = 0.003;
  EXPECT_EQ(chirp_error(o, 1000.0),
            "--duration: must span at least 4 samples at --fs 1000 Hz, got 0.003");
  o.duration_s = 0.004;
  EXPECT_EQ(chirp_error(o, 1000.0), "no error");
  o.duration_s = 1234567.0;
  EXPECT_EQ(chirp_error(o, 1000.0),
            "--duration: must span at most 1000000000 samples at --fs 1000 Hz, got 1234567");
}

TEST(ChirpValidation, AmplitudeMustBePositive) {
  frf::ChirpOptions o;
  o.amplitude = 0.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "--amplitude: must be positive, got 0");
  o.amplitude = -0.5;
  EXPECT_EQ(chirp_error(o, 1000.0), "--amplitude: must be positive, got -0.5");
}

TEST(ChirpValidation, FadeMustFitInHalfTheDuration) {
  frf::ChirpOptions o;
  o.fade_s = 40.0;
  EXPECT_EQ(chirp_error(o, 1000.0),
            "--fade: must be between 0 and half of --duration (30 s), got 40");
  o.fade_s = -1.0;
  EXPECT_EQ(chirp_error(o, 1000.0),
            "--fade: must be between 0 and half of --duration (30 s), got -1");
  o.fade_s = 30.0;
  EXPECT_EQ(chirp_error(o, 1000.0), "no error");
}

TEST(ChirpValidation, SampleRateMustBePositive) {
  frf::ChirpOptions o;
  EXPECT_EQ(chirp_error(o, 0.0), "--fs: must be positive, got 0");
  EXPECT_EQ(chirp_error(o, -1000.0), "--fs: must be positive, got -1000");
}

TEST(ChirpValidation, EveryNumberMustBeFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(chirp_error(frf::ChirpOptions{}, inf), "--fs: must be finite, got inf");
  frf::ChirpOptions o;
  o.f0_hz = nan;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f0: must be finite, got nan");
  o = {};
  o.f1_hz = inf;
  EXPECT_EQ(chirp_error(o, 1000.0), "--f1: must be finite, got inf");
  o = {};
  o.duration_s = inf;
  EXPECT_EQ(chirp_error(o, 1000.0), "--duration: must be finite, got inf");
  o = {};
  o.amplitude = nan;
  EXPECT_EQ(chirp_error(o, 1000.0), "--amplitude: must be finite, got nan");
  o = {};
  o.fade_s = nan;
  EXPECT_EQ(chirp_error(o, 1000.0), "--fade: must be finite, got nan");
}

TEST(ChirpValidation, GeneratingValidatesFirst) {
  frf::ChirpOptions o;
  o.f1_hz = 600.0;
  try {
    (void)frf::chirp(o, 1000.0);
    ADD_FAILURE() << "chirp() accepted f1 above Nyquist";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--f1: must be below the Nyquist frequency 500 Hz, got 600");
    EXPECT_EQ(e.field(), "--f1");
  }
}

// ------------------------------------------------------------------------------------- multisine

// N = 200 samples at 100 Hz: bins 0.5 Hz apart, so [3.5, 12] Hz holds bins 7 … 24 with both edges
// exactly on a bin (and included).
frf::MultisineOptions small_multisine() {
  frf::MultisineOptions o;
  o.f0_hz = 3.5;
  o.f1_hz = 12.0;
  o.duration_s = 2.0;
  o.amplitude = 0.8;
  return o;
}

TEST(Multisine, LinesAreTheDftBinsInTheBandInclusive) {
  const frf::MultisineOptions o = small_multisine();
  std::vector<std::size_t> expected;
  for (std::size_t m = 7; m <= 24; ++m) expected.push_back(m);
  EXPECT_EQ(frf::multisine_lines(o, 100.0), expected);

  frf::MultisineOptions inside = o;
  inside.f0_hz = 3.6;   // bin 7 (3.5 Hz) now below the band
  inside.f1_hz = 11.9;  // bin 24 (12 Hz) now above it
  const std::vector<std::size_t> lines = frf::multisine_lines(inside, 100.0);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), 8U);
  EXPECT_EQ(lines.back(), 23U);

  // Decimal band edges that hit a bin only up to rounding (0.07·100 = 7.000000000000001,
  // 0.29·100 = 28.999999999999996 in doubles) still include that bin.
  frf::MultisineOptions decimal;
  decimal.f0_hz = 0.07;
  decimal.f1_hz = 0.29;
  decimal.duration_s = 100.0;  // 10000 samples at 100 Hz, bins 0.01 Hz apart
  const std::vector<std::size_t> decimal_lines = frf::multisine_lines(decimal, 100.0);
  ASSERT_FALSE(decimal_lines.empty());
  EXPECT_EQ(decimal_lines.front(), 7U);
  EXPECT_EQ(decimal_lines.back(), 29U);

  frf::MultisineOptions from_dc = o;
  from_dc.f0_hz = 0.0;  // the DC bin is never a line
  EXPECT_EQ(frf::multisine_lines(from_dc, 100.0).front(), 1U);
}

// Exactly N-periodic (whole cycles of each line in the record) means an N-point DFT has no leakage:
// every non-line bin is 0 to rounding.
TEST(Multisine, DftHasEqualMagnitudeOnExactlyTheLinesInTheBandAndNothingElse) {
  const frf::MultisineOptions o = small_multisine();
  const std::vector<double> u = frf::multisine(o, 100.0);
  ASSERT_EQ(u.size(), 200U);
  const double line_magnitude = std::abs(dft_bin(u, 7));
  ASSERT_GT(line_magnitude, 1.0);
  for (std::size_t m = 0; m <= u.size() / 2; ++m) {
    const double magnitude = std::abs(dft_bin(u, m));
    if (m >= 7 && m <= 24) {
      EXPECT_NEAR(magnitude / line_magnitude, 1.0, 1e-9) << "line " << m;
    } else {
      EXPECT_LE(magnitude / line_magnitude, 1e-9) << "bin " << m;
    }
  }
}

// X_{m_i} = c (N/2) e^{jφ_i} for u_n = c Σ cos(2π m_i n/N + φ_i).
TEST(Multisine, LinePhasesAreSchroeders) {
  const frf::MultisineOptions o = small_multisine();
  const std::vector<double> u = frf::multisine(o, 100.0);
  const double k_lines = 18.0;
  for (std::size_t i = 1; i <= 18; ++i) {
    const double schroeder = -kPi * static_cast<double>(i * (i - 1)) / k_lines;
    EXPECT_NEAR(wrap(std::arg(dft_bin(u, 6 + i)), schroeder), 0.0, 1e-9) << "line i = " << i;
  }
}

TEST(Multisine, MatchesTheSchroederSumSampleBySample) {
  const frf::MultisineOptions o = small_multisine();
  const std::vector<double> u = frf::multisine(o, 100.0);
  std::vector<double> sum(u.size(), 0.0);
  for (std::size_t n = 0; n < u.size(); ++n) {
    for (std::size_t i = 1; i <= 18; ++i) {
      const double m = static_cast<double>(6 + i);
      sum[n] += std::cos(2.0 * kPi * m * static_cast<double>(n) / 200.0 -
                         kPi * static_cast<double>(i * (i - 1)) / 18.0);
    }
  }
  double peak = 0.0;
  for (const double v : sum) peak = std::max(peak, std::abs(v));
  for (std::size_t n = 0; n < u.size(); ++n) {
    EXPECT_NEAR(u[n], o.amplitude * sum[n] / peak, 1e-12) << "n = " << n;
  }
}

TEST(Multisine, PeakEqualsTheAmplitudeExactly) {
  frf::MultisineOptions o = small_multisine();
  for (const double amplitude : {0.8, 1.0 / 3.0, 2.5}) {
    o.amplitude = amplitude;
    const std::vector<double> u = frf::multisine(o, 100.0);
    double peak = 0.0;
    for (const double v : u) peak = std::max(peak, std::abs(v));
    EXPECT_EQ(peak, amplitude);
  }
}

// Zero phases would give a crest factor √(2K) ≈ 28 for K = 400; Schroeder's stays near 1.7.
TEST(Multisine, CrestFactorStaysBelowTwoForHundredsOfLines) {
  frf::MultisineOptions o;
  o.f0_hz = 0.25;
  o.f1_hz = 100.0;
  o.duration_s = 4.0;
  o.amplitude = 1.0;
  const double fs = 1000.0;
  ASSERT_EQ(frf::multisine_lines(o, fs).size(), 400U);
  const std::vector<double> u = frf::multisine(o, fs);
  double sum = 0.0;
  for (const double v : u) sum += v * v;
  const double crest = o.amplitude / std::sqrt(sum / static_cast<double>(u.size()));
  EXPECT_LT(crest, 2.0);
  EXPECT_GT(crest, 1.0);
}

TEST(Multisine, DescribeCountsTheLines) {
  // 60000 samples at 1 kHz: bins 1/60 Hz apart, 0.1 … 20 Hz is bins 6 … 1200.
  const frf::MultisineOptions o;
  const std::vector<std::size_t> lines = frf::multisine_lines(o, 1000.0);
  ASSERT_EQ(lines.size(), 1195U);
  EXPECT_EQ(lines.front(), 6U);
  EXPECT_EQ(lines.back(), 1200U);
  EXPECT_EQ(frf::describe(o, 1000.0),
            "multisine schroeder f0_hz=0.1 f1_hz=20 duration_s=60 amplitude_Nm=0.5 lines=1195");
}

// -------------------------------------------------------------------------- multisine validation

TEST(MultisineValidation, RejectsABandWithoutADftLine) {
  frf::MultisineOptions o;
  o.f0_hz = 3.2;
  o.f1_hz = 3.8;
  o.duration_s = 1.0;
  EXPECT_EQ(multisine_error(o, 100.0),
            "--f1: no DFT line lies in [--f0, --f1] = [3.2, 3.8] Hz (line spacing fs/N = 1 Hz); "
            "widen the band or lengthen --duration");
  o.duration_s = 2.0;  // 0.5 Hz spacing puts 3.5 Hz in the band
  EXPECT_EQ(multisine_error(o, 100.0), "no error");
}

TEST(MultisineValidation, RejectsTheSameBadFlagsAsTheChirp) {
  frf::MultisineOptions o;
  EXPECT_EQ(multisine_error(o, 1000.0), "no error");
  EXPECT_EQ(multisine_error(o, 0.0), "--fs: must be positive, got 0");
  o.f1_hz = 500.0;
  EXPECT_EQ(multisine_error(o, 1000.0),
            "--f1: must be below the Nyquist frequency 500 Hz, got 500");
  o = {};
  o.f0_hz = 20.0;
  EXPECT_EQ(multisine_error(o, 1000.0), "--f1: must be above --f0 (20 Hz), got 20");
  o = {};
  o.f0_hz = -0.1;
  EXPECT_EQ(multisine_error(o, 1000.0), "--f0: must be non-negative, got -0.1");
  o = {};
  o.duration_s = 0.0;
  EXPECT_EQ(multisine_error(o, 1000.0), "--duration: must be positive, got 0");
  o = {};
  o.amplitude = -1.0;
  EXPECT_EQ(multisine_error(o, 1000.0), "--amplitude: must be positive, got -1");
}

TEST(MultisineValidation, GeneratingAndDescribingValidateFirst) {
  frf::MultisineOptions o;
  o.amplitude = 0.0;
  EXPECT_THROW((void)frf::multisine(o, 1000.0), frf::InputError);
  EXPECT_THROW((void)frf::multisine_lines(o, 1000.0), frf::InputError);
  EXPECT_THROW((void)frf::describe(o, 1000.0), frf::InputError);
}

}  // namespace
