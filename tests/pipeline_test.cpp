// SPDX-License-Identifier: GPL-3.0-or-later
// match::match_frf at library level (docs/MATH.md §8): the strategy-aware two-mass fit on a plant
// with several pairs keeps the strategy's closed-form match.
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "chain_truth.hpp"
#include "frf/error.hpp"
#include "frf/frf.hpp"
#include "match/closed_form.hpp"
#include "match/params.hpp"
#include "match/pipeline.hpp"

namespace {

const match::ThreeMassParams kFig210{0.006, 0.030, 0.060, 5.0, 5.0, 0.030, 0.030};
const match::TwoMassParams kFig27{0.006, 0.030, 5.0, 0.030};

// The motor FRF of `G` on a 60 s record's grid k/60 Hz, 0.1–20 Hz, times 1 + 0.01 n with n
// seeded standard complex normal noise; coherence 1/(1 + 10⁻⁴), consistent with it.
template <typename Plant>
frf::Frf noisy_frf(const Plant& p, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, std::sqrt(0.5));
  frf::Frf f;
  for (int k = 6; k <= 1200; ++k) {
    const double hz = k / 60.0;
    f.freq_hz.push_back(hz);
    const std::complex<double> e(n(rng), n(rng));
    f.G.push_back(p.motor_frf({0.0, 2.0 * std::numbers::pi * hz}) * (1.0 + 0.01 * e));
    f.coherence.push_back(1.0 / (1.0 + 1e-4));
  }
  return f;
}

TEST(Pipeline, TwoMassLowestPairFitOnAThreeMassPlantIsTheClosedFormOfItsLowestPair) {
  // The truth's undamped lowest pair.
  match::ThreeMassParams undamped = kFig210;
  undamped.d_g = undamped.d_l = 0.0;
  std::vector<frfkit::test::Truth> zeros, poles;
  frfkit::test::chain_pairs(undamped.chain(), zeros, poles);
  ASSERT_EQ(zeros.size(), 2U);
  ASSERT_EQ(poles.size(), 2U);
  const match::TwoMassMatch want =
      match::closed_form_two_mass({1.0 / kFig210.total_inertia(), zeros[0].omega, poles[0].omega});
  ASSERT_EQ(want.status, match::MatchStatus::ok);

  match::MatchOptions o;  // method ceres by default
  o.model = match::ModelType::two_mass;
  o.strategy = match::Strategy::lowest_pair;
  ASSERT_EQ(o.method, match::MatchOptions::Method::ceres);
  const match::MatchOutcome r = match::match_frf(noisy_frf(kFig210, 7), o);
  ASSERT_EQ(r.status, match::MatchStatus::ok) << r.message;
  EXPECT_EQ(r.fit.start, "closed_form");
  EXPECT_TRUE(r.strategy_fit);
  EXPECT_NE(r.fit_message.find("fit of the damping only"), std::string::npos) << r.fit_message;
  const auto& got = std::get<match::TwoMassParams>(r.fit.model);
  EXPECT_NEAR(got.J_m, want.params.J_m, 0.03 * want.params.J_m);
  EXPECT_NEAR(got.J_g, want.params.J_g, 0.03 * want.params.J_g);
  EXPECT_NEAR(got.k_g, want.params.k_g, 0.03 * want.params.k_g);
  EXPECT_GT(got.d_g, 0.0);
  // The band stops between the lowest pole and the next zero.
  const double cut_hz = std::sqrt(poles[0].omega * zeros[1].omega) / (2.0 * std::numbers::pi);
  EXPECT_NEAR(r.fit.band_hi_hz, cut_hz, 0.05 * cut_hz);
}

TEST(Pipeline, EveryStrategyOnAThreeMassPlantFitsOnlyTheDamping) {
  const frf::Frf frf = noisy_frf(kFig210, 11);
  for (const auto s : {match::Strategy::lowest_pair, match::Strategy::terminal_pair,
                       match::Strategy::highest_pair}) {
    match::MatchOptions o;
    o.strategy = s;
    const match::MatchOutcome r = match::match_frf(frf, o);
    ASSERT_EQ(r.status, match::MatchStatus::ok) << r.message;
    EXPECT_TRUE(r.strategy_fit);
    EXPECT_DOUBLE_EQ(std::get<match::TwoMassParams>(r.fit.model).J_m, r.two_mass_start.params.J_m);
    EXPECT_DOUBLE_EQ(std::get<match::TwoMassParams>(r.fit.model).k_g, r.two_mass_start.params.k_g);
  }
}

TEST(Pipeline, TwoMassPlantGetsTheFullFitAndThreeMassItsTruth) {
  match::MatchOptions o;
  const match::MatchOutcome two = match::match_frf(noisy_frf(kFig27, 3), o);
  ASSERT_EQ(two.status, match::MatchStatus::ok) << two.message;
  EXPECT_FALSE(two.strategy_fit);
  EXPECT_NEAR(std::get<match::TwoMassParams>(two.fit.model).J_m, kFig27.J_m, 0.03 * kFig27.J_m);
  EXPECT_NEAR(std::get<match::TwoMassParams>(two.fit.model).k_g, kFig27.k_g, 0.03 * kFig27.k_g);
  o.model = match::ModelType::three_mass;
  const match::MatchOutcome three = match::match_frf(noisy_frf(kFig210, 3), o);
  ASSERT_EQ(three.status, match::MatchStatus::ok) << three.message;
  EXPECT_NEAR(std::get<match::ThreeMassParams>(three.fit.model).J_l, kFig210.J_l,
              0.03 * kFig210.J_l);
  EXPECT_NEAR(std::get<match::ThreeMassParams>(three.fit.model).k_l, kFig210.k_l,
              0.03 * kFig210.k_l);
}

// Without a fit the final result is the closed form's: its parameters, no iterations, no std, the
// features' band, and rms errors at least the data's noise (1 % complex: 0.01·√½ in ln-magnitude,
// 0.061 dB rms).
TEST(Pipeline, AClosedFormMatchIsAResultWithoutIterations) {
  match::MatchOptions o;
  o.method = match::MatchOptions::Method::closed_form;
  const match::MatchOutcome r = match::match_frf(noisy_frf(kFig27, 5), o);
  ASSERT_EQ(r.status, match::MatchStatus::ok) << r.message;
  EXPECT_EQ(r.fit.status, match::MatchStatus::ok);
  EXPECT_EQ(r.fit.message, r.message);
  const auto& p = std::get<match::TwoMassParams>(r.fit.model);
  EXPECT_EQ(p.J_m, r.two_mass_start.params.J_m);
  EXPECT_EQ(p.k_g, r.two_mass_start.params.k_g);
  EXPECT_EQ(p.d_g, r.two_mass_start.params.d_g);
  EXPECT_EQ(r.fit.iterations, 0);
  EXPECT_TRUE(r.fit.std.empty());
  EXPECT_EQ(r.fit.band_lo_hz, r.features.band_lo_hz);
  EXPECT_EQ(r.fit.band_hi_hz, r.features.band_hi_hz);
  EXPECT_GT(r.fit.rms_db, 0.05);
  const frf::ModelFile file = match::model_file(r, o);
  EXPECT_EQ(file.start, "features");
  EXPECT_EQ(file.method, "closed_form");
  EXPECT_EQ(file.rms_db, r.fit.rms_db);
  EXPECT_FALSE(file.has_delay || file.has_friction);
}

TEST(Pipeline, OptionsAreValidated) {
  match::MatchOptions o;
  o.method = match::MatchOptions::Method::closed_form;
  o.delay = true;
  EXPECT_THROW(o.validate(), frf::InputError);
  o.delay = false;
  o.min_coherence = 1.5;
  EXPECT_THROW(o.validate(), frf::InputError);
}

}  // namespace
