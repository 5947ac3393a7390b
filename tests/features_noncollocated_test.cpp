// SPDX-License-Identifier: GPL-3.0-or-later
// Features of FRFs that are not a collocated chain's (docs/MATH.md §7.2–§7.4): link-side outputs
// of the thesis's two- and three-mass plants, reported with collocated false and refused by the
// matcher; sections in a gap of the coherence-gated lines; the evidence of each section.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "frf/modes.hpp"
#include "frf/state_space.hpp"
#include "match/closed_form.hpp"
#include "match/pipeline.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Eigen::Index kAccM = 2;  // chain.hpp, kChainOutputs
constexpr Eigen::Index kPosL = 3;

using frfkit::test::chain_pairs;
using frfkit::test::Truth;

// Fig 2.7 and Fig 2.10 (docs/MATH.md §14; datasets/plants/thesis_fig_2_7.json, …_2_10.json).
constexpr double kJm = 6e-3, kJg = 30e-3, kDg = 30e-3, kKg = 5.0;
constexpr double kJl = 60e-3, kKl = 5.0, kDl = 30e-3;

frf::Chain two_mass() {
  return frf::two_mass_chain({.J_m = kJm, .J_g = kJg, .k_g = kKg, .d_g = kDg});
}
frf::Chain three_mass() {
  return frf::three_mass_chain(
      {.J_m = kJm, .J_g = kJg, .J_l = kJl, .k_g = kKg, .k_l = kKl, .d_g = kDg, .d_l = kDl});
}

// 2000 log-spaced lines 0.1–20 Hz.
std::vector<double> log_grid() {
  std::vector<double> f(2000);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i] = 0.1 * std::pow(200.0, static_cast<double>(i) / 1999.0);
  }
  return f;
}

// The exact FRF of motor acceleration (link = false) or link acceleration s² φ_l (link = true)
// over motor torque: what `estimate --output pos_l` gives as acc_l.
frf::Frf exact_frf(const frf::Chain& chain, bool link) {
  frf::Frf out;
  out.freq_hz = log_grid();
  std::vector<double> omega;
  for (const double f : out.freq_hz) omega.push_back(kTwoPi * f);
  const Eigen::MatrixXcd G = frf::frequency_response(frf::physical_state_space(chain), omega);
  for (Eigen::Index i = 0; i < G.cols(); ++i) {
    const Complex s(0.0, omega[static_cast<std::size_t>(i)]);
    out.G.push_back(link ? s * s * G(kPosL, i) : G(kAccM, i));
  }
  return out;
}

// The resonances against the chain's modes: relative errors of ω and ζ at most the tolerances;
// the largest errors are printed. Measured: ω 4.4e-16, ζ 5.9e-15 (two-mass) and 1.9e-15
// (three-mass): the tolerances are a few ulps above.
void expect_modes(const frf::Features& f, const frf::Chain& chain, double omega_tol,
                  double zeta_tol) {
  // The oscillatory modes; the rigid body's double eigenvalue 0 can come out as ±1e-9 j.
  std::vector<frf::Mode> modes;
  for (const frf::Mode& m : frf::poles(frf::physical_state_space(chain))) {
    if (m.omega_rad_s > 1e-3) modes.push_back(m);
  }
  ASSERT_EQ(f.resonances.size(), modes.size()) << f.model_selection;
  double worst_omega = 0.0;
  double worst_zeta = 0.0;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const double e_omega = std::abs(f.resonances[i].omega_rad_s / modes[i].omega_rad_s - 1.0);
    const double e_zeta = std::abs(f.resonances[i].zeta / modes[i].zeta - 1.0);
    worst_omega = std::max(worst_omega, e_omega);
    worst_zeta = std::max(worst_zeta, e_zeta);
    EXPECT_LE(e_omega, omega_tol) << "resonance " << i;
    EXPECT_LE(e_zeta, zeta_tol) << "resonance " << i;
  }
  std::cout << "  measured: omega error " << worst_omega << ", zeta error " << worst_zeta << "\n";
}

TEST(FeaturesNonCollocated, TwoMassLinkSideReportsItsResonanceNotCollocated) {
  const frf::Features f = frf::extract_features(exact_frf(two_mass(), true), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  EXPECT_FALSE(f.collocated);
  EXPECT_TRUE(f.anti_resonances.empty());
  expect_modes(f, two_mass(), 2e-15, 2e-14);
  EXPECT_NEAR(f.dc_gain * (kJm + kJg), 1.0, 1e-9);
  EXPECT_EQ(f.hf_gain, 0.0);
  EXPECT_EQ(f.message.rfind("non-collocated (collocated: false): 0 anti-resonances and 1 "
                            "resonances in 0.1–20 Hz",
                            0),
            0U)
      << f.message;
}

TEST(FeaturesNonCollocated, ThreeMassLinkSideReportsBothResonancesNotCollocated) {
  const frf::Features f = frf::extract_features(exact_frf(three_mass(), true), {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  EXPECT_FALSE(f.collocated);
  EXPECT_TRUE(f.anti_resonances.empty()) << f.model_selection;
  expect_modes(f, three_mass(), 2e-15, 2e-14);
  EXPECT_NEAR(f.dc_gain * (kJm + kJg + kJl), 1.0, 1e-9);
}

TEST(FeaturesNonCollocated, MotorSideStaysCollocated) {
  for (const frf::Chain& chain : {two_mass(), three_mass()}) {
    const frf::Features f = frf::extract_features(exact_frf(chain, false), {});
    ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
    EXPECT_TRUE(f.collocated) << f.model_selection;
    EXPECT_EQ(f.anti_resonances.size(), f.resonances.size());
  }
}

TEST(FeaturesNonCollocated, MatcherRefusesNonCollocatedFeatures) {
  const frf::Features f = frf::extract_features(exact_frf(three_mass(), true), {});
  ASSERT_FALSE(f.collocated);
  const match::TwoMassMatch two = match::match_two_mass(f, match::Strategy::lowest_pair);
  EXPECT_EQ(two.status, match::MatchStatus::non_collocated);
  EXPECT_EQ(two.message,
            "non-collocated FRF (collocated: false): 0 anti-resonances and 2 resonances; a "
            "two_mass inverse model is matched to the motor-side (collocated) FRF tau_m -> acc_m, "
            "whose anti-resonances and resonances interlace");
  EXPECT_EQ(match::match_three_mass(f).status, match::MatchStatus::non_collocated);
  EXPECT_EQ(match::to_string(match::MatchStatus::non_collocated), "non_collocated");
  // An FRF without metadata goes through the whole pipeline to the same status.
  for (const auto model : {match::ModelType::two_mass, match::ModelType::three_mass}) {
    match::MatchOptions o;
    o.model = model;
    const match::MatchOutcome out = match::match_frf(exact_frf(three_mass(), true), o);
    EXPECT_EQ(out.status, match::MatchStatus::non_collocated);
    EXPECT_NE(out.message.find("non-collocated FRF (collocated: false)"), std::string::npos)
        << out.message;
  }
}

TEST(FeaturesNonCollocated, FeaturesFileSaysCollocatedAndEvidence) {
  const frf::Frf frf = exact_frf(two_mass(), true);
  const frf::Features f = frf::extract_features(frf, {});
  const auto path = std::filesystem::temp_directory_path() / "frfkit_features_nc.json";
  frf::write_features(path.string(), f, frf);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("collocated"), false);
  ASSERT_EQ(j.at("resonances").size(), 1U);
  EXPECT_EQ(j.at("resonances")[0].at("evidence").get<double>(), f.resonances[0].evidence);
  EXPECT_EQ(j.at("resonances")[0].at("evidence_rank"), 1);
  std::filesystem::remove(path);
}

// Coherence 0.99, and below the gate on the lines within ±kGap of the first resonance: the fit
// still needs a pole there (the lines either side are exact), but no line measures it.
TEST(FeaturesGaps, AResonanceInAGapOfTheLinesIsNotReported) {
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  chain_pairs(three_mass(), zeros, poles);
  frf::Frf frf = exact_frf(three_mass(), false);
  frf.coherence.assign(frf.freq_hz.size(), 0.99);
  const double gap = std::max(2.0 * poles[0].zeta, 0.05);
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (std::abs(kTwoPi * frf.freq_hz[i] / poles[0].omega - 1.0) < gap) frf.coherence[i] = 0.1;
  }
  const frf::Features f = frf::extract_features(frf, {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  ASSERT_EQ(f.resonances.size(), 1U) << f.model_selection;
  EXPECT_NEAR(f.resonances[0].omega_rad_s / poles[1].omega, 1.0, 1e-9);
  EXPECT_NEAR(f.resonances[0].zeta / poles[1].zeta, 1.0, 1e-7);
  ASSERT_EQ(f.anti_resonances.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(f.anti_resonances[i].omega_rad_s / zeros[i].omega, 1.0, 1e-9) << i;
    EXPECT_NEAR(f.anti_resonances[i].zeta / zeros[i].zeta, 1.0, 1e-7) << i;
  }
  EXPECT_FALSE(f.collocated);
  const bool warned = std::any_of(f.warnings.begin(), f.warnings.end(), [](const std::string& w) {
    return w.find("lies in a gap of the lines used") != std::string::npos;
  });
  EXPECT_TRUE(warned);
}

// A two-mass FRF (coherence 0.99) with a spike ×1000 on five lines of coherence 0.55 at 12 Hz:
// taller than the real pair's notch-to-peak, but on lines of little weight.
TEST(FeaturesEvidence, ARealPairOutranksASpikeOnLowCoherenceLines) {
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  chain_pairs(two_mass(), zeros, poles);
  frf::Frf frf = exact_frf(two_mass(), false);
  frf.coherence.assign(frf.freq_hz.size(), 0.99);
  const auto at = static_cast<std::size_t>(
      std::lower_bound(frf.freq_hz.begin(), frf.freq_hz.end(), 12.0) - frf.freq_hz.begin());
  for (std::size_t i = at - 2; i <= at + 2; ++i) {
    frf.G[i] *= 1000.0;
    frf.coherence[i] = 0.55;
  }
  const frf::Features f = frf::extract_features(frf, {});
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;
  ASSERT_GE(f.anti_resonances.size(), 1U) << f.model_selection;
  ASSERT_GE(f.resonances.size(), 1U) << f.model_selection;
  const frf::Section& z = f.anti_resonances[0];
  const frf::Section& p = f.resonances[0];
  EXPECT_NEAR(z.omega_rad_s / zeros[0].omega, 1.0, 1e-3) << f.model_selection;
  EXPECT_NEAR(p.omega_rad_s / poles[0].omega, 1.0, 1e-3) << f.model_selection;
  std::cout << "  evidence: anti-resonance " << z.evidence << ", resonance " << p.evidence;
  for (const auto* list : {&f.anti_resonances, &f.resonances}) {
    for (std::size_t i = 1; i < list->size(); ++i) {
      std::cout << ", spurious at " << (*list)[i].freq_hz << " Hz " << (*list)[i].evidence;
      EXPECT_GT(std::min(z.evidence, p.evidence), (*list)[i].evidence);
    }
  }
  std::cout << "\n";
  EXPECT_LE(std::max(z.evidence_rank, p.evidence_rank), 2);
}

}  // namespace
