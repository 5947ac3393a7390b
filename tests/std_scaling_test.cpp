// SPDX-License-Identifier: GPL-3.0-or-later
// How long to measure (issue 15, docs/MATH.md §14): `--target-error` takes the parameters' std
// to go as 1/√T, T the record length; the 1/√(T·SNR) (SNR the output's power ratio) is
// checked here against
// simulations of the thesis's Fig 2.10 three-mass plant (foh, linear chirp 0.1–20 Hz, LPM and the
// Ceres fit as identify does), each parameter's std averaged over three noise seeds.
//
// Measured (30 s against 120 s at 40 dB): the ratio is 1.63–2.31 over the seven parameters,
// 1.97 on average, as 1/√T has it. Against SNR it is not: 6.02 dB more gives 1.48–1.71, 1.59 on
// average, and 40 → 60 dB only 3.0× for J_m. Two floors that do not scale with the noise cause
// it: the weight floor ε = 0.3 % (frf::log_weight; lines better than that all weigh as 0.3 %) and
// the LPM's own error on a 30 s sweep (noise-free, the std is 8–23 % of the 40 dB one). So
// `--target-error` says how much longer a record must be, and not how much more amplitude.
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

TEST(StdScaling, FourTimesTheRecordHalvesEveryStdButSixDecibelsDoNot) {
  const std::vector<double> base = mean_std(30.0, 40.0);
  const std::vector<double> longer = mean_std(120.0, 40.0);
  const std::vector<double> cleaner = mean_std(30.0, 46.02);
  double mean_longer = 0.0, mean_cleaner = 0.0;
  for (std::size_t k = 0; k < base.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(base[k] / longer[k], 2.0, 0.4);  // three seeds: ±20 % a parameter
    mean_longer += base[k] / longer[k] / static_cast<double>(base.size());
    mean_cleaner += base[k] / cleaner[k] / static_cast<double>(base.size());
  }
  EXPECT_NEAR(mean_longer, 2.0, 0.1);
  EXPECT_NEAR(mean_cleaner, 1.59, 0.1);  // not 2: the floors of the header comment
}

}  // namespace
