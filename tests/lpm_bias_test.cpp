// SPDX-License-Identifier: GPL-3.0-or-later
// One suspect of issue 15's bias, ruled in: LPM's bias at lightly damped resonances, where the
// local polynomials bend over a peak about one line wide and the ringing of that mode at the
// record's ends is a transient they cannot follow either (docs/MATH.md §6.6, §8.4).
//
// The plant of the calibration set's case 29 (tests/calibration_test.cpp, its parameters to six
// digits): a three-mass chain with a first resonance at 2.30 Hz, ζ 0.0044 (1.2 lines of a 75 s
// padded record in its half-power band 2ζf·T; the mode rings with a time constant of 16 s), foh,
// a 60 s linear chirp 0.79–38.7 Hz. Measured, the full three-mass fit of:
// - the noise-free plain LPM estimate: d_l +1.32 %, J_l −0.028 %, k_l −0.021 %;
// - the same refined by its own fit's poles (match::refine_by_poles): d_l −0.013 %, every other
//   parameter within 6e-6;
// - at 51.3 dB over noise seeds 1–5, d_l's error: plain −3.4 … +23.7 %, rms 12.6 %, mean +8.3 %
//   (each 1–4 of its own std of 5–11 %); refined −0.3 … +1.6 %, rms 1.1 %, mean +0.95 % (std
//   0.4–1.1 %).
// Where the resonance holds a few lines it is harmless either way (the Fig 2.7 test below).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "match/pipeline.hpp"
#include "random_plants.hpp"

namespace {

const match::ThreeMassParams kCase29{.J_m = 0.00300366,
                                     .J_g = 0.0721767,
                                     .J_l = 0.0124046,
                                     .k_g = 34.24,
                                     .k_l = 2.22048,
                                     .d_g = 0.02095,
                                     .d_l = 0.00135862};

frfkit::test::Chirp case29_chirp(double snr_db, std::uint64_t seed) {
  return {.f0_hz = 0.794101,
          .f1_hz = 38.6501,
          .duration_s = 60.0,
          .snr_db = snr_db,
          .hold = frf::Hold::foh,
          .noise_seed = seed};
}

/// The three-mass fit (as identify does) of the case's LPM estimate, plain or refined.
match::ThreeMassParams fitted(const frfkit::test::Chirp& c, bool refine) {
  match::MatchOptions o;
  o.model = match::ModelType::three_mass;
  const match::MatchOutcome r = match::match_frf(frfkit::test::chirp_lpm(kCase29, c, refine), o);
  EXPECT_EQ(r.status, match::MatchStatus::ok) << r.message;
  return std::get<match::ThreeMassParams>(r.fit.model);
}

TEST(LpmBias, ANarrowResonanceBiasesTheLinkDampingUnlessItsPolesAreKnown) {
  const frfkit::test::Chirp c = case29_chirp(200.0, 1);
  const match::ThreeMassParams plain = fitted(c, false);
  EXPECT_NEAR(plain.d_l / kCase29.d_l - 1.0, 0.0132, 0.001);
  const match::ThreeMassParams refined = fitted(c, true);
  EXPECT_NEAR(refined.d_l / kCase29.d_l, 1.0, 2e-4);
  EXPECT_NEAR(refined.J_l / kCase29.J_l, 1.0, 1e-5);
  EXPECT_NEAR(refined.k_l / kCase29.k_l, 1.0, 1e-5);
  EXPECT_NEAR(refined.d_g / kCase29.d_g, 1.0, 1e-5);
}

TEST(LpmBias, WithNoiseTheRefinedLinkDampingIsTenTimesCloser) {
  constexpr int kSeeds = 5;
  double plain = 0.0, refined = 0.0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const frfkit::test::Chirp c = case29_chirp(51.3, seed);
    plain += std::pow(fitted(c, false).d_l / kCase29.d_l - 1.0, 2) / kSeeds;
    refined += std::pow(fitted(c, true).d_l / kCase29.d_l - 1.0, 2) / kSeeds;
  }
  EXPECT_GT(std::sqrt(plain), 0.11);
  EXPECT_LT(std::sqrt(refined), 0.012);
}

TEST(LpmBias, ALightlyDampedResonanceKeepsItsDampingToAThousandth) {
  // Fig 2.7's two-mass plant with ζ_p cut to 0.0095 and 0.0047 (d_g 0.003, 0.0015), foh, chirps
  // 0.5–20 Hz of 30 s and 60 s: 1.4–5.7 lines in the half-power band. Measured (plain, before
  // the refinement): d_g within 0.086 %, J_g and k_g within 0.0034 %.
  for (const double d_g : {0.003, 0.0015}) {
    const match::TwoMassParams truth{.J_m = 6e-3, .J_g = 0.03, .k_g = 5.0, .d_g = d_g};
    for (const double duration_s : {30.0, 60.0}) {
      SCOPED_TRACE(testing::Message() << "d_g " << d_g << ", " << duration_s << " s");
      const frfkit::test::Chirp c{.f0_hz = 0.5,
                                  .f1_hz = 20.0,
                                  .duration_s = duration_s,
                                  .snr_db = 200.0,
                                  .hold = frf::Hold::foh,
                                  .noise_seed = 1};
      match::MatchOptions o;
      o.model = match::ModelType::two_mass;
      const match::MatchOutcome r = match::match_frf(frfkit::test::chirp_lpm(truth, c), o);
      ASSERT_EQ(r.status, match::MatchStatus::ok) << r.message;
      const auto& got = std::get<match::TwoMassParams>(r.fit.model);
      EXPECT_NEAR(got.d_g / truth.d_g, 1.0, 1e-3);
      EXPECT_NEAR(got.J_g / truth.J_g, 1.0, 5e-5);
      EXPECT_NEAR(got.k_g / truth.k_g, 1.0, 5e-5);
      EXPECT_NEAR(got.J_m / truth.J_m, 1.0, 5e-5);
    }
  }
}

}  // namespace
