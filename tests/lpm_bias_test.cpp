// SPDX-License-Identifier: GPL-3.0-or-later
// One suspect of issue 15's bias, ruled out: LPM's bias at lightly damped resonances, where the
// local polynomial bends over a peak only a few lines wide. Noise-free (200 dB) LPM FRFs of the
// Fig 2.7 two-mass plant with its damping cut to ζ_p = 0.0095 and 0.0047 (d_g 0.003, 0.0015),
// foh, linear chirps 0.5–20 Hz of 30 s and 60 s: 1.4–5.7 lines in the resonance's half-power band
// 2ζf·T, and the full fit (as identify does) keeps every parameter. Measured: d_g within 0.086 %,
// J_g and k_g within 0.0034 %. Below about one line the features refuse the pair (no_pair_in_band
// or non_collocated) rather than pass on a biased one.
#include <gtest/gtest.h>

#include <cmath>

#include "match/pipeline.hpp"
#include "random_plants.hpp"

namespace {

TEST(LpmBias, ALightlyDampedResonanceKeepsItsDampingToAThousandth) {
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
