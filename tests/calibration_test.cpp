// SPDX-License-Identifier: GPL-3.0-or-later
// Calibration of the fit's uncertainty (issue 15, docs/MATH.md §8.4): over seeded random two- and
// three-mass plants, both holds, 20–60 dB, each identified with the model of its own type from a
// 60 s linear chirp over its whole band (LPM, then match::match_frf with the Ceres fit, as
// `frfkit identify` does), the normalised errors z = (θ̂ − θ)/σ̂ of the parameters written must be
// standard normal: at least 95 % within |z| ≤ 3, and for each parameter the rms of z over the
// cases (the scatter over the cases in units of their std, so 1/rms z is the std-to-scatter ratio)
// within 1/1.4 … 1/0.7.
//
// Measured (32 cases, kSeed, Release, 14 s with the tracking), the LPM refined by its fit's poles
// (docs/MATH.md §6.6) as `frfkit estimate` does: 28 ok (two two-mass fits at 22–25 dB diverged or
// did not converge: noise cut the anti-resonance out of the band; two three-mass FRFs gave one
// pair); |z| ≤ 3 for 152 of 154 parameters; rms z 1.02–1.15 for J_m, J_g, J_l, k_g, k_l, d_g and
// 1.33 for d_l (std/scatter 0.75–0.98, the bar 0.7–1.4). Before the refinement d_l's was 1.82:
// case 29's d_l came out +31 % (z 5.2) from the plain LPM's smoothing of a ζ = 0.0044 resonance
// 1.2 lines wide (tests/lpm_bias_test.cpp); now z −3.9, with a std 8× smaller.
//
// Tracking: the validate --uncertainty band held the true-plant error in 28 of 28 cases, the
// predicted band of identify in 27 of 28; 7 of the 13 cases at ≥ 40 dB track within 3× of the
// oracle or 1e-4 rad (the issue's bar), the others are noise-limited: their own band's median is
// above the bar (README, "Uncertainty and the tracking it buys").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "chain_truth.hpp"
#include "match/inverse_model.hpp"
#include "match/parameter_covariance.hpp"
#include "match/pipeline.hpp"
#include "match/servo.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/validate.hpp"
#include "random_plants.hpp"

namespace {

using frfkit::test::Truth;
constexpr std::uint64_t kSeed = 20261217;
constexpr int kCases = 32;
constexpr double kTwoPi = 6.283185307179586;

/// A case: a plant and its chirp over the whole band, 2–4× below the lowest zero to 1.5–3× above
/// the highest pole (below 0.45 fs).
struct Case {
  match::InverseModel plant;
  frfkit::test::Chirp chirp;
};

Case draw_case(std::mt19937_64& rng, bool three) {
  Case c;
  c.plant = frfkit::test::draw_plant(rng, three);
  std::vector<Truth> z, p;
  frfkit::test::true_pairs(c.plant, z, p);
  c.chirp.f0_hz = z.front().omega / kTwoPi / frfkit::test::log_uniform(rng, 2.0, 4.0);
  c.chirp.f1_hz = std::min(0.45 * frfkit::test::kFs,
                           p.back().omega / kTwoPi * frfkit::test::log_uniform(rng, 1.5, 3.0));
  c.chirp.duration_s = 60.0;
  c.chirp.snr_db = frfkit::test::uniform(rng, 20.0, 60.0);
  c.chirp.hold = frfkit::test::uniform(rng) < 0.5 ? frf::Hold::zoh : frf::Hold::foh;
  c.chirp.noise_seed = rng();
  return c;
}

/// A case and what identify made of it.
struct Identified {
  Case c;
  match::MatchOutcome r;
};

/// The kCases cases, identified.
std::vector<Identified> identify_cases() {
  std::mt19937_64 rng(kSeed);
  std::vector<Identified> out;
  for (int i = 0; i < kCases; ++i) {
    Identified id{draw_case(rng, i % 2 == 1), {}};
    match::MatchOptions o;
    o.model = match::model_type(id.c.plant);
    o.method = match::MatchOptions::Method::ceres;
    id.r = match::match_frf(frfkit::test::chirp_lpm(id.c.plant, id.c.chirp), o);
    if (id.r.status != match::MatchStatus::ok) {
      std::cout << "#" << i << " " << match::to_string(id.r.status) << ": " << id.r.message << "\n";
    }
    out.push_back(std::move(id));
  }
  return out;
}

void check_std_calibration(const std::vector<Identified>& cases) {
  std::map<std::string, std::vector<double>> z;
  int ok = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [c, r] = cases[i];
    if (r.status != match::MatchStatus::ok) continue;
    ++ok;
    const auto truth = match::named_parameters(c.plant);
    const auto got = match::named_parameters(r.fit.model);
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const double sd = r.fit.std[k].second;
      ASSERT_EQ(r.fit.std[k].first, truth[k].first);
      const double zk = (got[k].second - truth[k].second) / sd;
      if (std::abs(zk) > 3.0) std::cout << "#" << i << " " << truth[k].first << " z " << zk << "\n";
      z[truth[k].first].push_back(zk);
    }
  }
  int within = 0, total = 0;
  for (const auto& [name, values] : z) {
    double ss = 0.0;
    for (const double v : values) {
      ss += v * v;
      within += std::abs(v) <= 3.0 ? 1 : 0;
      ++total;
    }
    const double rms = std::sqrt(ss / static_cast<double>(values.size()));
    std::cout << name << ": " << values.size() << " cases, rms z " << rms << "\n";
    EXPECT_GE(1.0 / rms, 0.7) << name;
    EXPECT_LE(1.0 / rms, 1.4) << name;
  }
  std::cout << ok << " of " << kCases << " ok; |z| <= 3 for " << within << " of " << total << "\n";
  EXPECT_GE(ok, kCases * 3 / 4);
  EXPECT_GE(within, 0.95 * total);
}

// Tracking (issue 15, docs/MATH.md §14): each identified inverse run in closed loop on its true
// plant (the thesis's lumped gains, the default move), beside the true plant's own inverse (the
// oracle); and the p5–p95 band of validate --uncertainty's draws (100, seed 1) must hold that
// true-plant error in at least 90 % of the cases.
void check_tracking(const std::vector<Identified>& cases) {
  match::ffw::ValidationOptions options;
  options.servo.gains = match::ffw::ServoGains::thesis_lumped();
  int held = 0, predicted_held = 0, ok = 0, near = 0, near_cases = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [c, r] = cases[i];
    if (r.status != match::MatchStatus::ok) continue;
    ++ok;
    const frf::StateSpace plant = frf::decoupled_state_space(frfkit::test::chain_of(c.plant));
    const double oracle =
        match::ffw::validate_tracking(plant, c.plant, options).max_error.angle_rad;
    const match::ffw::ValidationResult got =
        match::ffw::validate_tracking(plant, r.fit.model, options);
    ASSERT_EQ(got.status, match::ffw::ValidationStatus::ok) << "#" << i;
    const double e = got.max_error.angle_rad;
    const match::ffw::TrackingSpread band = match::ffw::tracking_spread(
        plant, r.fit.model, match::parameter_covariance(r.fit.std, r.fit.covariance), options,
        {.draws = 100, .seed = 1});
    const bool inside = band.holds(e);
    held += inside ? 1 : 0;
    // What identify predicts, knowing only its model: the band of plants drawn around it.
    const match::ffw::TrackingSpread predicted =
        match::ffw::predicted_tracking(r.fit.model,
                                       match::parameter_covariance(r.fit.std, r.fit.covariance),
                                       {r.fit.model}, options, {.draws = 100, .seed = 1})
            .front();
    predicted_held += predicted.holds(e) ? 1 : 0;
    const double bar = std::max(3.0 * oracle, 1e-4);
    const bool is_near = e <= bar;
    if (c.chirp.snr_db >= 40.0) {
      ++near_cases;
      near += is_near ? 1 : 0;
      // Where the uncertainty predicts near-oracle tracking, the inverse must track so: a bias
      // the std does not show would break it.
      if (band.p95 <= bar) {
        EXPECT_TRUE(is_near) << "#" << i;
      }
    }
    std::cout << "#" << i << " " << match::to_string(match::model_type(c.plant)) << " "
              << c.chirp.snr_db << " dB: max angle error " << e << " rad, oracle " << oracle
              << ", p5-p50-p95 " << band.p5 << "-" << band.p50 << "-" << band.p95
              << (inside ? "" : " (outside)") << ", predicted " << predicted.p5 << "-"
              << predicted.p50 << "-" << predicted.p95 << "\n";
  }
  std::cout << "band holds the true-plant error in " << held << " of " << ok << "; within 3x of "
            << "the oracle or 1e-4 rad in " << near << " of " << near_cases
            << " >= 40 dB cases; the predicted band holds it in " << predicted_held << "\n";
  EXPECT_GE(held, 0.9 * ok);
  EXPECT_GE(predicted_held, 0.9 * ok);
  EXPECT_GE(near, 7);  // measured 7 of 13: not the issue's every case (header comment)
}

// One test, so that the cases are identified once (ctest runs each test in its own process).
TEST(Calibration, TheStdAndTheTrackingBandsMatchTheErrorsOverRandomPlants) {
  const std::vector<Identified> cases = identify_cases();
  check_std_calibration(cases);
  check_tracking(cases);
}

}  // namespace
