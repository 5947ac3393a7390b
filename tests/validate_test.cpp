// SPDX-License-Identifier: GPL-3.0-or-later
// Closed-loop tracking runs (docs/MATH.md §9, §11–§13): the PID-only figures of docs/MATH.md §11 on
// its four plants, the thesis's inverse-model errors with its own feed-forward variant, the exact
// inverse two orders of magnitude below them, the thesis's Table 4.3 order of the two-mass
// matching strategies on three-mass plants, the §3.6 compensation of a compliance the inverse
// model gets wrong, and bad input: rejected options, and an unstable loop reported and stopped.
#include "match/validate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <unsupported/Eigen/Polynomials>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/model_file.hpp"
#include "match/closed_form.hpp"

namespace {

// docs/MATH.md §14.
const match::TwoMassParams kFig27{.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3};
const match::TwoMassParams kAppB32{.J_m = 6e-3, .J_g = 30e-3, .k_g = 32.0, .d_g = 30e-3};
const match::ThreeMassParams kFig210{
    .J_m = 6e-3, .J_g = 30e-3, .J_l = 60e-3, .k_g = 5.0, .k_l = 5.0, .d_g = 30e-3, .d_l = 30e-3};
const match::ThreeMassParams kAppC32{
    .J_m = 6e-3, .J_g = 30e-3, .J_l = 60e-3, .k_g = 32.0, .k_l = 20.0, .d_g = 30e-3, .d_l = 30e-3};

frf::StateSpace plant(const match::TwoMassParams& p) {
  return frf::decoupled_state_space(p.chain());
}
frf::StateSpace plant(const match::ThreeMassParams& p) {
  return frf::decoupled_state_space(p.chain());
}

match::ffw::ValidationResult run(const frf::StateSpace& sys,
                                 const std::optional<match::InverseModel>& inv,
                                 match::ffw::FeedforwardKind kind) {
  return match::ffw::validate_tracking(sys, inv, {.feedforward = kind});
}

// docs/MATH.md §11: the faithful reproduction's PID-only figures, max angle / speed error.
TEST(Validate, PidOnlyErrorsAreWithin3PercentOfMath11OnItsFourPlants) {
  struct Case {
    const char* name;
    frf::StateSpace sys;
    double angle, speed;
  };
  const std::vector<Case> cases{{"Fig 2.7", plant(kFig27), 0.0586, 0.500},
                                {"Fig 2.10", plant(kFig210), 0.178, 0.815},
                                {"App B k_g 32", plant(kAppB32), 0.0210, 0.134},
                                {"App C k_g 32 k_l 20", plant(kAppC32), 0.0813, 0.433}};
  for (const Case& c : cases) {
    const match::ffw::ValidationResult r =
        run(c.sys, std::nullopt, match::ffw::FeedforwardKind::none);
    ASSERT_EQ(r.status, match::ffw::ValidationStatus::ok) << c.name << ": " << r.reason;
    EXPECT_NEAR(r.max_error.angle_rad, c.angle, 0.03 * c.angle) << c.name;
    EXPECT_NEAR(r.max_error.speed_rad_s, c.speed, 0.03 * c.speed) << c.name;
    EXPECT_EQ(r.samples, 6000U);
    EXPECT_DOUBLE_EQ(r.duration_s, 6.0);
    EXPECT_LT(r.rms_error.angle_rad, r.max_error.angle_rad);
  }
}

// docs/MATH.md §14 / Table 4.1: 0.004 rad two-on-two and three-on-three with the thesis's inverse.
TEST(Validate, ThesisFeedforwardVariantReproducesTheThesisAngleErrorsWithin1Point5) {
  const match::ffw::ValidationResult two =
      run(plant(kFig27), kFig27, match::ffw::FeedforwardKind::thesis);
  const match::ffw::ValidationResult three =
      run(plant(kFig210), kFig210, match::ffw::FeedforwardKind::thesis);
  for (const auto* r : {&two, &three}) {
    ASSERT_EQ(r->status, match::ffw::ValidationStatus::ok) << r->reason;
    EXPECT_GE(r->max_error.angle_rad, 0.004 / 1.5);
    EXPECT_LE(r->max_error.angle_rad, 0.004 * 1.5);
  }
}

// Table 4.1's inverse-model rows divided by 100: 0.004/0.008 (two), 0.004/0.007 (three).
TEST(Validate, ExactMatchedInverseWithTheSampledServoIsAHundredTimesBetterThanTheThesis) {
  const match::ffw::ValidationResult two =
      run(plant(kFig27), kFig27, match::ffw::FeedforwardKind::exact);
  ASSERT_EQ(two.status, match::ffw::ValidationStatus::ok) << two.reason;
  EXPECT_LE(two.max_error.angle_rad, 4e-5);
  EXPECT_LE(two.max_error.speed_rad_s, 8e-5);
  const match::ffw::ValidationResult three =
      run(plant(kFig210), kFig210, match::ffw::FeedforwardKind::exact);
  ASSERT_EQ(three.status, match::ffw::ValidationStatus::ok) << three.reason;
  EXPECT_LE(three.max_error.angle_rad, 4e-5);
  EXPECT_LE(three.max_error.speed_rad_s, 7e-5);
  // And far below PID only on the same plant.
  EXPECT_LT(
      three.max_error.angle_rad,
      1e-3 *
          run(plant(kFig210), std::nullopt, match::ffw::FeedforwardKind::none).max_error.angle_rad);
}

// The exact features of a three-mass plant: its damped zeros (N(s)) and poles (D(s)) of
// docs/MATH.md §3 as sections, and the DC gain 1/J_tot.
frf::Features exact_features(const match::ThreeMassParams& p) {
  const double Jt = p.total_inertia();
  const Eigen::Matrix<double, 5, 1> N{p.k_g * p.k_l, p.d_g * p.k_l + p.d_l * p.k_g,
                                      p.J_g * p.k_l + p.J_l * p.k_g + p.J_l * p.k_l + p.d_g * p.d_l,
                                      p.J_g * p.d_l + p.J_l * p.d_g + p.J_l * p.d_l, p.J_g * p.J_l};
  const Eigen::Matrix<double, 5, 1> D{
      Jt * p.k_g * p.k_l, Jt * (p.d_g * p.k_l + p.d_l * p.k_g),
      p.J_g * p.J_l * p.k_g + p.J_m * p.J_g * p.k_l + p.J_m * p.J_l * p.k_g +
          p.J_m * p.J_l * p.k_l + Jt * p.d_g * p.d_l,
      p.J_g * p.J_l * p.d_g + p.J_m * p.J_g * p.d_l + p.J_m * p.J_l * p.d_g + p.J_m * p.J_l * p.d_l,
      p.J_m * p.J_g * p.J_l};
  auto sections = [](const Eigen::Matrix<double, 5, 1>& c) {
    Eigen::PolynomialSolver<double, 4> solver(c);
    std::vector<frf::Section> out;
    for (const std::complex<double>& s : solver.roots()) {
      if (s.imag() <= 0.0) continue;
      const double w = std::abs(s);
      out.push_back(
          {w, w / (2 * std::numbers::pi), -s.real() / w, std::numeric_limits<double>::quiet_NaN()});
    }
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.omega_rad_s < b.omega_rad_s; });
    return out;
  };
  frf::Features f;
  f.status = frf::Features::Status::ok;
  f.dc_gain = 1.0 / Jt;
  f.anti_resonances = sections(N);
  f.resonances = sections(D);
  return f;
}

// Table 4.3 (3-mass plant, 2-mass inverse): lowest 0.006 < terminal 0.007 < highest 0.070.
TEST(Validate, TwoMassStrategiesOnThreeMassPlantsOrderAsInTable4Point3) {
  for (const match::ThreeMassParams& p : {kFig210, kAppC32}) {
    const frf::Features f = exact_features(p);
    ASSERT_EQ(f.anti_resonances.size(), 2U);
    ASSERT_EQ(f.resonances.size(), 2U);
    std::vector<double> angle;
    for (const match::Strategy s : {match::Strategy::lowest_pair, match::Strategy::terminal_pair,
                                    match::Strategy::highest_pair}) {
      const match::TwoMassMatch m = match::match_two_mass(f, s);
      ASSERT_EQ(m.status, match::MatchStatus::ok) << m.message;
      const match::ffw::ValidationResult r =
          run(plant(p), m.params, match::ffw::FeedforwardKind::exact);
      ASSERT_EQ(r.status, match::ffw::ValidationStatus::ok) << r.reason;
      angle.push_back(r.max_error.angle_rad);
    }
    EXPECT_LT(angle[0], angle[1]) << "k_g " << p.k_g;
    EXPECT_LT(angle[1], angle[2]) << "k_g " << p.k_g;
  }
}

// A two-mass inverse whose gearbox is 25 % too stiff (k_g 5 against the plant's 4): quasi-
// statically the real deflection is 5/4 of the model's, so Δ = φ_l − φ_l,ref = 0.25 c. The fit
// finds that slope; feeding φ_l,ref − Δ̂ lowers the angle error (not to zero: the inverse's
// torque then carries J_g α c̈ and its damping stays the model's). With angle_speed the speed
// relation, dominated by the dynamics, is weaker and so is the correction.
TEST(Validate, AngleCompensationFindsTheMissingComplianceAndLowersTheAngleError) {
  const match::TwoMassParams real{.J_m = 6e-3, .J_g = 30e-3, .k_g = 4.0, .d_g = 30e-3};
  const match::ffw::ValidationResult plain =
      run(plant(real), kFig27, match::ffw::FeedforwardKind::exact);
  ASSERT_EQ(plain.status, match::ffw::ValidationStatus::ok) << plain.reason;
  EXPECT_EQ(plain.relation.angle_slope, 0.0);  // identity without compensation
  const match::ffw::ValidationResult angle = match::ffw::validate_tracking(
      plant(real), kFig27, {.compensation = match::ffw::CompensationMode::angle});
  ASSERT_EQ(angle.status, match::ffw::ValidationStatus::ok) << angle.reason;
  EXPECT_NEAR(angle.relation.angle_slope, 0.25, 0.025);
  EXPECT_NEAR(angle.relation.angle_offset, 0.0, 1e-5);
  EXPECT_EQ(angle.relation.speed_slope, angle.relation.angle_slope);
  EXPECT_LT(angle.max_error.angle_rad, 0.8 * plain.max_error.angle_rad);

  const match::ffw::ValidationResult speed = match::ffw::validate_tracking(
      plant(real), kFig27, {.compensation = match::ffw::CompensationMode::angle_speed});
  ASSERT_EQ(speed.status, match::ffw::ValidationStatus::ok) << speed.reason;
  EXPECT_EQ(speed.relation.angle_slope, angle.relation.angle_slope);
  EXPECT_GT(speed.relation.speed_slope, 0.0);
  EXPECT_LT(speed.relation.speed_slope, angle.relation.angle_slope);
  EXPECT_GT(speed.max_error.angle_rad, angle.max_error.angle_rad);
  EXPECT_LT(speed.max_error.angle_rad, plain.max_error.angle_rad);
}

TEST(Validate, RecordedSeriesMatchTheReportedErrors) {
  const match::ffw::ValidationResult r = match::ffw::validate_tracking(
      plant(kFig27), kFig27, {.feedforward = match::ffw::FeedforwardKind::thesis, .record = true});
  ASSERT_EQ(r.series.t.size(), r.samples);
  double worst = 0.0;
  for (std::size_t k = 0; k < r.samples; ++k)
    worst = std::max(worst, std::abs(r.series.pos_l_ref[k] - r.series.pos_l[k]));
  EXPECT_EQ(worst, r.max_error.angle_rad);
  EXPECT_NEAR(r.series.pos_l.back(), 1.0, 1e-3);
}

TEST(Validate, BadGainsAndOptionsAreRejectedByName) {
  try {
    match::ffw::ServoOptions{.gains = {.k_p = 0.75, .k_v = 0.0, .T_i = 0.25}}.validate();
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "k_v: must be positive and finite, got 0");
  }
  for (const match::ffw::ServoGains g :
       {match::ffw::ServoGains{-1.0, 1.5, 0.25}, match::ffw::ServoGains{0.75, 1.5, 0.0},
        match::ffw::ServoGains{0.75, NAN, 0.25}}) {
    EXPECT_THROW(match::ffw::validate_tracking(plant(kFig27), kFig27, {.servo = {.gains = g}}),
                 frf::InputError);
  }
  try {
    match::ffw::validate_tracking(plant(kFig27), kFig27, {.servo = {.sample_rate_hz = 0.0}});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(e.field(), "sample_rate_hz");
  }
  try {
    match::ffw::validate_tracking(plant(kFig27), std::nullopt, {});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "inverse: feedforward exact needs an inverse model");
  }
  try {
    match::ffw::validate_tracking(plant(kFig27), std::nullopt,
                                  {.feedforward = match::ffw::FeedforwardKind::none,
                                   .compensation = match::ffw::CompensationMode::angle});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(e.field(), "compensation");
  }
  frf::StateSpace three_rows = plant(kFig27);
  three_rows.C.conservativeResize(3, Eigen::NoChange);
  three_rows.D.conservativeResize(3);
  EXPECT_THROW(match::ffw::validate_tracking(three_rows, kFig27, {}), frf::InputError);
  EXPECT_THROW(match::ffw::validate_tracking(plant(kFig27), kFig27, {.trajectory = {.q1 = 0.0}}),
               frf::InputError);
}

// k_v T / J_m = 1.5e4 · 1e-3 / 6e-3 ≫ 2: the sampled velocity loop diverges at once.
TEST(Validate, AnUnstableGainSetIsReportedAndTheRunStoppedWithoutNaN) {
  const match::ffw::ValidationResult r = match::ffw::validate_tracking(
      plant(kFig210), kFig27, {.servo = {.gains = {0.75, 15.0, 0.25}}, .record = true});
  EXPECT_EQ(r.status, match::ffw::ValidationStatus::unstable);
  EXPECT_NE(r.reason.find("nominal bound"), std::string::npos) << r.reason;
  EXPECT_LT(r.samples, 6000U);
  EXPECT_EQ(r.max_error.angle_rad, 0.0);
  ASSERT_EQ(r.series.pos_l.size(), r.samples);
  for (const double v : r.series.pos_l) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(match::ffw::to_string(r.status), "unstable");
  // The thesis gains on the same plant are stable.
  EXPECT_EQ(run(plant(kFig210), kFig27, match::ffw::FeedforwardKind::exact).status,
            match::ffw::ValidationStatus::ok);
}

// TrackingRun::run_for_max_angle stops once the settled loop's bounds (docs/MATH.md §14) say no
// later sample can change the result: the same status and max angle error as the whole run, to
// the bit, on matched and mismatched inverses of the four plants and on the unstable gain set.
TEST(Validate, ARunForTheMaxAngleErrorStopsEarlyWithTheWholeRunsResult) {
  struct Case {
    const char* name;
    frf::StateSpace sys;
    match::InverseModel inverse;
    match::ffw::ServoGains gains;
  };
  match::ThreeMassParams off = kFig210;
  off.k_g *= 1.05;
  off.J_l *= 0.97;
  const match::ffw::ServoGains thesis{};
  const std::vector<Case> cases{{"Fig 2.7", plant(kFig27), kFig27, thesis},
                                {"Fig 2.10", plant(kFig210), kFig210, thesis},
                                {"Fig 2.10, 5 % off", plant(kFig210), off, thesis},
                                {"App B k_g 32", plant(kAppB32), kFig27, thesis},
                                {"App C on Fig 2.10", plant(kAppC32), kFig210, thesis},
                                {"unstable gains", plant(kFig210), kFig27, {0.75, 15.0, 0.25}}};
  for (const Case& c : cases) {
    const match::ffw::TrackingRun run(c.inverse, {.servo = {.gains = c.gains}});
    const match::ffw::SampledPlant sampled = run.sample(c.sys);
    const match::ffw::ValidationResult whole = run.run(sampled);
    const match::ffw::ValidationResult early = run.run_for_max_angle(sampled);
    EXPECT_EQ(early.status, whole.status) << c.name;
    EXPECT_EQ(early.max_error.angle_rad, whole.max_error.angle_rad) << c.name;
    if (whole.status == match::ffw::ValidationStatus::ok) {
      EXPECT_EQ(whole.samples, 6000U) << c.name;
      // The move ends at 1.5 s; the bounds held after 1664–1792 samples here (1536–1856 in the
      // bundled logs' predictions).
      EXPECT_LE(early.samples, 1900U) << c.name;
    } else {
      EXPECT_EQ(early.samples, whole.samples) << c.name;
    }
  }
}

// The Fig 2.10 inverse on the two-resonance beam: the compensated inverse (γ = α ≈ −0.71 from
// the calibration) needs the trajectory's 8th derivative, so its torque steps at t = 0 and
// excites beam modes the rigid-body torque leaves alone. The loop is stable (the gains are the
// thesis's): the nominal run under the feed-forward's own torque keeps that from reading as an
// instability (it stopped after one sample, at 1240 × a rigid-body-only bound, before).
TEST(Validate, AFeedforwardTorqueStepOnABeamIsNotAnInstability) {
  const frf::StateSpace beam =
      frf::read_plant_model(std::string(FRFKIT_DATASETS) + "/plants/beam_fem_two_resonances.json")
          .system;
  for (const auto mode :
       {match::ffw::CompensationMode::none, match::ffw::CompensationMode::angle}) {
    const match::ffw::ValidationResult r =
        match::ffw::validate_tracking(beam, kFig210, {.compensation = mode});
    EXPECT_EQ(r.status, match::ffw::ValidationStatus::ok) << r.reason;
    EXPECT_EQ(r.samples, 6000U);
    EXPECT_TRUE(std::isfinite(r.max_error.angle_rad));
    EXPECT_GT(r.max_error.angle_rad, 0.0);
  }
}

TEST(Validate, EnumsRoundTripThroughTheirNames) {
  for (const auto m : {match::ffw::CompensationMode::none, match::ffw::CompensationMode::angle,
                       match::ffw::CompensationMode::angle_speed}) {
    EXPECT_EQ(match::ffw::compensation_mode_from_string(match::ffw::to_string(m)), m);
  }
  for (const auto k : {match::ffw::FeedforwardKind::none, match::ffw::FeedforwardKind::exact,
                       match::ffw::FeedforwardKind::thesis}) {
    EXPECT_EQ(match::ffw::feedforward_kind_from_string(match::ffw::to_string(k)), k);
  }
  EXPECT_EQ(match::ffw::validation_status_from_string("ok"), match::ffw::ValidationStatus::ok);
  EXPECT_FALSE(match::ffw::compensation_mode_from_string("table").has_value());
}

}  // namespace
