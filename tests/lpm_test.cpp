// SPDX-License-Identifier: GPL-3.0-or-later
// The local polynomial method (docs/MATH.md §6) on simulated chirp records, against the exact
// sampled-data FRF of the plant for the log's hold: accuracy noise-free and at 40 dB, the
// front padding, the per-line transient choice, the reported std, and bad input.
#include "frf/lpm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "common/text.hpp"
#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/lti_plant.hpp"
#include "frf/modes.hpp"
#include "frf/sensor.hpp"
#include "frf/state_space.hpp"
#include "frf/welch.hpp"
#include "thesis_chains.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFs = 1000.0;
constexpr Eigen::Index kAccM = 2;  // row of the chain state spaces

frf::Chain two_mass() { return frf::two_mass_chain(frfkit::test::kFig2_7); }
frf::Chain three_mass() { return frf::three_mass_chain(frfkit::test::kFig2_10); }

enum class Plant { two_mass, three_mass };

frf::Chain chain_of(Plant p) { return p == Plant::two_mass ? two_mass() : three_mass(); }

struct Record {
  std::vector<double> tau;
  std::vector<double> acc;
};

/// The 60 s chirp 0.1–20 Hz at 1 kHz (default fades) through the plant, noise-free.
Record simulate(Plant p, frf::Hold hold, frf::Sweep sweep) {
  frf::ChirpOptions chirp;
  chirp.sweep = sweep;
  chirp.f0_hz = 0.1;
  chirp.f1_hz = 20.0;
  chirp.duration_s = 60.0;
  Record r;
  r.tau = frf::chirp(chirp, kFs);
  r.acc.resize(r.tau.size());
  frf::LtiPlant plant(frf::decoupled_state_space(chain_of(p)), frf::kChainOutputs,
                      {.sample_rate_hz = kFs, .hold = hold});
  plant.step(r.tau, {.acc_m = r.acc});
  return r;
}

/// Simulated once per (plant, hold, sweep) and shared by the tests.
const Record& record(Plant p, frf::Hold hold, frf::Sweep sweep) {
  static std::map<std::tuple<Plant, frf::Hold, frf::Sweep>, Record> cache;
  const auto key = std::make_tuple(p, hold, sweep);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, simulate(p, hold, sweep)).first;
  return it->second;
}

/// acc_m over tau_m of the plant discretised with `hold` at z = e^{jωT} (docs/MATH.md §6).
std::vector<Complex> exact(Plant p, frf::Hold hold, const std::vector<double>& freq_hz) {
  std::vector<double> omega(freq_hz.size());
  std::transform(freq_hz.begin(), freq_hz.end(), omega.begin(),
                 [](double f) { return kTwoPi * f; });
  const Eigen::MatrixXcd G = frf::frequency_response(
      frf::discretise(frf::physical_state_space(chain_of(p)), 1.0 / kFs, hold), omega);
  std::vector<Complex> out(freq_hz.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = G(kAccM, static_cast<Eigen::Index>(i));
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// Median over the lines in [f_lo, f_hi] of |Ĝ − G| / |G| (docs/MATH.md §6).
double median_error(const std::vector<double>& freq_hz, const std::vector<Complex>& G, Plant p,
                    frf::Hold hold, double f_lo, double f_hi) {
  std::vector<double> f;
  std::vector<Complex> g;
  for (std::size_t i = 0; i < freq_hz.size(); ++i) {
    if (freq_hz[i] >= f_lo && freq_hz[i] <= f_hi) {
      f.push_back(freq_hz[i]);
      g.push_back(G[i]);
    }
  }
  const std::vector<Complex> truth = exact(p, hold, f);
  std::vector<double> err(f.size());
  for (std::size_t i = 0; i < f.size(); ++i)
    err[i] = std::abs(g[i] - truth[i]) / std::abs(truth[i]);
  return median(err);
}

double median_error(const frf::Frf& est, Plant p, frf::Hold hold, double f_lo, double f_hi) {
  return median_error(est.freq_hz, est.G, p, hold, f_lo, f_hi);
}

/// The single-record ratio of DFTs Y(k)/U(k) (rectangular window, docs/MATH.md §6) on the lines
/// k fs/N in [f_lo, f_hi], by a rotating phasor per line.
frf::Frf dft_ratio(const std::vector<double>& u, const std::vector<double>& y, double f_lo,
                   double f_hi) {
  frf::Frf out;
  const std::size_t N = u.size();
  const double df = kFs / static_cast<double>(N);
  for (auto k = static_cast<std::size_t>(std::ceil(f_lo / df)); static_cast<double>(k) * df <= f_hi;
       ++k) {
    const double angle = -kTwoPi * static_cast<double>(k) / static_cast<double>(N);
    const Complex step(std::cos(angle), std::sin(angle));
    Complex phasor = 1.0;
    Complex U = 0.0;
    Complex Y = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      U += u[i] * phasor;
      Y += y[i] * phasor;
      phasor *= step;
    }
    out.freq_hz.push_back(static_cast<double>(k) * df);
    out.G.push_back(Y / U);
  }
  return out;
}

frf::LpmOptions band(double f0, double f1) {
  frf::LpmOptions o;
  o.f0_hz = f0;
  o.f1_hz = f1;
  return o;
}

std::vector<double> noisy(const std::vector<double>& y, double snr_db, std::uint64_t seed) {
  std::vector<double> out = y;
  frf::add_noise(out, snr_db, seed);
  return out;
}

TEST(LpmTest, NoiseFreeLinearChirpMatchesExactSampledDataFrfToOnePerMille) {
  const Record& r = record(Plant::two_mass, frf::Hold::foh, frf::Sweep::linear);
  const frf::Frf g = frf::lpm(r.tau, r.acc, kFs, band(0.2, 20.0));
  const double err = median_error(g, Plant::two_mass, frf::Hold::foh, 0.2, 20.0);
  std::printf("noise-free linear chirp, two-mass foh: median relative error %.3g\n", err);
  EXPECT_LE(err, 1e-3);
  EXPECT_EQ(frf::find_meta(g.metadata, "estimator"), "lpm");
  EXPECT_EQ(frf::find_meta(g.metadata, "lpm_order"), "2");
  EXPECT_EQ(frf::find_meta(g.metadata, "lpm_half_width"), "5");
  EXPECT_EQ(frf::find_meta(g.metadata, "sample_rate_hz"), "1000");
  EXPECT_EQ(frf::find_meta(g.metadata, "lpm_pad_front"), "true");
}

TEST(LpmTest, BeatsDftRatioAndStaysWithinOnePercentAtFortyDb) {
  for (const Plant p : {Plant::two_mass, Plant::three_mass}) {
    for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
      SCOPED_TRACE(std::string(p == Plant::two_mass ? "two-mass " : "three-mass ") +
                   std::string(frf::to_string(hold)));
      const Record& r = record(p, hold, frf::Sweep::linear);
      const std::vector<double> y = noisy(r.acc, 40.0, 7);
      const double lpm_err =
          median_error(frf::lpm(r.tau, y, kFs, band(0.2, 20.0)), p, hold, 0.2, 20.0);
      const double dft_err = median_error(dft_ratio(r.tau, y, 0.2, 20.0), p, hold, 0.2, 20.0);
      std::printf("40 dB %s %s: LPM %.3g, DFT ratio %.3g\n",
                  p == Plant::two_mass ? "two-mass" : "three-mass",
                  std::string(frf::to_string(hold)).c_str(), lpm_err, dft_err);
      EXPECT_LE(lpm_err, 0.01);
      EXPECT_LT(lpm_err, dft_err);
    }
  }
}

// A single short chirp (10 s, 0.5–20 Hz): Welch H1 with the usual choice (Hann, the longest
// power-of-two segment within a quarter of the record, 50 % overlap; as scipy.signal.csd /
// welch with nperseg = 2048) suffers the sweep's non-stationarity and leakage at its 0.49 Hz
// resolution; LPM on the same record is far closer to the exact FRF on its own lines, noise-free
// and at 40 dB.
TEST(LpmTest, BeatsWelchH1OnASingleShortChirp) {
  frf::ChirpOptions chirp;
  chirp.f0_hz = 0.5;
  chirp.f1_hz = 20.0;
  chirp.duration_s = 10.0;
  const std::vector<double> tau = frf::chirp(chirp, kFs);
  for (const Plant p : {Plant::two_mass, Plant::three_mass}) {
    std::vector<double> acc(tau.size());
    frf::LtiPlant plant(frf::decoupled_state_space(chain_of(p)), frf::kChainOutputs,
                        {.sample_rate_hz = kFs, .hold = frf::Hold::foh});
    plant.step(tau, {.acc_m = acc});
    for (const double snr_db : {0.0, 40.0}) {
      const std::vector<double> y = snr_db > 0.0 ? noisy(acc, snr_db, 21) : acc;
      frf::WelchSpectra w(kFs, {}, tau.size());
      w.add_record(tau, y);
      ASSERT_EQ(w.segment_samples(), 2048U);
      const double h1_err =
          median_error(frf::estimate_frf(w, frf::Estimator::h1), p, frf::Hold::foh, 1.0, 20.0);
      const double lpm_err =
          median_error(frf::lpm(tau, y, kFs, band(0.5, 20.0)), p, frf::Hold::foh, 1.0, 20.0);
      std::printf("10 s chirp, %s, %s: LPM %.3g, Welch H1 %.3g\n",
                  p == Plant::two_mass ? "two-mass" : "three-mass",
                  snr_db > 0.0 ? "40 dB" : "noise-free", lpm_err, h1_err);
      EXPECT_LT(5.0 * lpm_err, h1_err);
    }
  }
}

TEST(LpmTest, FrontPaddingRemovesTheLowFrequencyErrorOfALinearChirp) {
  const Record& r = record(Plant::two_mass, frf::Hold::foh, frf::Sweep::linear);
  frf::LpmOptions o = band(0.1, 2.0);
  const frf::Frf padded = frf::lpm(r.tau, r.acc, kFs, o);
  o.pad_front = false;
  const frf::Frf plain = frf::lpm(r.tau, r.acc, kFs, o);
  EXPECT_EQ(frf::find_meta(plain.metadata, "lpm_pad_front"), "false");
  const double e_pad = median_error(padded, Plant::two_mass, frf::Hold::foh, 0.1, 2.0);
  const double e_plain = median_error(plain, Plant::two_mass, frf::Hold::foh, 0.1, 2.0);
  std::printf("0.1-2 Hz: padded %.3g, not padded %.3g\n", e_pad, e_plain);
  EXPECT_GT(e_plain, 10.0 * e_pad);
}

// A log sweep spends its last seconds at its highest frequencies, next to the record's wrap
// point where the transient term lives: there G U and T are nearly collinear and the fit with
// the transient amplifies the noise (noise-free both are about 1e-6).
TEST(LpmTest, PerLineTransientChoiceFixesTheEndOfALogChirp) {
  const Record& r = record(Plant::two_mass, frf::Hold::foh, frf::Sweep::log);
  const std::vector<double> y = noisy(r.acc, 40.0, 11);
  frf::LpmOptions o = band(10.0, 20.0);
  const frf::Frf chosen = frf::lpm(r.tau, y, kFs, o);
  o.choose_transient = false;
  const frf::Frf always = frf::lpm(r.tau, y, kFs, o);
  const double e_chosen = median_error(chosen, Plant::two_mass, frf::Hold::foh, 10.0, 20.0);
  const double e_always = median_error(always, Plant::two_mass, frf::Hold::foh, 10.0, 20.0);
  std::printf("log chirp at 40 dB, 10-20 Hz: per-line choice %.3g, always transient %.3g\n",
              e_chosen, e_always);
  EXPECT_LE(e_chosen, 0.01);
  EXPECT_GT(e_always, 100.0 * e_chosen);
}

TEST(LpmTest, ReportedStdAgreesWithTheScatterOfSeededRepeats) {
  const Record& r = record(Plant::two_mass, frf::Hold::foh, frf::Sweep::linear);
  const frf::LpmOptions o = band(0.5, 20.0);
  constexpr int kRepeats = 30;
  std::vector<std::vector<Complex>> G;
  std::vector<double> reported;
  for (int s = 0; s < kRepeats; ++s) {
    const frf::Frf g =
        frf::lpm(r.tau, noisy(r.acc, 40.0, 100 + static_cast<std::uint64_t>(s)), kFs, o);
    G.push_back(g.G);
    if (reported.empty()) reported.assign(g.G.size(), 0.0);
    for (std::size_t i = 0; i < g.G.size(); ++i) {
      reported[i] += (g.std_re[i] * g.std_re[i] + g.std_im[i] * g.std_im[i]) / kRepeats;
    }
  }
  std::vector<double> ratio(reported.size());
  for (std::size_t i = 0; i < reported.size(); ++i) {
    Complex mean = 0.0;
    for (const auto& g : G) mean += g[i] / static_cast<double>(kRepeats);
    double scatter = 0.0;
    for (const auto& g : G) scatter += std::norm(g[i] - mean) / (kRepeats - 1);
    ratio[i] = std::sqrt(reported[i] / scatter);
  }
  const double m = median(ratio);
  std::printf("reported std / scatter, median over lines: %.3g\n", m);
  EXPECT_LE(m, 1.5);
  EXPECT_GE(m, 1.0 / 1.5);
}

/// what() of the InputError that lpm() throws, or "" when it does not throw.
std::string lpm_error(const std::vector<double>& u, const std::vector<double>& y, double fs,
                      const frf::LpmOptions& o) {
  try {
    (void)frf::lpm(u, y, fs, o);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

/// The Fig 2.10 plant's flexible modes (frf::poles of its state space), with ζ scaled by `zeta`.
std::vector<frf::Mode> fig_2_10_poles(double zeta = 1.0) {
  std::vector<frf::Mode> p = frf::poles(frf::physical_state_space(three_mass()));
  for (frf::Mode& m : p) m.zeta *= zeta;
  return p;
}

/// The largest |Ĝ − G|/|G| over the lines in [f_lo, f_hi].
double max_error(const frf::Frf& est, Plant p, frf::Hold hold, double f_lo, double f_hi) {
  std::vector<double> f;
  std::vector<Complex> g;
  for (std::size_t i = 0; i < est.freq_hz.size(); ++i) {
    if (est.freq_hz[i] >= f_lo && est.freq_hz[i] <= f_hi) {
      f.push_back(est.freq_hz[i]);
      g.push_back(est.G[i]);
    }
  }
  const std::vector<Complex> truth = exact(p, hold, f);
  double worst = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    worst = std::max(worst, std::abs(g[i] - truth[i]) / std::abs(truth[i]));
  }
  return worst;
}

// docs/MATH.md §6.6: with the plant's own poles the window's rational model is exact up to the
// polynomials' reach, so the noise-free error at the resonances falls by orders of magnitude.
// Fig 2.10, foh, 60 s linear chirp 0.1–20 Hz, the resonances 2.33 and 5.12 Hz ± 0.3 Hz. Measured:
// worst relative error 1.29e-2 plain, 1.1e-5 with the true poles, 2.1e-3 with ζ 20 % off.
TEST(LpmTest, KnownPolesMakeTheResonancesExact) {
  const Record& r = record(Plant::three_mass, frf::Hold::foh, frf::Sweep::linear);
  frf::LpmOptions o = band(0.2, 20.0);
  const double plain = std::max(
      max_error(frf::lpm(r.tau, r.acc, kFs, o), Plant::three_mass, frf::Hold::foh, 2.03, 2.63),
      max_error(frf::lpm(r.tau, r.acc, kFs, o), Plant::three_mass, frf::Hold::foh, 4.82, 5.42));
  o.poles = fig_2_10_poles();
  const frf::Frf g = frf::lpm(r.tau, r.acc, kFs, o);
  const double known = std::max(max_error(g, Plant::three_mass, frf::Hold::foh, 2.03, 2.63),
                                max_error(g, Plant::three_mass, frf::Hold::foh, 4.82, 5.42));
  o.poles = fig_2_10_poles(1.2);
  const frf::Frf off = frf::lpm(r.tau, r.acc, kFs, o);
  const double near = std::max(max_error(off, Plant::three_mass, frf::Hold::foh, 2.03, 2.63),
                               max_error(off, Plant::three_mass, frf::Hold::foh, 4.82, 5.42));
  std::printf("resonances of Fig 2.10: worst error plain %.3g, known poles %.3g, ζ +20 %% %.3g\n",
              plain, known, near);
  EXPECT_GT(plain, 1.1e-2);
  EXPECT_LT(known, 1.5e-5);
  EXPECT_LT(near, 2.5e-3);
  std::string stated;
  for (const frf::Mode& m : fig_2_10_poles()) {
    stated += (stated.empty() ? "" : " ") + frf::format_double(m.omega_rad_s / kTwoPi) + ":" +
              frf::format_double(m.zeta);
  }
  EXPECT_EQ(frf::find_meta(g.metadata, "lpm_poles"), stated);
  EXPECT_EQ(frf::find_meta(frf::lpm(r.tau, r.acc, kFs, band(0.2, 20.0)).metadata, "lpm_poles"),
            std::nullopt);
}

TEST(LpmTest, BadInputIsRejectedWithAMessageNamingTheField) {
  const Record& r = record(Plant::two_mass, frf::Hold::foh, frf::Sweep::linear);
  const std::vector<double> u(r.tau.begin(), r.tau.begin() + 200);
  const std::vector<double> y(r.acc.begin(), r.acc.begin() + 200);
  const frf::LpmOptions o;
  EXPECT_EQ(lpm_error(u, y, kFs, o), "");

  frf::LpmOptions bad;
  bad.order = 5;
  EXPECT_EQ(lpm_error(u, y, kFs, bad), "--lpm-order: must be between 0 and 4, got 5");
  bad = {};
  bad.order = -1;
  EXPECT_EQ(lpm_error(u, y, kFs, bad), "--lpm-order: must be between 0 and 4, got -1");
  bad = {};
  bad.half_width = 4;
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "--lpm-half-width: must be 0 (automatic) or between 5 (4 residual degrees of freedom "
            "at --lpm-order 2) and 40, got 4");
  bad.half_width = 41;
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "--lpm-half-width: must be 0 (automatic) or between 5 (4 residual degrees of freedom "
            "at --lpm-order 2) and 40, got 41");
  bad = {};
  bad.f0_hz = -1.0;
  EXPECT_EQ(lpm_error(u, y, kFs, bad), "--f0: must be finite and non-negative, got -1");
  bad = band(5.0, 2.0);
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "--f1: must be above --f0 (5 Hz), or both 0 for all lines, got 2");
  bad = band(1.0, 500.0);
  EXPECT_EQ(lpm_error(u, y, kFs, bad), "--f1: must be below the Nyquist frequency 500 Hz, got 500");
  bad = band(1.0, 1.5);
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "--f1: no DFT line lies in [--f0, --f1] = [1, 1.5] Hz (line spacing 4 Hz); widen "
            "the band");
  EXPECT_EQ(lpm_error(u, y, 0.0, o), "--fs: must be finite and positive, got 0");
  bad = {};
  bad.poles = {{.omega_rad_s = 10.0, .zeta = 0.0}};
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "poles: each needs a finite positive ω and 0 < ζ < 1, got ω 10 rad/s, ζ 0");
  bad.poles = {{.omega_rad_s = -1.0, .zeta = 0.1}};
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "poles: each needs a finite positive ω and 0 < ζ < 1, got ω -1 rad/s, ζ 0.1");
  bad.poles = {{.omega_rad_s = 10.0, .zeta = 1.0}};
  EXPECT_EQ(lpm_error(u, y, kFs, bad),
            "poles: each needs a finite positive ω and 0 < ζ < 1, got ω 10 rad/s, ζ 1");

  const std::vector<double> short_y(y.begin(), y.end() - 1);
  EXPECT_EQ(lpm_error(u, short_y, kFs, o),
            "y: has 199 samples but u has 200; the record needs one output sample per input");
  std::vector<double> nan_y = y;
  nan_y[17] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(lpm_error(u, nan_y, kFs, o), "y: sample 17 is not finite (nan)");
  std::vector<double> inf_u = u;
  inf_u[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(lpm_error(inf_u, y, kFs, o), "u: sample 3 is not finite (inf)");
  EXPECT_EQ(lpm_error(std::vector<double>(200, 0.0), y, kFs, o),
            "input: is constant at 0 (no excitation)");
  EXPECT_EQ(lpm_error(std::vector<double>(200, 0.25), y, kFs, o),
            "input: is constant at 0.25 (no excitation)");
  const std::vector<double> u_short(u.begin(), u.begin() + 88);
  const std::vector<double> y_short(y.begin(), y.begin() + 88);
  EXPECT_EQ(lpm_error(u_short, y_short, kFs, o),
            "u: the record has 43 DFT lines in (0, fs/2), fewer than 4 (2n + 1) = 44 at "
            "--lpm-half-width 5; use a longer record");
  EXPECT_EQ(lpm_error({}, {}, kFs, o),
            "u: the record has 0 DFT lines in (0, fs/2), fewer than 4 (2n + 1) = 44 at "
            "--lpm-half-width 5; use a longer record");
}

}  // namespace
