// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/sensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "frf/error.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

/// √(mean x²), written out here so the SNR checks do not lean on frf::rms.
double plain_rms(const std::vector<double>& x) {
  double sum = 0.0;
  for (const double v : x) sum += v * v;
  return std::sqrt(sum / static_cast<double>(x.size()));
}

std::vector<double> test_signal(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = 0.3 * std::sin(2.0 * kPi * 7.0 * static_cast<double>(k) / 1000.0) + 0.1;
  }
  return x;
}

/// What add_noise added: y − x.
std::vector<double> added_noise(const std::vector<double>& x, double snr_db, std::uint64_t seed) {
  std::vector<double> y = x;
  frf::add_noise(y, snr_db, seed);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] -= x[k];
  return y;
}

// ------------------------------------------------------------------------------------------- rms

TEST(SensorRms, IsTheRootMeanSquare) {
  EXPECT_DOUBLE_EQ(frf::rms(std::vector<double>{3.0, 4.0}), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(frf::rms(std::vector<double>{-2.0, -2.0, -2.0}), 2.0);
  EXPECT_EQ(frf::rms(std::vector<double>{}), 0.0);
}

// ----------------------------------------------------------------------------------------- noise

TEST(Noise, MeasuredSnrEqualsTheRequestedOne) {
  const std::vector<double> x = test_signal(4096);
  for (const double snr_db : {-10.0, 0.0, 20.0, 37.5, 80.0}) {
    const std::vector<double> noise = added_noise(x, snr_db, 7);
    const double ratio = plain_rms(x) / plain_rms(noise);
    EXPECT_NEAR(ratio / std::pow(10.0, snr_db / 20.0), 1.0, 1e-9) << "snr_db = " << snr_db;
  }
}

TEST(Noise, SameSeedGivesTheSameNoiseAndOtherSeedsOtherNoise) {
  const std::vector<double> x = test_signal(1000);
  const std::vector<double> a = added_noise(x, 20.0, 12345);
  EXPECT_EQ(added_noise(x, 20.0, 12345), a);
  const std::vector<double> b = added_noise(x, 20.0, 12346);
  std::size_t equal = 0;
  for (std::size_t k = 0; k < a.size(); ++k) equal += a[k] == b[k] ? 1 : 0;
  EXPECT_EQ(equal, 0U);
}

// Golden values from an independent Python implementation of the same recipe (MT19937-64 as in
// the C++ standard, u = 2·ldexp(g() >> 11, −53) − 1, Marsaglia polar, rescaled to rms 1):
//   g = MT64(42); z = polar_normals(g, 5); print([v / rms(z) for v in z])
// The generator and the arithmetic are fully specified, so these hold on every platform up to the
// last bits of libm's log.
TEST(Noise, FollowsTheSpecifiedPortableRecipe) {
  std::vector<double> x(5, 1.0);
  frf::add_noise(x, 0.0, 42);
  const std::vector<double> expected = {1.46306689449729, 0.7972087741513476, 0.4500373797174955,
                                        -0.6491929566936865, 1.2648748137576624};
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(x[k] - 1.0, expected[k], 1e-12) << k;
}

// On n = 1e5 samples of unit-rms noise the sample mean, skewness, excess kurtosis and lag-1
// autocorrelation of Gaussian white noise have standard errors √(1/n) = 0.0032, √(6/n) = 0.0077,
// √(24/n) = 0.015 and √(1/n); each is allowed 5 standard errors (a correct generator fails
// for about 1 seed in 10⁶; the seed is fixed, so the test is deterministic). A uniform generator
// (kurtosis 1.8) or a Laplace one (6) would fail by far.
TEST(Noise, IsZeroMeanWhiteAndGaussian) {
  const std::size_t n = 100000;
  const std::vector<double> noise = added_noise(std::vector<double>(n, 1.0), 0.0, 2024);
  const double count = static_cast<double>(n);
  double mean = 0.0;
  for (const double v : noise) mean += v;
  mean /= count;
  double m2 = 0.0;
  double m3 = 0.0;
  double m4 = 0.0;
  double lag1 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = noise[k] - mean;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
    if (k + 1 < n) lag1 += d * (noise[k + 1] - mean);
  }
  m2 /= count;
  m3 /= count;
  m4 /= count;
  lag1 /= count * m2;
  EXPECT_NEAR(plain_rms(noise), 1.0, 1e-12);
  EXPECT_NEAR(mean, 0.0, 5.0 * std::sqrt(1.0 / count));
  EXPECT_NEAR(m3 / std::pow(m2, 1.5), 0.0, 5.0 * std::sqrt(6.0 / count));
  EXPECT_NEAR(m4 / (m2 * m2), 3.0, 5.0 * std::sqrt(24.0 / count));
  EXPECT_NEAR(lag1, 0.0, 5.0 * std::sqrt(1.0 / count));
}

TEST(Noise, AllZeroOrEmptyRecordGetsNoNoise) {
  std::vector<double> zeros(64, 0.0);
  frf::add_noise(zeros, 10.0, 1);
  EXPECT_EQ(zeros, std::vector<double>(64, 0.0));
  std::vector<double> empty;
  frf::add_noise(empty, 10.0, 1);
  EXPECT_TRUE(empty.empty());
}

TEST(Noise, RejectsANonFiniteSnr) {
  std::vector<double> x(8, 1.0);
  try {
    frf::add_noise(x, std::numeric_limits<double>::quiet_NaN(), 1);
    ADD_FAILURE() << "add_noise accepted a NaN SNR";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "snr_db: must be finite, got nan");
  }
  EXPECT_EQ(x, std::vector<double>(8, 1.0));
}

// --------------------------------------------------------------------------------------- encoder

TEST(Encoder, QuantisesToWholeCountsWithinHalfACount) {
  const long counts = 4096;
  const double step = 2.0 * kPi / static_cast<double>(counts);
  std::vector<double> pos(5000);
  for (std::size_t k = 0; k < pos.size(); ++k) {
    pos[k] = 3.0 * std::sin(0.0137 * static_cast<double>(k)) - 0.4;
  }
  const frf::EncoderSignals e = frf::encoder(pos, counts, 1000.0);
  ASSERT_EQ(e.pos.size(), pos.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const double in_counts = e.pos[k] / step;
    EXPECT_NEAR(in_counts, std::round(in_counts), 1e-9) << "k = " << k;
    worst = std::max(worst, std::abs(e.pos[k] - pos[k]));
  }
  EXPECT_LE(worst, 0.5 * step * (1.0 + 1e-12));
  EXPECT_GT(worst, 0.45 * step);  // a dense sweep of angles meets nearly the worst case
}

// 3 counts per sample, 0.3 of a count off the grid: every quantised step is exactly 3 counts.
TEST(Encoder, ConstantVelocityRampGivesExactVelocityAndZeroAcceleration) {
  const long counts = 10000;
  const double fs = 2000.0;
  const double step = 2.0 * kPi / static_cast<double>(counts);
  std::vector<double> pos(400);
  for (std::size_t k = 0; k < pos.size(); ++k) {
    pos[k] = (3.0 * static_cast<double>(k) - 50.0 + 0.3) * step;
  }
  const frf::EncoderSignals e = frf::encoder(pos, counts, fs);
  for (std::size_t k = 0; k < pos.size(); ++k) {
    EXPECT_DOUBLE_EQ(e.vel[k], 3.0 * step * fs) << "k = " << k;
    EXPECT_EQ(e.acc[k], 0.0) << "k = " << k;
  }
}

// For x = A sin(ωt) the central differences are exactly v = Aω cos(ωt)·sin(ωh)/(ωh) and
// a = −Aω² sin(ωt)·(2 − 2cos ωh)/(ωh)²; a quantisation error |e| ≤ q/2 on each sample adds at
// most q/(2h) to v and 2q/h² to a. With 2³⁰ counts that noise is below 3e-6 rad/s and 0.012 rad/s²,
// far under the truncation terms (5e-3 rad/s, 0.08 rad/s²) this checks.
TEST(Encoder, SinusoidDerivativesAreThePredictedCentralDifferences) {
  const long counts = 1L << 30;
  const double fs = 1000.0;
  const double h = 1.0 / fs;
  const double q = 2.0 * kPi / static_cast<double>(counts);
  const double amp = 1.0;
  const double w = 2.0 * kPi * 5.0;
  std::vector<double> pos(2000);
  for (std::size_t k = 0; k < pos.size(); ++k)
    pos[k] = amp * std::sin(w * static_cast<double>(k) * h);
  const frf::EncoderSignals e = frf::encoder(pos, counts, fs);
  const double vel_factor = std::sin(w * h) / (w * h);
  const double acc_factor = (2.0 - 2.0 * std::cos(w * h)) / (w * h * w * h);
  double worst_truncation = 0.0;
  for (std::size_t k = 1; k + 1 < pos.size(); ++k) {
    const double t = static_cast<double>(k) * h;
    const double v_true = amp * w * std::cos(w * t);
    const double a_true = -amp * w * w * std::sin(w * t);
    EXPECT_NEAR(e.vel[k], v_true * vel_factor, q / (2.0 * h) + 1e-12) << "k = " << k;
    EXPECT_NEAR(e.acc[k], a_true * acc_factor, 2.0 * q / (h * h) + 1e-9) << "k = " << k;
    worst_truncation = std::max(worst_truncation, std::abs(e.vel[k] - v_true));
  }
  // The truncation error itself is there, Aω(1 − sin(ωh)/(ωh)) ≈ Aω(ωh)²/6 at the peaks.
  EXPECT_NEAR(worst_truncation, amp * w * (1.0 - vel_factor), 1e-4);
}

// A coarse encoder: the error against the true derivatives stays within truncation plus the
// quantisation bound, and the quantisation noise really is there (it exceeds a quarter of it).
TEST(Encoder, SinusoidDerivativesStayWithinTruncationPlusQuantisationError) {
  const long counts = 4096;
  const double fs = 1000.0;
  const double h = 1.0 / fs;
  const double q = 2.0 * kPi / static_cast<double>(counts);
  const double amp = 2.0;
  const double w = 2.0 * kPi * 3.0;
  std::vector<double> pos(3000);
  for (std::size_t k = 0; k < pos.size(); ++k)
    pos[k] = amp * std::sin(w * static_cast<double>(k) * h);
  const frf::EncoderSignals e = frf::encoder(pos, counts, fs);
  const double vel_bound = amp * w * (1.0 - std::sin(w * h) / (w * h)) + q / (2.0 * h);
  const double acc_bound =
      amp * w * w * std::abs(1.0 - (2.0 - 2.0 * std::cos(w * h)) / (w * h * w * h)) +
      2.0 * q / (h * h);
  double worst_vel = 0.0;
  for (std::size_t k = 1; k + 1 < pos.size(); ++k) {
    const double t = static_cast<double>(k) * h;
    const double vel_error = std::abs(e.vel[k] - amp * w * std::cos(w * t));
    const double acc_error = std::abs(e.acc[k] + amp * w * w * std::sin(w * t));
    EXPECT_LE(vel_error, vel_bound * (1.0 + 1e-9)) << "k = " << k;
    EXPECT_LE(acc_error, acc_bound * (1.0 + 1e-9)) << "k = " << k;
    worst_vel = std::max(worst_vel, vel_error);
  }
  EXPECT_GT(worst_vel, 0.25 * q / (2.0 * h));
}

// Counts c_k = k²: forward/backward first differences at the ends, the three-point second
// difference (2 counts per sample²) everywhere.
TEST(Encoder, EndsUseOneSidedDifferences) {
  const long counts = 1000;
  const double fs = 100.0;
  const double q = 2.0 * kPi / static_cast<double>(counts);
  const std::size_t n = 10;
  std::vector<double> pos(n);
  for (std::size_t k = 0; k < n; ++k) {
    pos[k] = (static_cast<double>(k * k) + 0.2) * q;
  }
  const frf::EncoderSignals e = frf::encoder(pos, counts, fs);
  EXPECT_DOUBLE_EQ(e.vel.front(), 1.0 * q * fs);  // c_1 − c_0
  EXPECT_DOUBLE_EQ(e.vel.back(), 17.0 * q * fs);  // c_9 − c_8 = 81 − 64
  EXPECT_DOUBLE_EQ(e.vel[4], 8.0 * q * fs);       // (c_5 − c_3)/2 = (25 − 9)/2
  for (std::size_t k = 0; k < n; ++k) EXPECT_DOUBLE_EQ(e.acc[k], 2.0 * q * fs * fs) << k;
}

TEST(Encoder, ShortRecordsGetZeroForDerivativesTheyCannotForm) {
  const double q = 2.0 * kPi / 100.0;
  EXPECT_TRUE(frf::encoder(std::vector<double>{}, 100, 1000.0).pos.empty());
  const frf::EncoderSignals one = frf::encoder(std::vector<double>{2.1 * q}, 100, 1000.0);
  EXPECT_DOUBLE_EQ(one.pos[0], 2.0 * q);
  EXPECT_EQ(one.vel, std::vector<double>{0.0});
  EXPECT_EQ(one.acc, std::vector<double>{0.0});
  const frf::EncoderSignals two = frf::encoder(std::vector<double>{0.0, 3.0 * q}, 100, 1000.0);
  EXPECT_DOUBLE_EQ(two.vel[0], 3.0 * q * 1000.0);
  EXPECT_DOUBLE_EQ(two.vel[1], 3.0 * q * 1000.0);
  EXPECT_EQ(two.acc, (std::vector<double>{0.0, 0.0}));
}

TEST(Encoder, RejectsNonPositiveCountsAndSampleRate) {
  const std::vector<double> pos = {0.0, 0.1, 0.2};
  try {
    (void)frf::encoder(pos, 0, 1000.0);
    ADD_FAILURE() << "encoder accepted 0 counts";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--encoder-counts: must be positive, got 0");
  }
  try {
    (void)frf::encoder(pos, 4096, -5.0);
    ADD_FAILURE() << "encoder accepted a negative sample rate";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--fs: must be finite and positive, got -5");
  }
}

// ------------------------------------------------------------------------------------ low pass

TEST(LowPass, ImpulseResponseIsTheBilinearFiltersClosedForm) {
  // γ = tan(π F/fs), b = γ/(1 + γ), p = (1 − γ)/(1 + γ): h_0 = b, h_k = b (1 + p) p^(k−1).
  const double gamma = std::tan(kPi * 30.0 / 1000.0);
  const double b = gamma / (1.0 + gamma), p = (1.0 - gamma) / (1.0 + gamma);
  std::vector<double> x(200, 0.0);
  x[0] = 1.0;
  const std::vector<double> h = frf::low_pass(x, 30.0, 1000.0);
  EXPECT_NEAR(h[0], b, 1e-16);
  for (std::size_t k = 1; k < h.size(); ++k) {
    EXPECT_NEAR(h[k], b * (1.0 + p) * std::pow(p, static_cast<double>(k - 1)), 1e-15) << k;
  }
}

TEST(LowPass, SteadyStateSineHasTheClosedFormGainAndPhase) {
  // H(e^{jωT}) = 1/(1 + j tan(ωT/2)/tan(π F/fs)): −3 dB and −45° at F exactly; measured by the
  // DFT of the last of 10 periods of a sine on a line of a 1000-sample period.
  const double fs = 1000.0, cutoff = 30.0;
  for (const double f : {3.0, 30.0, 90.0, 300.0}) {
    std::vector<double> x(10000);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(2.0 * kPi * f * k / fs);
    const std::vector<double> y = frf::low_pass(x, cutoff, fs);
    std::complex<double> X = 0.0, Y = 0.0;
    for (std::size_t k = 9000; k < 10000; ++k) {
      const std::complex<double> e = std::polar(1.0, -2.0 * kPi * f * k / fs);
      X += x[k] * e;
      Y += y[k] * e;
    }
    const std::complex<double> expected =
        1.0 /
        (1.0 + std::complex<double>(0.0, std::tan(kPi * f / fs) / std::tan(kPi * cutoff / fs)));
    EXPECT_NEAR(std::abs(Y / X - expected), 0.0, 1e-12) << f;
    if (f == cutoff) {
      EXPECT_NEAR(std::abs(Y / X), 1.0 / std::sqrt(2.0), 1e-12);
      EXPECT_NEAR(std::arg(Y / X), -kPi / 4.0, 1e-12);
    }
  }
}

TEST(LowPass, RejectsACutoffOutsideTheBand) {
  const std::vector<double> x(10, 1.0);
  try {
    frf::low_pass(x, 600.0, 1000.0);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--velocity-filter-hz: must be positive and below fs/2 = 500 Hz, got 600");
  }
  EXPECT_THROW(frf::low_pass(x, 0.0, 1000.0), frf::InputError);
  EXPECT_THROW(frf::low_pass(x, 10.0, 0.0), frf::InputError);
}

}  // namespace
