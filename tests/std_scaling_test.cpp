// SPDX-License-Identifier: GPL-3.0-or-later
// How long to measure (issue 15, docs/MATH.md §14): `--target-error` takes the parameters' std
// to go as 1/√T, T the record length; the 1/√(T·SNR) (SNR the output's power ratio) is
// checked here against
// simulations of the thesis's Fig 2.10 three-mass plant (foh, linear chirp 0.1–20 Hz, LPM and the
// Ceres fit as identify does), each parameter's std averaged over three noise seeds.
//
// Measured at 40 dB with the LPM refined by its fit's poles (docs/MATH.md §6.6): 120 s against
// 480 s divides the std by 1.92–2.24 over the seven parameters, 2.09 on average, as 1/√T has it.
// From 30 s to 120 s it is 1.52–1.75, 1.65 on average, and 6.02 dB more SNR on 30 s gives the
// same, 1.54–1.71, 1.63 on average: T and the SNR act alike, as 1/√(T·SNR) has it, but on short or
// noisy records the std falls more slowly than that, because the analysis band (lines with a
// relative std ≤ 0.1, docs/MATH.md §7.1) and the lines near the anti-resonances grow with T·SNR.
// (Before the refinement 30 → 120 s gave 1.97 and 6 dB 1.59: the plain LPM's own error on a
// 30 s sweep, 8–23 % of the 40 dB std noise-free, now 0.3–3 %, was a floor that did not scale
// with the noise.) So `--target-error`'s record factor, which takes 1/√T, is optimistic below
// about 120 s of record (docs/MATH.md §14).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "match/pipeline.hpp"
#include "random_plants.hpp"

namespace {

const match::ThreeMassParams kFig210{
    .J_m = 6e-3, .J_g = 0.03, .J_l = 0.06, .k_g = 5.0, .k_l = 5.0, .d_g = 0.03, .d_l = 0.03};

/// Each parameter's std, averaged over noise seeds 1–3, of a chirp of `duration_s` at `snr_db`.
std::vector<double> mean_std(double duration_s, double snr_db) {
  std::vector<double> sum(7, 0.0);
  constexpr int kSeeds = 3;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const frfkit::test::Chirp c{.f0_hz = 0.1,
                                .f1_hz = 20.0,
                                .duration_s = duration_s,
                                .snr_db = snr_db,
                                .hold = frf::Hold::foh,
                                .noise_seed = seed};
    match::MatchOptions o;
    o.model = match::ModelType::three_mass;
    const match::MatchOutcome r = match::match_frf(frfkit::test::chirp_lpm(kFig210, c), o);
    EXPECT_EQ(r.status, match::MatchStatus::ok) << r.message;
    if (r.fit.std.size() != sum.size()) return sum;
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += r.fit.std[k].second / kSeeds;
  }
  return sum;
}

TEST(StdScaling, FourTimesTheRecordOrSixDecibelsMoreDoTheSameAndLongRecordsHalveTheStd) {
  const std::vector<double> base = mean_std(30.0, 40.0);
  const std::vector<double> longer = mean_std(120.0, 40.0);
  const std::vector<double> cleaner = mean_std(30.0, 46.02);
  const std::vector<double> longest = mean_std(480.0, 40.0);
  double mean_longer = 0.0, mean_cleaner = 0.0, mean_longest = 0.0;
  const auto n = static_cast<double>(base.size());
  for (std::size_t k = 0; k < base.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(longer[k] / longest[k], 2.0, 0.3);  // three seeds: ±15 % a parameter
    mean_longer += base[k] / longer[k] / n;
    mean_cleaner += base[k] / cleaner[k] / n;
    mean_longest += longer[k] / longest[k] / n;
  }
  EXPECT_NEAR(mean_longest, 2.09, 0.1);         // 1/√T
  EXPECT_NEAR(mean_longer, 1.65, 0.1);          // the analysis band still growing
  EXPECT_NEAR(mean_cleaner, mean_longer, 0.1);  // T and the SNR's power ratio alike
}

}  // namespace
