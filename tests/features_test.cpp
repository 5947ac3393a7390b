// SPDX-License-Identifier: GPL-3.0-or-later
// Features (docs/MATH.md §7): resonances and anti-resonances recovered from the exact FRFs of the
// thesis's chains (docs/MATH.md §2–§4), whose zeros and poles come from the closed forms or from
// eigenvalues, on log-spaced and 60 s record lines, with and without noise; the pair count,
// bands, the no-pair outcome, warnings and the docs/FORMATS.md §3 JSON.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "frf/state_space.hpp"
#include "match/params.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Eigen::Index kAccM = 2;  // chain.hpp, kChainOutputs

using frfkit::test::chain_pairs;
using frfkit::test::Truth;

// 2000 log-spaced lines 0.1–20 Hz.
std::vector<double> log_grid(double f0 = 0.1, double f1 = 20.0, int count = 2000) {
  std::vector<double> f(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    f[static_cast<std::size_t>(i)] = f0 * std::pow(f1 / f0, static_cast<double>(i) / (count - 1));
  }
  return f;
}

// A 60 s record's DFT lines k/60 Hz in 0.1–20 Hz (spacing 0.0167 Hz).
std::vector<double> record_grid() {
  std::vector<double> f;
  for (int k = 6; k <= 1200; ++k) f.push_back(k / 60.0);
  return f;
}

frf::Frf exact_frf(const frf::Chain& chain, const std::vector<double>& freq_hz) {
  std::vector<double> omega;
  for (const double f : freq_hz) omega.push_back(kTwoPi * f);
  const Eigen::MatrixXcd G = frf::frequency_response(frf::physical_state_space(chain), omega);
  frf::Frf out;
  out.freq_hz = freq_hz;
  for (Eigen::Index i = 0; i < G.cols(); ++i) out.G.push_back(G(kAccM, i));
  return out;
}

// (1/J_tot) Π (s²/ω_z² + 2ζ_z s/ω_z + 1)/(s²/ω_p² + 2ζ_p s/ω_p + 1) (docs/MATH.md §7).
frf::Frf product_frf(double j_tot, const std::vector<Truth>& zeros, const std::vector<Truth>& poles,
                     const std::vector<double>& freq_hz) {
  frf::Frf out;
  out.freq_hz = freq_hz;
  for (const double f : freq_hz) {
    const Complex s(0.0, kTwoPi * f);
    Complex g = 1.0 / j_tot;
    for (const Truth& z : zeros)
      g *= s * s / (z.omega * z.omega) + 2.0 * z.zeta * s / z.omega + 1.0;
    for (const Truth& p : poles)
      g /= s * s / (p.omega * p.omega) + 2.0 * p.zeta * s / p.omega + 1.0;
    out.G.push_back(g);
  }
  return out;
}

// Multiplicative complex noise of `rms` (E|ε|² = rms²), seeded.
void add_noise(frf::Frf& frf, double rms, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n(0.0, rms / std::sqrt(2.0));
  for (Complex& g : frf.G) g *= Complex(1.0 + n(gen), n(gen));
}

// Roots with Im > 0 of Σ c_i s^(n−i) (highest power first), from the companion matrix,
// as natural frequency |s| and ζ = −Re s/|s|, sorted by frequency.
std::vector<Truth> complex_roots(const std::vector<double>& c) {
  const auto n = static_cast<Eigen::Index>(c.size()) - 1;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) companion(0, i) = -c[static_cast<std::size_t>(i + 1)] / c[0];
  for (Eigen::Index i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  return [&] {
    std::vector<Truth> out;
    const Eigen::VectorXcd ev = companion.eigenvalues();
    for (const Complex s : ev) {
      if (s.imag() > 0.0) out.push_back({std::abs(s), -s.real() / std::abs(s)});
    }
    std::sort(out.begin(), out.end(), [](Truth a, Truth b) { return a.omega < b.omega; });
    return out;
  }();
}

void expect_sections(const std::vector<frf::Section>& got, const std::vector<Truth>& want,
                     double omega_tol, double zeta_tol, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i].omega_rad_s / want[i].omega, 1.0, omega_tol) << what << " " << i;
    EXPECT_NEAR(got[i].freq_hz * kTwoPi / want[i].omega, 1.0, omega_tol) << what << " " << i;
    EXPECT_NEAR(got[i].zeta / want[i].zeta, 1.0, zeta_tol) << what << " " << i;
  }
}

// Fig 2.7 (docs/MATH.md §14) and its closed forms (docs/MATH.md §2).
constexpr double kJm = 6e-3, kJg = 30e-3, kDg = 30e-3, kKg = 5.0;
constexpr double kJl = 60e-3, kKl = 5.0, kDl = 30e-3;

struct TwoMassTruth {
  std::vector<Truth> zeros, poles;
  double dc, hf;
};

TwoMassTruth two_mass_truth() {
  const double wz = std::sqrt(kKg / kJg);
  const double wp = std::sqrt(kKg * (kJm + kJg) / (kJm * kJg));
  const double zz = kDg / (2.0 * std::sqrt(kJg * kKg));
  const double zp = kDg / 2.0 * std::sqrt((kJm + kJg) / (kJm * kJg * kKg));
  return {{{wz, zz}}, {{wp, zp}}, 1.0 / (kJm + kJg), 1.0 / kJm};
}

frf::Chain two_mass() {
  return frf::two_mass_chain({.J_m = kJm, .J_g = kJg, .k_g = kKg, .d_g = kDg});
}
frf::Chain three_mass() {
  return frf::three_mass_chain(
      {.J_m = kJm, .J_g = kJg, .J_l = kJl, .k_g = kKg, .k_l = kKl, .d_g = kDg, .d_l = kDl});
}

// Zeros and poles of docs/MATH.md §3's N and D.
void three_mass_truth(std::vector<Truth>& zeros, std::vector<Truth>& poles) {
  const double Jm = kJm, Jg = kJg, Jl = kJl, kg = kKg, kl = kKl, dg = kDg, dl = kDl;
  const double Jt = Jm + Jg + Jl;
  zeros = complex_roots({Jg * Jl, Jg * dl + Jl * dg + Jl * dl,
                         Jg * kl + Jl * kg + Jl * kl + dg * dl, dg * kl + dl * kg, kg * kl});
  poles = complex_roots({Jm * Jg * Jl, Jg * Jl * dg + Jm * Jg * dl + Jm * Jl * dg + Jm * Jl * dl,
                         Jg * Jl * kg + Jm * Jg * kl + Jm * Jl * kg + Jm * Jl * kl + Jt * dg * dl,
                         Jt * (dg * kl + dl * kg), Jt * kg * kl});
}

bool has_warning(const frf::Features& f, const std::string& text) {
  return std::any_of(f.warnings.begin(), f.warnings.end(),
                     [&](const std::string& w) { return w.find(text) != std::string::npos; });
}

std::string warnings_of(const frf::Features& f) {
  std::string s;
  for (const std::string& w : f.warnings) s += w + "\n";
  return s + f.model_selection;
}

void expect_two_mass_exact(const std::vector<double>& grid) {
  const frf::Features f = frf::extract_features(exact_frf(two_mass(), grid), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  const TwoMassTruth t = two_mass_truth();
  expect_sections(f.anti_resonances, t.zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, t.poles, 1e-6, 1e-4, "resonance");
  EXPECT_NEAR(f.dc_gain / t.dc, 1.0, 1e-6);
  EXPECT_NEAR(f.hf_gain / t.hf, 1.0, 1e-6);
  // The |G| extremum sits at ω_n √(1 − 2ζ²), below |s| (docs/MATH.md §7).
  const double zp = t.poles[0].zeta;
  EXPECT_NEAR(f.resonances[0].peak_freq_hz,
              t.poles[0].omega * std::sqrt(1.0 - 2.0 * zp * zp) / kTwoPi, 1e-6);
}

void expect_three_mass_exact(const std::vector<double>& grid) {
  const frf::Features f = frf::extract_features(exact_frf(three_mass(), grid), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  three_mass_truth(zeros, poles);
  ASSERT_EQ(zeros.size(), 2U);
  ASSERT_EQ(poles.size(), 2U);
  expect_sections(f.anti_resonances, zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, poles, 1e-6, 1e-4, "resonance");
  EXPECT_NEAR(f.dc_gain * (kJm + kJg + kJl), 1.0, 1e-6);
  EXPECT_NEAR(f.hf_gain * kJm, 1.0, 1e-6);
  EXPECT_TRUE(f.warnings.empty()) << warnings_of(f);
}

TEST(Features, TwoMassExactLogGridRecoversPairAndGains) { expect_two_mass_exact(log_grid()); }

TEST(Features, TwoMassExactRecordGridRecoversPairAndGains) { expect_two_mass_exact(record_grid()); }

TEST(Features, ThreeMassExactLogGridRecoversBothPairs) { expect_three_mass_exact(log_grid()); }

TEST(Features, ThreeMassExactRecordGridRecoversBothPairs) {
  expect_three_mass_exact(record_grid());
}

TEST(Features, TwoMassWithOnePercentNoiseKeepsOnePairWithinTolerance) {
  const TwoMassTruth t = two_mass_truth();
  for (const unsigned seed : {1U, 2U, 3U}) {
    frf::Frf frf = exact_frf(two_mass(), log_grid());
    add_noise(frf, 0.01, seed);
    const frf::Features f = frf::extract_features(frf, {});
    ASSERT_EQ(f.status, frf::Features::Status::ok) << "seed " << seed << ": " << f.message;
    expect_sections(f.anti_resonances, t.zeros, 5e-3, 0.2, "seed " + std::to_string(seed));
    expect_sections(f.resonances, t.poles, 5e-3, 0.2, "seed " + std::to_string(seed));
    EXPECT_NEAR(f.dc_gain / t.dc, 1.0, 0.01) << "seed " << seed;
    EXPECT_NEAR(f.hf_gain / t.hf, 1.0, 0.01) << "seed " << seed;
  }
}

TEST(Features, ThreeMassWithOnePercentNoiseChoosesTwoPairs) {
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  three_mass_truth(zeros, poles);
  for (const unsigned seed : {1U, 2U, 3U}) {
    for (const bool record : {false, true}) {
      frf::Frf frf = exact_frf(three_mass(), record ? record_grid() : log_grid());
      add_noise(frf, 0.01, seed);
      const frf::Features f = frf::extract_features(frf, {});
      const std::string what = "seed " + std::to_string(seed) + (record ? " record" : " log");
      ASSERT_EQ(f.status, frf::Features::Status::ok) << what << ": " << f.message;
      expect_sections(f.anti_resonances, zeros, 5e-3, 0.2, what + " " + f.model_selection);
      expect_sections(f.resonances, poles, 5e-3, 0.2, what);
    }
  }
}

// benchmarks/identify_benchmark.cpp's tenth FRF (a 60 s record's lines, Fig 2.10 with 1 %
// complex noise): a five-pair fit stalls at 200 iterations with an rms log error of 0.8, and
// when its residual (the misfit) set the correlation length and the dispersion, the criterion
// chose one pair over the true two (rms 0.43 against 0.007). The first nine FRFs are drawn
// to keep the noise stream the benchmark's.
TEST(Features, AStalledFlexibleFitDoesNotHideTheSecondPair) {
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  three_mass_truth(zeros, poles);
  const match::ThreeMassParams fig_2_10{kJm, kJg, kJl, kKg, kKl, kDg, kDl};
  frf::Frf exact;
  for (const double hz : record_grid()) {
    exact.freq_hz.push_back(hz);
    exact.G.push_back(fig_2_10.motor_frf({0.0, kTwoPi * hz}));
  }
  std::mt19937_64 rng(20261214);
  std::normal_distribution<double> noise(0.0, 0.01 / std::numbers::sqrt2);
  frf::Frf frf = exact;
  for (int item = 0; item <= 9; ++item) {
    for (std::size_t i = 0; i < exact.G.size(); ++i) {
      const double re = noise(rng);
      const double im = noise(rng);
      frf.G[i] = exact.G[i] * (1.0 + Complex(re, im));
    }
  }
  const frf::Features f = frf::extract_features(frf, {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, zeros, 5e-3, 0.2, f.model_selection);
  expect_sections(f.resonances, poles, 5e-3, 0.2, f.model_selection);
}

TEST(Features, LumpedLinkGivesThePairsInBand) {
  frf::LumpedLink link;
  link.J_m = 6e-3;
  link.J_g = 30e-3;
  link.k_g = 65.0;
  link.d_g = 30e-3;
  link.J_l = 60e-3;
  link.k_l = 20.0;
  link.d_l = 30e-3;
  link.elements = 15;
  const frf::Chain chain = frf::lumped_link_chain(link);
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  chain_pairs(chain, zeros, poles);
  // The pairs with both zero and pole in 0.2–20 Hz.
  std::vector<Truth> z_in;
  std::vector<Truth> p_in;
  for (std::size_t i = 0; i < poles.size(); ++i) {
    if (zeros[i].omega > kTwoPi * 0.2 && poles[i].omega < kTwoPi * 20.0) {
      z_in.push_back(zeros[i]);
      p_in.push_back(poles[i]);
    }
  }
  ASSERT_GE(p_in.size(), 2U);
  const frf::Features f = frf::extract_features(exact_frf(chain, log_grid(0.2, 20.0)), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, z_in, 1e-3, 0.02, "anti-resonance " + f.model_selection);
  expect_sections(f.resonances, p_in, 1e-3, 0.02, "resonance");
  EXPECT_NEAR(f.dc_gain * chain.total_inertia(), 1.0, 0.01);
}

TEST(Features, ResolvesAZeroAndPoleTwoPercentApart) {
  const double w1 = kTwoPi * 2.0;
  const double w2 = kTwoPi * 8.0;
  const std::vector<Truth> zeros = {{w1, 0.04}, {w2, 0.003}};
  const std::vector<Truth> poles = {{kTwoPi * 5.0, 0.08}, {w2 * 1.02, 0.003}};
  const frf::Features f = frf::extract_features(product_frf(0.1, zeros, poles, log_grid()), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, poles, 1e-6, 1e-4, "resonance");
  EXPECT_TRUE(has_warning(f, "close pair")) << warnings_of(f);
}

TEST(Features, ResolvesTwoModesTwoPercentApart) {
  // p1 and z2 2 % apart: the second mode sits just above the first.
  const double w = kTwoPi * 6.0;
  const std::vector<Truth> zeros = {{kTwoPi * 3.0, 0.01}, {w * 1.02, 0.002}};
  const std::vector<Truth> poles = {{w, 0.002}, {kTwoPi * 12.0, 0.02}};
  const frf::Features f = frf::extract_features(product_frf(0.1, zeros, poles, log_grid()), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, poles, 1e-6, 1e-4, "resonance");
  EXPECT_TRUE(has_warning(f, "close pair")) << warnings_of(f);
}

TEST(Features, BandRestrictionFindsThePairInsideIt) {
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  three_mass_truth(zeros, poles);
  // A band around the first pair only: from below z1 to between p1 and z2.
  const double hi = std::sqrt(poles[0].omega * zeros[1].omega) / kTwoPi;
  frf::FeatureOptions o;
  o.band_lo_hz = 0.1;
  o.band_hi_hz = hi;
  const frf::Features f = frf::extract_features(exact_frf(three_mass(), log_grid()), o);
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  EXPECT_EQ(f.band_lo_hz, 0.1);
  EXPECT_EQ(f.band_hi_hz, hi);
  // Exact lines determine the whole three-mass FRF, the second pair's rise towards z2 included:
  // the one-pair fit misses (rms log error 0.12) and the two-pair fit from its residual is exact
  // (2.4e-14), its second pair above the band (docs/MATH.md §7.5's search finds it; on all the
  // lines that fit stopped short before). Either way the first pair is the truth's.
  ASSERT_GE(f.anti_resonances.size(), 1U);
  ASSERT_GE(f.resonances.size(), 1U);
  EXPECT_NEAR(f.anti_resonances[0].omega_rad_s / zeros[0].omega, 1.0, 1e-6);
  EXPECT_NEAR(f.resonances[0].omega_rad_s / poles[0].omega, 1.0, 1e-6);
  for (const auto* sections : {&f.anti_resonances, &f.resonances}) {
    for (std::size_t i = 1; i < sections->size(); ++i) {
      EXPECT_GT((*sections)[i].freq_hz, hi) << "only the first pair lies in the band";
    }
  }
  // The whole FRF gives two.
  EXPECT_EQ(frf::extract_features(exact_frf(three_mass(), log_grid()), {}).resonances.size(), 2U);
}

TEST(Features, BandWithoutExtremumReportsNoPairInBand) {
  frf::FeatureOptions o;
  o.band_lo_hz = 8.0;
  o.band_hi_hz = 20.0;
  const frf::Features f = frf::extract_features(exact_frf(two_mass(), log_grid()), o);
  EXPECT_EQ(f.status, frf::Features::Status::no_pair_in_band);
  EXPECT_EQ(f.message,
            "no anti-resonance/resonance pair in 8–20 Hz: |G| has no local minimum and maximum "
            "on the 346 lines used");
  EXPECT_TRUE(f.resonances.empty());
  EXPECT_EQ(frf::to_string(f.status), "no_pair_in_band");
}

TEST(Features, AllLinesBelowTheCoherenceGateReportNoPairInBand) {
  frf::Frf frf = exact_frf(two_mass(), log_grid());
  frf.coherence.assign(frf.freq_hz.size(), 0.3);
  const frf::Features f = frf::extract_features(frf, {});
  EXPECT_EQ(f.status, frf::Features::Status::no_pair_in_band);
  EXPECT_EQ(f.message,
            "no anti-resonance/resonance pair in 0.1–20 Hz: only 0 of its 2000 lines have "
            "coherence >= 0.5");
}

TEST(Features, LowCoherenceLinesAreGatedAndWarnedAbout) {
  frf::Frf frf = exact_frf(two_mass(), log_grid());
  const TwoMassTruth t = two_mass_truth();
  frf.coherence.assign(frf.freq_hz.size(), 0.99);
  // Garbage with low coherence right at the anti-resonance: it must not be used.
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (std::abs(frf.freq_hz[i] * kTwoPi / t.zeros[0].omega - 1.0) < 0.01) {
      frf.coherence[i] = 0.1;
      frf.G[i] *= 5.0;
    }
  }
  const frf::Features f = frf::extract_features(frf, {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, t.zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, t.poles, 1e-6, 1e-4, "resonance");
  EXPECT_TRUE(has_warning(f, "low coherence around the anti-resonance")) << warnings_of(f);
}

TEST(Features, NonInterlacingInputWarns) {
  // Pole below zero: not what a collocated chain gives.
  const std::vector<Truth> zeros = {{kTwoPi * 5.0, 0.05}};
  const std::vector<Truth> poles = {{kTwoPi * 2.0, 0.05}};
  const frf::Features f = frf::extract_features(product_frf(0.05, zeros, poles, log_grid()), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  expect_sections(f.anti_resonances, zeros, 1e-6, 1e-4, "anti-resonance");
  expect_sections(f.resonances, poles, 1e-6, 1e-4, "resonance");
  EXPECT_TRUE(has_warning(f, "not interlacing")) << warnings_of(f);
}

TEST(Features, WriteFeaturesMatchesFormatsSection3) {
  frf::Frf frf = exact_frf(two_mass(), log_grid());
  frf.set_meta("hold", "zoh");
  const frf::Features f = frf::extract_features(frf, {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  const auto dir = std::filesystem::temp_directory_path() / "frfkit_features_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "feat.json").string();
  frf::write_features(path, f, frf);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("format"), "frfkit.features/1");
  ASSERT_EQ(j.at("band_hz").size(), 2U);
  EXPECT_EQ(j.at("band_hz")[0].get<double>(), f.band_lo_hz);
  EXPECT_EQ(j.at("band_hz")[1].get<double>(), f.band_hi_hz);
  EXPECT_EQ(j.at("dc_gain").get<double>(), f.dc_gain);
  EXPECT_EQ(j.at("hf_gain").get<double>(), f.hf_gain);
  for (const char* key : {"anti_resonances", "resonances"}) {
    const auto& list = j.at(key);
    const auto& want = std::string(key) == "resonances" ? f.resonances : f.anti_resonances;
    ASSERT_EQ(list.size(), want.size()) << key;
    EXPECT_EQ(list[0].at("omega_rad_s").get<double>(), want[0].omega_rad_s) << key;
    EXPECT_EQ(list[0].at("freq_hz").get<double>(), want[0].freq_hz) << key;
    EXPECT_EQ(list[0].at("zeta").get<double>(), want[0].zeta) << key;
    EXPECT_EQ(list[0].at("peak_freq_hz").get<double>(), want[0].peak_freq_hz) << key;
  }
  EXPECT_TRUE(j.at("warnings").is_array());
  EXPECT_EQ(j.at("hold"), "zoh");
  EXPECT_EQ(j.at("model_selection"), f.model_selection);
  EXPECT_EQ(j.at("status"), "ok");
  std::filesystem::remove_all(dir);
}

TEST(Features, WriteFeaturesWritesNothingWithoutAPair) {
  frf::FeatureOptions o;
  o.band_lo_hz = 8.0;
  o.band_hi_hz = 20.0;
  const frf::Frf frf = exact_frf(two_mass(), log_grid());
  const frf::Features f = frf::extract_features(frf, o);
  ASSERT_EQ(f.status, frf::Features::Status::no_pair_in_band);
  const auto path = std::filesystem::temp_directory_path() / "frfkit_features_none.json";
  std::filesystem::remove(path);
  frf::write_features(path.string(), f, frf);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Features, BandOutsideTheFrfIsAnInputError) {
  frf::FeatureOptions o;
  o.band_lo_hz = 0.01;
  o.band_hi_hz = 5.0;
  try {
    (void)frf::extract_features(exact_frf(two_mass(), log_grid()), o);
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--band: 0.01:5 Hz is outside the FRF's 0.1–20 Hz");
  }
}

TEST(Features, OptionsValidateNamesTheFlag) {
  const auto message = [](const frf::FeatureOptions& o) {
    try {
      o.validate();
    } catch (const frf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  frf::FeatureOptions o;
  EXPECT_EQ(message(o), "no exception");
  o.band_lo_hz = 5.0;
  o.band_hi_hz = 2.0;
  EXPECT_EQ(message(o), "--band: LO must be below HI, got 5:2");
  o = {};
  o.min_coherence = 1.5;
  EXPECT_EQ(message(o), "--min-coherence: must be between 0 and 1, got 1.5");
  o = {};
  o.max_pairs = 0;
  EXPECT_EQ(message(o), "--max-pairs: must be between 1 and 10, got 0");
}

TEST(Features, StatusNamesRoundTrip) {
  for (const auto s : {frf::Features::Status::ok, frf::Features::Status::no_pair_in_band}) {
    EXPECT_EQ(frf::features_status_from_string(frf::to_string(s)), s);
  }
  EXPECT_FALSE(frf::features_status_from_string("bogus").has_value());
}

// Appendix C k_g = 65 (docs/MATH.md §13): its second resonance at 18.2 Hz sits 1.1x below a
// 20 Hz sweep's end, where the record's end transient biases it (MATH.md §7); at 30 Hz it is
// clear. A periodic estimate has no end transient.
TEST(Features, AResonanceCloseBelowTheTopLineIsWarnedAbout) {
  const frf::Chain chain = frf::three_mass_chain(
      {.J_m = 0.006, .J_g = 0.03, .J_l = 0.06, .k_g = 65, .k_l = 20, .d_g = 0.03, .d_l = 0.03});
  const auto warned = [](const frf::Features& f) {
    return std::count_if(f.warnings.begin(), f.warnings.end(), [](const std::string& w) {
      return w.find("of the top line") != std::string::npos;
    });
  };
  frf::Frf to20 = exact_frf(chain, log_grid(0.1, 20.0));
  to20.set_meta("estimator", "lpm");
  const frf::Features near = frf::extract_features(to20, {});
  ASSERT_EQ(near.status, frf::Features::Status::ok) << near.message;
  ASSERT_EQ(near.resonances.size(), 2U);
  EXPECT_NEAR(near.resonances[1].freq_hz, 18.2, 0.1);
  EXPECT_EQ(warned(near), 1);
  frf::Frf to30 = exact_frf(chain, log_grid(0.1, 30.0));
  to30.set_meta("estimator", "lpm");
  EXPECT_EQ(warned(frf::extract_features(to30, {})), 0);
  to20.set_meta("estimator", "periodic");
  EXPECT_EQ(warned(frf::extract_features(to20, {})), 0);
}

}  // namespace
