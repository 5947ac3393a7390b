// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end accuracy on simulated logs with known truth (issue 3): a 60 s linear chirp
// 0.1–20 Hz at 1 kHz through the thesis's two-, three- and multi-mass plants with a zero- or
// first-order hold, 40 dB output noise (docs/MATH.md §6), estimated by the local polynomial method
// and passed to the feature extractor. The FRF is compared with the exact sampled-data FRF of
// the plant discretised with the log's hold; the pairs with the continuous plant's zeros and
// poles (eigenvalues, chain_truth.hpp); damping only for foh logs (a zoh inflates apparent
// damping, docs/MATH.md §6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/excitation.hpp"
#include "frf/features.hpp"
#include "frf/lpm.hpp"
#include "frf/lti_plant.hpp"
#include "frf/model_file.hpp"
#include "frf/sensor.hpp"
#include "frf/state_space.hpp"
#include "frf_error.hpp"

namespace {

using Complex = std::complex<double>;
using frfkit::test::Truth;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFs = 1000.0;
constexpr double kBandLo = 0.2, kBandHi = 20.0;

frf::Chain plant(const std::string& name) {
  return frf::read_plant_model(std::string(FRFKIT_DATASETS) + "/plants/" + name + ".json").chain;
}

struct Case {
  std::string plant;
  frf::Hold hold;
  std::uint64_t seed;
  /// Whether the FRF's median error is held to 1 %: the plants (Fig 2.7, Fig 2.10,
  /// Appendix D). On the stiff k_g = 65 sets the resonance peak near 18 Hz dominates the
  /// output's rms, so 40 dB leaves the rest of the band at a lower SNR (median about 1.1 %);
  /// their pairs are held to the same limits.
  bool median_target = true;
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
  return os << c.plant << (c.hold == frf::Hold::zoh ? " zoh" : " foh") << " seed " << c.seed;
}

double median_error(const frf::Frf& est, const frf::Chain& chain, frf::Hold hold) {
  return frfkit::test::median_error(est, chain, hold, kFs, kBandLo, kBandHi);
}

void expect_sections(const std::vector<frf::Section>& got, const std::vector<Truth>& want,
                     bool check_zeta, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i].omega_rad_s / want[i].omega, 1.0, 5e-3) << what << " " << i;
    if (check_zeta && want[i].zeta >= 0.02) {
      EXPECT_NEAR(got[i].zeta / want[i].zeta, 1.0, 0.2) << what << " " << i;
    }
  }
}

class Accuracy : public ::testing::TestWithParam<Case> {};

TEST_P(Accuracy, LpmFrfAndFeaturesMatchTheTruthAtFortyDb) {
  const Case& c = GetParam();
  const frf::Chain chain = plant(c.plant);
  frf::ChirpOptions chirp;
  chirp.f0_hz = 0.1;
  chirp.f1_hz = 20.0;
  chirp.duration_s = 60.0;
  const std::vector<double> tau = frf::chirp(chirp, kFs);
  std::vector<double> acc(tau.size());
  frf::LtiPlant sim(frf::decoupled_state_space(chain), frf::kChainOutputs,
                    {.sample_rate_hz = kFs, .hold = c.hold});
  sim.step(tau, {.acc_m = acc});
  frf::add_noise(acc, 40.0, c.seed);

  frf::LpmOptions lpm_options;
  lpm_options.f0_hz = chirp.f0_hz;
  lpm_options.f1_hz = chirp.f1_hz;
  const frf::Frf est = frf::lpm(tau, acc, kFs, lpm_options);
  const double err = median_error(est, chain, c.hold);
  if (c.median_target) {
    EXPECT_LE(err, 0.01);
  } else {
    EXPECT_LE(err, 0.015);
  }

  frf::FeatureOptions feature_options;
  feature_options.band_lo_hz = kBandLo;
  feature_options.band_hi_hz = kBandHi;
  const frf::Features f = frf::extract_features(est, feature_options);
  ASSERT_EQ(f.status, frf::Features::Status::ok) << f.message;

  // The truth: the pairs of the continuous plant with both zero and pole in the band. Poles
  // map exactly under sampling (docs/MATH.md §6); the zoh moves zeros by about 0.1 % and inflates
  // their apparent damping (42 % on Fig 2.7), so ζ is checked on foh logs only.
  std::vector<Truth> zeros;
  std::vector<Truth> poles;
  frfkit::test::chain_pairs(chain, zeros, poles);
  std::vector<Truth> z_in;
  std::vector<Truth> p_in;
  for (std::size_t i = 0; i < zeros.size(); ++i) {
    if (zeros[i].omega > kTwoPi * kBandLo && poles[i].omega < kTwoPi * kBandHi) {
      z_in.push_back(zeros[i]);
      p_in.push_back(poles[i]);
    }
  }
  const bool foh = c.hold == frf::Hold::foh;
  expect_sections(f.anti_resonances, z_in, foh, "anti-resonance, " + f.model_selection);
  expect_sections(f.resonances, p_in, foh, "resonance");
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* p : {"thesis_fig_2_7", "thesis_fig_2_10", "thesis_appendix_d_n5",
                        "thesis_appendix_b_kg65", "thesis_appendix_c_kg65"}) {
    for (const frf::Hold h : {frf::Hold::zoh, frf::Hold::foh}) {
      for (const std::uint64_t seed : {1U, 2U}) {
        out.push_back({p, h, seed, std::string(p).find("kg65") == std::string::npos});
      }
    }
  }
  return out;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.plant.substr(7) + (info.param.hold == frf::Hold::zoh ? "_zoh_" : "_foh_") +
         std::to_string(info.param.seed);
}

INSTANTIATE_TEST_SUITE_P(SimulatedLogs, Accuracy, ::testing::ValuesIn(cases()), case_name);

}  // namespace
