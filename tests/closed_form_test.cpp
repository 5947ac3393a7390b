// SPDX-License-Identifier: GPL-3.0-or-later
// Closed-form matching (docs/MATH.md §8) from the undamped frequencies of the thesis's parameter
// sets (docs/MATH.md §14), the Appendix E.1 iteration's convergence and divergence, the strategies
// of Table 4.3, the statuses when no positive solution exists, and the parameter FRFs against
// the chain state spaces (docs/MATH.md §2–§3).
#include "match/closed_form.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "chain_truth.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/state_space.hpp"
#include "match/params.hpp"

namespace {

using Complex = std::complex<double>;
using frfkit::test::Truth;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

match::TwoMassParams two_mass(double k_g) { return {0.006, 0.030, k_g, 0.030}; }
match::ThreeMassParams three_mass(double k_g, double k_l) {
  return {0.006, 0.030, 0.060, k_g, k_l, 0.030, 0.030};
}

// The undamped zeros and poles of a chain: the eigenvalues with the dampings set to zero
// (chain_truth.hpp assembles M, K independently of the code under test).
void undamped_pairs(frf::Chain c, std::vector<Truth>& zeros, std::vector<Truth>& poles) {
  for (double& d : c.dampings) d = 0.0;
  frfkit::test::chain_pairs(c, zeros, poles);
}

void expect_relative(double got, double want, double tol, const std::string& what) {
  EXPECT_NEAR(got / want, 1.0, tol) << what << ": got " << got << ", want " << want;
}

TEST(ClosedForm, TwoMassFromUndampedFrequenciesOfTheThesisSets) {
  for (const double k_g : {5.0, 32.0, 45.0, 65.0}) {  // Fig 2.7, Appendix B
    const match::TwoMassParams truth = two_mass(k_g);
    std::vector<Truth> z;
    std::vector<Truth> p;
    undamped_pairs(truth.chain(), z, p);
    ASSERT_EQ(z.size(), 1U);
    const match::TwoMassMatch m =
        match::closed_form_two_mass({1.0 / truth.total_inertia(), z[0].omega, p[0].omega});
    ASSERT_EQ(m.status, match::MatchStatus::ok) << m.message;
    const std::string what = "k_g " + std::to_string(k_g);
    expect_relative(m.params.J_m, truth.J_m, 1e-9, what + " J_m");
    expect_relative(m.params.J_g, truth.J_g, 1e-9, what + " J_g");
    expect_relative(m.params.k_g, truth.k_g, 1e-9, what + " k_g");
    EXPECT_EQ(m.params.d_g, 0.0);
  }
}

TEST(ClosedForm, ThreeMassFromUndampedFrequenciesOfTheThesisSets) {
  // Fig 2.10 (k_g = k_l = 5) and Appendix C (k_g 32, 45, 65 with k_l 20).
  for (const auto& [k_g, k_l] : std::vector<std::pair<double, double>>{
           {5.0, 5.0}, {32.0, 20.0}, {45.0, 20.0}, {65.0, 20.0}}) {
    const match::ThreeMassParams truth = three_mass(k_g, k_l);
    std::vector<Truth> z;
    std::vector<Truth> p;
    undamped_pairs(truth.chain(), z, p);
    ASSERT_EQ(z.size(), 2U);
    const match::ThreeMassMatch m = match::closed_form_three_mass(
        {1.0 / truth.total_inertia(), z[0].omega, z[1].omega, p[0].omega, p[1].omega});
    ASSERT_EQ(m.status, match::MatchStatus::ok) << m.message;
    const std::string what = "k_g " + std::to_string(k_g);
    expect_relative(m.params.J_m, truth.J_m, 1e-9, what + " J_m");
    expect_relative(m.params.J_g, truth.J_g, 1e-9, what + " J_g");
    expect_relative(m.params.J_l, truth.J_l, 1e-9, what + " J_l");
    expect_relative(m.params.k_g, truth.k_g, 1e-9, what + " k_g");
    expect_relative(m.params.k_l, truth.k_l, 1e-9, what + " k_l");
  }
}

TEST(ClosedForm, DampingFromTheAntiResonanceZetaInvertsMathSection2) {
  const match::TwoMassParams truth = two_mass(5.0);
  const double zeta_z = truth.d_g / (2.0 * std::sqrt(truth.J_g * truth.k_g));
  const double wz = std::sqrt(truth.k_g / truth.J_g);
  const double wp = std::sqrt(truth.k_g * truth.total_inertia() / (truth.J_m * truth.J_g));
  const match::TwoMassMatch m =
      match::closed_form_two_mass({1.0 / truth.total_inertia(), wz, wp, zeta_z});
  ASSERT_EQ(m.status, match::MatchStatus::ok);
  expect_relative(m.params.d_g, truth.d_g, 1e-12, "d_g");
}

TEST(ClosedForm, NonInterlacingPairsAndNoPositiveSolutionAreStatuses) {
  const match::TwoMassMatch swapped = match::closed_form_two_mass({27.0, 30.0, 12.0});
  EXPECT_EQ(swapped.status, match::MatchStatus::not_interlacing);
  EXPECT_NE(swapped.message.find("must lie below the resonance"), std::string::npos)
      << swapped.message;
  const match::TwoMassMatch no_dc = match::closed_form_two_mass({-1.0, 12.0, 30.0});
  EXPECT_EQ(no_dc.status, match::MatchStatus::no_positive_solution);

  const match::ThreeMassMatch crossed =
      match::closed_form_three_mass({10.0, 10.0, 20.0, 25.0, 40.0});  // ω_z2 < ω_p1
  EXPECT_EQ(crossed.status, match::MatchStatus::not_interlacing);
  EXPECT_EQ(crossed.message,
            "the pairs 1.59155 Hz / 3.97887 Hz and 3.1831 Hz / 6.3662 Hz do not interlace "
            "(ω_z1 < ω_p1 < ω_z2 < ω_p2)");

  const match::ThreeMassMatch no_dc3 = match::closed_form_three_mass({0.0, 10.0, 20.0, 15.0, 40.0});
  EXPECT_EQ(no_dc3.status, match::MatchStatus::no_positive_solution);
  EXPECT_EQ(no_dc3.message, "the DC gain 0 is not positive: no total inertia");
}

// Any interlacing set of pairs is a three-mass chain (the closed form's solution is positive),
// and the chain it gives has exactly those undamped pairs: 200 seeded random sets spanning
// three decades.
TEST(ClosedForm, EveryInterlacingSetGivesAChainWithThosePairs) {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> step(0.01, 1.7);  // ln of successive ratios
  for (int trial = 0; trial < 200; ++trial) {
    const double z1 = 2.0 * std::exp(step(gen));
    const double p1 = z1 * std::exp(step(gen));
    const double z2 = p1 * std::exp(step(gen));
    const double p2 = z2 * std::exp(step(gen));
    const match::ThreeMassMatch m = match::closed_form_three_mass({7.0, z1, z2, p1, p2});
    ASSERT_EQ(m.status, match::MatchStatus::ok) << m.message;
    std::vector<Truth> z;
    std::vector<Truth> p;
    undamped_pairs(m.params.chain(), z, p);
    ASSERT_EQ(z.size(), 2U);
    const std::string what = "trial " + std::to_string(trial);
    expect_relative(z[0].omega, z1, 1e-9, what + " z1");
    expect_relative(z[1].omega, z2, 1e-9, what + " z2");
    expect_relative(p[0].omega, p1, 1e-9, what + " p1");
    expect_relative(p[1].omega, p2, 1e-9, what + " p2");
    expect_relative(m.params.total_inertia(), 1.0 / 7.0, 1e-12, what + " J_tot");
  }
}

TEST(AppendixE1, ConvergesToTheClosedFormWhenJgExceedsJm) {
  const match::TwoMassParams truth = two_mass(5.0);  // J_g = 5 J_m
  std::vector<Truth> z;
  std::vector<Truth> p;
  undamped_pairs(truth.chain(), z, p);
  const match::TwoMassMatch m =
      match::appendix_e1({1.0 / truth.total_inertia(), z[0].omega, p[0].omega});
  ASSERT_EQ(m.status, match::MatchStatus::ok) << m.message;
  expect_relative(m.params.J_m, truth.J_m, 1e-9, "J_m");
  expect_relative(m.params.J_g, truth.J_g, 1e-9, "J_g");
  expect_relative(m.params.k_g, truth.k_g, 1e-9, "k_g");
  // J_m ← r (J_tot − J_m), r = J_m/J_g = 0.2: the error shrinks 5× per step, so about
  // log(1e12)/log(5) ≈ 17 steps from J_tot/2.
  EXPECT_GT(m.iterations, 10);
  EXPECT_LT(m.iterations, 30);
}

TEST(AppendixE1, ReportsDivergenceWhenJgIsBelowJm) {
  const match::TwoMassParams truth{0.030, 0.006, 5.0, 0.0};  // J_g < J_m: r = J_m/J_g = 5
  std::vector<Truth> z;
  std::vector<Truth> p;
  undamped_pairs(truth.chain(), z, p);
  const match::TwoMassMatch m =
      match::appendix_e1({1.0 / truth.total_inertia(), z[0].omega, p[0].omega});
  EXPECT_EQ(m.status, match::MatchStatus::diverged);
  EXPECT_NE(m.message.find("r = ω_z²/(ω_p² − ω_z²) = 5"), std::string::npos) << m.message;
  // The closed form has no such limit.
  const match::TwoMassMatch c =
      match::closed_form_two_mass({1.0 / truth.total_inertia(), z[0].omega, p[0].omega});
  ASSERT_EQ(c.status, match::MatchStatus::ok);
  expect_relative(c.params.J_m, truth.J_m, 1e-9, "J_m");
}

frf::Features features_of(const std::vector<double>& zeros_hz, const std::vector<double>& poles_hz,
                          double dc_gain) {
  frf::Features f;
  f.status = frf::Features::Status::ok;
  f.dc_gain = dc_gain;
  for (const double z : zeros_hz) f.anti_resonances.push_back({kTwoPi * z, z, 0.01, z});
  for (const double p : poles_hz) f.resonances.push_back({kTwoPi * p, p, 0.02, p});
  return f;
}

TEST(Strategies, PickThePairsOfTable43) {
  const frf::Features f = features_of({1.0, 4.0}, {2.0, 8.0}, 10.0);
  const auto lowest = match::match_two_mass(f, match::Strategy::lowest_pair);
  const auto terminal = match::match_two_mass(f, match::Strategy::terminal_pair);
  const auto highest = match::match_two_mass(f, match::Strategy::highest_pair);
  ASSERT_EQ(lowest.status, match::MatchStatus::ok);
  EXPECT_DOUBLE_EQ(lowest.omega_z, kTwoPi * 1.0);
  EXPECT_DOUBLE_EQ(lowest.omega_p, kTwoPi * 2.0);
  EXPECT_DOUBLE_EQ(terminal.omega_z, kTwoPi * 1.0);
  EXPECT_DOUBLE_EQ(terminal.omega_p, kTwoPi * 8.0);
  EXPECT_DOUBLE_EQ(highest.omega_z, kTwoPi * 4.0);
  EXPECT_DOUBLE_EQ(highest.omega_p, kTwoPi * 8.0);
  // J_m = J_tot ω_z²/ω_p² (docs/MATH.md §8).
  EXPECT_DOUBLE_EQ(lowest.params.J_m, 0.1 / 4.0);
  EXPECT_DOUBLE_EQ(terminal.params.J_m, 0.1 / 64.0);
  EXPECT_NE(lowest.message.find("(lowest_pair)"), std::string::npos) << lowest.message;
}

TEST(Strategies, NamesRoundTripAndUnknownNamesAreNothing) {
  for (const auto s : {match::Strategy::lowest_pair, match::Strategy::terminal_pair,
                       match::Strategy::highest_pair}) {
    EXPECT_EQ(match::strategy_from_string(match::to_string(s)), s);
  }
  EXPECT_FALSE(match::strategy_from_string("middle_pair").has_value());
  for (const auto s :
       {match::MatchStatus::ok, match::MatchStatus::no_pair_in_band,
        match::MatchStatus::not_interlacing, match::MatchStatus::no_positive_solution,
        match::MatchStatus::diverged, match::MatchStatus::not_converged}) {
    EXPECT_EQ(match::match_status_from_string(match::to_string(s)), s);
  }
}

TEST(Strategies, OnePairAskedForThreeMassIsNoPairInBand) {
  const frf::Features one = features_of({1.0}, {2.0}, 10.0);
  const match::ThreeMassMatch m = match::match_three_mass(one);
  EXPECT_EQ(m.status, match::MatchStatus::no_pair_in_band);
  EXPECT_EQ(m.message,
            "a three_mass match needs two anti-resonance/resonance pairs; the features hold 1");
  frf::Features none;
  none.message = "no anti-resonance/resonance pair in 0.2–20 Hz";
  const match::TwoMassMatch t = match::match_two_mass(none, match::Strategy::lowest_pair);
  EXPECT_EQ(t.status, match::MatchStatus::no_pair_in_band);
  EXPECT_EQ(t.message,
            "no anti-resonance/resonance pair to match: no anti-resonance/resonance pair in "
            "0.2–20 Hz");
}

TEST(Params, FrfsEqualTheChainStateSpaces) {
  const match::TwoMassParams two = two_mass(32.0);
  const match::ThreeMassParams three = three_mass(45.0, 20.0);
  std::vector<double> omega;
  for (int i = 0; i <= 40; ++i) omega.push_back(kTwoPi * 0.1 * std::pow(1000.0, i / 40.0));
  const Eigen::MatrixXcd G2 =
      frf::frequency_response(frf::physical_state_space(two.chain()), omega);
  const Eigen::MatrixXcd G3 =
      frf::frequency_response(frf::physical_state_space(three.chain()), omega);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const Complex s(0.0, omega[i]);
    const auto col = static_cast<Eigen::Index>(i);
    // Rows: pos_m, vel_m, acc_m, pos_l (chain.hpp); the link's acceleration is −ω² pos_l.
    EXPECT_LT(std::abs(two.motor_frf(s) / G2(2, col) - 1.0), 1e-10) << omega[i];
    EXPECT_LT(std::abs(two.link_frf(s) / (s * s * G2(3, col)) - 1.0), 1e-10) << omega[i];
    EXPECT_LT(std::abs(three.motor_frf(s) / G3(2, col) - 1.0), 1e-10) << omega[i];
    EXPECT_LT(std::abs(three.link_frf(s) / (s * s * G3(3, col)) - 1.0), 1e-10) << omega[i];
  }
}

TEST(Params, ValidateNamesTheFirstBadParameter) {
  auto message = [](const auto& p) {
    try {
      p.validate();
    } catch (const frf::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(match::TwoMassParams{0.006, 0.03, 5.0, 0.03}), "");
  EXPECT_EQ(message(match::TwoMassParams{0.006, -0.03, 5.0, 0.03}),
            "J_g: must be positive, got -0.03");
  EXPECT_EQ(message(match::ThreeMassParams{0.006, 0.03, 0.06, 5.0, 0.0, 0.03, 0.03}),
            "k_l: must be positive, got 0");
  EXPECT_EQ(message(match::ThreeMassParams{0.006, 0.03, 0.06, 5.0, 5.0, 0.03, -1.0}),
            "d_l: must not be negative, got -1");
}

}  // namespace
