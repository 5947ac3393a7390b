// SPDX-License-Identifier: GPL-3.0-or-later
// Inverse models drawn from a fit's covariance and what they mean for tracking (docs/MATH.md §14):
// the draws have the covariance asked for, the spread of a model known exactly is its own run,
// and record_factor_for's factor brings the p95 to the target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "frf/error.hpp"
#include "match/parameter_covariance.hpp"
#include "match/servo.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/validate.hpp"

namespace {

using match::ffw::DrawOptions;

// The thesis's Fig 2.7 two-mass set (docs/MATH.md §2).
const match::TwoMassParams kTwoMass{.J_m = 6e-3, .J_g = 0.03, .k_g = 5.0, .d_g = 0.03};

/// A covariance of J_m, J_g, k_g (d_g held) with relative std 1 %, 2 %, 0.5 % and a
/// correlation 0.6 between J_g and k_g, plus a `delay_s` row the draws must ignore.
match::ParameterCovariance example_covariance() {
  const Eigen::Vector3d sd(0.01 * 6e-3, 0.02 * 0.03, 0.005 * 5.0);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = sd.asDiagonal() * Eigen::Matrix3d::Identity() * sd.asDiagonal();
  m(1, 2) = m(2, 1) = 0.6 * sd(1) * sd(2);
  m(3, 3) = 1e-6;
  return {{"J_m", "J_g", "k_g", "delay_s"}, m};
}

match::ffw::ValidationOptions thesis_run() {
  match::ffw::ValidationOptions o;
  o.servo.gains = match::ffw::ServoGains::thesis_lumped();
  return o;
}

TEST(DrawModels, LogParametersScatterWithTheCovarianceAskedFor) {
  constexpr int kDraws = 20000;
  const auto models = match::ffw::draw_models(
      kTwoMass, example_covariance(), {.draws = kDraws, .seed = 7, .covariance_scale = 0.25});
  Eigen::MatrixXd x(kDraws, 3);
  for (int n = 0; n < kDraws; ++n) {
    const auto& p = std::get<match::TwoMassParams>(models[static_cast<std::size_t>(n)]);
    EXPECT_EQ(p.d_g, kTwoMass.d_g);  // not named: held
    x.row(n) << std::log(p.J_m / kTwoMass.J_m), std::log(p.J_g / kTwoMass.J_g),
        std::log(p.k_g / kTwoMass.k_g);
  }
  const Eigen::RowVector3d mean = x.colwise().mean();
  const Eigen::MatrixXd c = (x.rowwise() - mean).transpose() * (x.rowwise() - mean) / (kDraws - 1);
  // Scale 1/4 halves each relative std: 0.5 %, 1 %, 0.25 %. Three sampling errors from 2e4
  // draws: 1.5 % of a std, 3 (1 − ρ²)/√n of a correlation (measured: −0.9 %, +0.06 %, −0.7 %;
  // 0.5999 and 0.0012).
  EXPECT_NEAR(std::sqrt(c(0, 0)), 0.005, 0.005 * 0.015);
  EXPECT_NEAR(std::sqrt(c(1, 1)), 0.010, 0.010 * 0.015);
  EXPECT_NEAR(std::sqrt(c(2, 2)), 0.0025, 0.0025 * 0.015);
  EXPECT_NEAR(c(1, 2) / std::sqrt(c(1, 1) * c(2, 2)), 0.6, 0.015);
  EXPECT_NEAR(c(0, 1) / std::sqrt(c(0, 0) * c(1, 1)), 0.0, 0.021);
  EXPECT_NEAR(mean(1), 0.0, 3.0 * 0.01 / std::sqrt(kDraws));
}

TEST(DrawModels, TheSameSeedGivesTheSameDirectionsAtEveryScale) {
  const auto a = match::ffw::draw_models(kTwoMass, example_covariance(), {.draws = 20, .seed = 3});
  const auto b = match::ffw::draw_models(kTwoMass, example_covariance(),
                                         {.draws = 20, .seed = 3, .covariance_scale = 4.0});
  for (std::size_t n = 0; n < a.size(); ++n) {
    const auto& pa = std::get<match::TwoMassParams>(a[n]);
    const auto& pb = std::get<match::TwoMassParams>(b[n]);
    EXPECT_NEAR(std::log(pb.J_g / kTwoMass.J_g), 2.0 * std::log(pa.J_g / kTwoMass.J_g), 1e-12);
  }
}

TEST(DrawModels, ImpossibleOptionsAreRefused) {
  EXPECT_THROW(match::ffw::draw_models(kTwoMass, example_covariance(), {.draws = 19}),
               frf::InputError);
  EXPECT_THROW(match::ffw::draw_models(kTwoMass, example_covariance(),
                                       {.draws = 20, .covariance_scale = 0.0}),
               frf::InputError);
  const match::ParameterCovariance other{{"delay_s"}, Eigen::MatrixXd::Identity(1, 1)};
  EXPECT_THROW(match::ffw::draw_models(kTwoMass, other, {}), frf::InputError);
}

TEST(TrackingSpread, AModelKnownExactlyHasItsOwnRunAsEveryQuantile) {
  const frf::StateSpace plant = frf::decoupled_state_space(kTwoMass.chain());
  const match::ffw::ValidationOptions o = thesis_run();
  const double own = match::ffw::validate_tracking(plant, kTwoMass, o).max_error.angle_rad;
  match::ParameterCovariance tiny = example_covariance();
  tiny.matrix *= 1e-24;
  const match::ffw::TrackingSpread s =
      match::ffw::tracking_spread(plant, kTwoMass, tiny, o, {.draws = 20});
  EXPECT_EQ(s.draws, 20U);
  EXPECT_EQ(s.unstable, 0U);
  for (const double q : {s.p5, s.p50, s.p95}) EXPECT_NEAR(q, own, 1e-9 * own);
}

TEST(TrackingSpread, ThePredictionOfSeveralInversesIsEachOnesRunOnTheDrawnPlants) {
  const match::ffw::ValidationOptions o = thesis_run();
  const match::TwoMassParams softer{.J_m = 6e-3, .J_g = 0.03, .k_g = 4.8, .d_g = 0.03};
  const DrawOptions draw{.draws = 21, .seed = 4};
  const std::vector<match::ffw::TrackingSpread> both =
      match::ffw::predicted_tracking(kTwoMass, example_covariance(), {kTwoMass, softer}, o, draw);
  ASSERT_EQ(both.size(), 2U);
  const std::vector<match::InverseModel> plants =
      match::ffw::draw_models(kTwoMass, example_covariance(), draw);
  for (std::size_t i = 0; i < 2; ++i) {
    const match::InverseModel inverse = i == 0 ? match::InverseModel(kTwoMass) : softer;
    // The median of 21 runs is the 11th smallest max angle error.
    std::vector<double> errors;
    for (const match::InverseModel& p : plants) {
      const frf::StateSpace plant = frf::decoupled_state_space(match::chain(p));
      errors.push_back(match::ffw::validate_tracking(plant, inverse, o).max_error.angle_rad);
    }
    std::sort(errors.begin(), errors.end());
    EXPECT_EQ(both[i].p50, errors[10]) << "inverse " << i;
    EXPECT_EQ(both[i].draws, 21U);
  }
  EXPECT_NE(both[0].p50, both[1].p50);
}

TEST(TrackingSpread, TheBandGoesAsTheStd) {
  const frf::StateSpace plant = frf::decoupled_state_space(kTwoMass.chain());
  const match::ffw::ValidationOptions o = thesis_run();
  const auto at = [&](double scale) {
    return match::ffw::predicted_tracking(kTwoMass, example_covariance(), {kTwoMass}, o,
                                          {.draws = 100, .seed = 1, .covariance_scale = scale})
        .front();
  };
  const match::ffw::TrackingSpread small = at(0.01), full = at(1.0);
  EXPECT_LT(small.p5, small.p50);
  EXPECT_LT(small.p50, small.p95);
  // Far above the sampled-data floor the error is linear in the parameter error: a tenth of the
  // std gives a tenth of the p95, and the floor of the sampled run a little more (measured
  // 0.1023).
  EXPECT_NEAR(small.p95 / full.p95, 0.1, 0.004);
}

TEST(RecordFactor, ItsFactorBringsTheP95ToTheTarget) {
  const match::ffw::ValidationOptions o = thesis_run();
  const match::ffw::DrawOptions draw{.draws = 50, .seed = 2};
  const double now =
      match::ffw::predicted_tracking(kTwoMass, example_covariance(), {kTwoMass}, o, draw)
          .front()
          .p95;
  const double target = now / 5.0;
  const auto f =
      match::ffw::record_factor_for(target, kTwoMass, example_covariance(), kTwoMass, o, draw);
  ASSERT_TRUE(f.has_value());
  // About 25: the error goes as the std, the std as 1/√T; the floor makes it a little less
  // (measured 24.64).
  EXPECT_NEAR(*f, 25.0, 25.0 * 0.03);
  DrawOptions longer = draw;
  longer.covariance_scale = 1.0 / *f;
  EXPECT_NEAR(match::ffw::predicted_tracking(kTwoMass, example_covariance(), {kTwoMass}, o, longer)
                  .front()
                  .p95,
              target, target * 1e-3);
}

TEST(RecordFactor, ATargetBelowTheInversesOwnErrorIsNotReachable) {
  const match::ffw::ValidationOptions o = thesis_run();
  const frf::StateSpace plant = frf::decoupled_state_space(kTwoMass.chain());
  const double own = match::ffw::validate_tracking(plant, kTwoMass, o).max_error.angle_rad;
  EXPECT_FALSE(match::ffw::record_factor_for(own / 2.0, kTwoMass, example_covariance(), kTwoMass, o,
                                             {.draws = 20})
                   .has_value());
  EXPECT_THROW(static_cast<void>(match::ffw::record_factor_for(-1.0, kTwoMass, example_covariance(),
                                                               kTwoMass, o, {.draws = 20})),
               frf::InputError);
}

}  // namespace
