// SPDX-License-Identifier: GPL-3.0-or-later
// match::refine_by_poles (docs/MATH.md §6.6): an LPM estimate refined by the poles of its own
// lumped fit, checked against the plant's true poles, and the cases it leaves alone.
#include "match/pole_refinement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "frf/chain.hpp"
#include "frf/lpm.hpp"
#include "frf/modes.hpp"
#include "match/pipeline.hpp"
#include "random_plants.hpp"

namespace {

const match::ThreeMassParams kFig210{
    .J_m = 6e-3, .J_g = 0.03, .J_l = 0.06, .k_g = 5.0, .k_l = 5.0, .d_g = 0.03, .d_l = 0.03};

/// The noise-free 60 s foh chirp 0.1–20 Hz on Fig 2.10, estimated with `poles`.
frf::Frf fig_2_10(const std::vector<frf::Mode>& poles) {
  static const frf::RunResult run = [] {
    frf::ChirpOptions c;
    c.f0_hz = 0.1;
    c.f1_hz = 20.0;
    c.duration_s = 60.0;
    frf::LtiPlant lti(frf::decoupled_state_space(kFig210.chain()), frf::kChainOutputs,
                      {.sample_rate_hz = frfkit::test::kFs, .hold = frf::Hold::foh});
    return frf::run_experiment(lti, frf::chirp(c, frfkit::test::kFs), {});
  }();
  frf::LpmOptions o;
  o.f0_hz = 0.1;
  o.f1_hz = 20.0;
  o.poles = poles;
  frf::Frf g = frf::lpm(run.log.column("tau_m"), run.log.column("acc_m"), frfkit::test::kFs, o);
  g.set_meta("input", "tau_m");
  g.set_meta("output", "acc_m");
  g.set_meta("hold", "foh");
  return g;
}

TEST(PoleRefinement, FindsThePlantsOwnPolesFromItsFirstEstimate) {
  // Measured: one pass with the first fit's poles (ω within 1.8e-6 and 3.6e-6 of the true ones,
  // ζ within 2.8e-4 and 3.2e-5), whose refit moved them by less than 1 % of ζω: converged. The
  // worst parameter error of the three-mass fit falls from 3.1e-4 (J_l, plain) to 3.3e-6.
  const match::RefinedEstimate r = match::refine_by_poles(fig_2_10({}), fig_2_10);
  EXPECT_EQ(r.model, "three_mass");
  EXPECT_EQ(r.note, "converged");
  EXPECT_GE(r.passes, 1);
  const std::vector<frf::Mode> truth = frf::poles(frf::physical_state_space(kFig210.chain()));
  ASSERT_EQ(r.poles.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(r.poles[i].omega_rad_s / truth[i].omega_rad_s, 1.0, 4e-6) << i;
    EXPECT_NEAR(r.poles[i].zeta / truth[i].zeta, 1.0, 3.5e-4) << i;
  }
  EXPECT_TRUE(frf::find_meta(r.frf.metadata, "lpm_poles").has_value());
  match::MatchOptions o;
  o.model = match::ModelType::three_mass;
  const auto worst = [&](const frf::Frf& g) {
    const match::MatchOutcome m = match::match_frf(g, o);
    EXPECT_EQ(m.status, match::MatchStatus::ok) << m.message;
    const auto got = match::named_parameters(m.fit.model);
    const auto want = match::named_parameters(kFig210);
    double e = 0.0;
    for (std::size_t k = 0; k < got.size(); ++k) {
      e = std::max(e, std::abs(got[k].second / want[k].second - 1.0));
    }
    return e;
  };
  EXPECT_GT(worst(fig_2_10({})), 2.5e-4);
  EXPECT_LT(worst(r.frf), 4e-6);
}

TEST(PoleRefinement, AnEstimateNoLumpedModelTakesComesBackUnchanged) {
  frf::Frf link = fig_2_10({});
  link.set_meta("output", "acc_l");
  const match::RefinedEstimate r = match::refine_by_poles(link, fig_2_10);
  EXPECT_EQ(r.passes, 0);
  EXPECT_TRUE(r.poles.empty());
  EXPECT_EQ(r.note.rfind("the estimate cannot be matched: the FRF is of acc_l", 0), 0U) << r.note;
  EXPECT_EQ(r.frf.G, link.G);
}

}  // namespace
