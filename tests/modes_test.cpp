// SPDX-License-Identifier: GPL-3.0-or-later
// frf::poles and frf::zeros (modes.hpp) against closed forms: the two-mass pair from its
// quadratics (docs/MATH.md §2), the three-mass chain against the independent M, K, D
// eigenvalues of chain_truth.hpp, and a pole of the decoupled realisation for a beam.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/modes.hpp"

namespace {

constexpr Eigen::Index kPosM = 0;
constexpr Eigen::Index kAccM = 2;

TEST(Modes, TwoMassPairEqualsTheQuadraticsOfItsNumeratorAndDenominator) {
  // Fig 2.7's inertias with a damper: N = J_g s² + d s + k, D/s² = J_m J_g s² + J_tot (d s + k).
  const double J_m = 0.006, J_g = 0.03, k = 5.0, d = 0.03, J = J_m + J_g;
  const frf::StateSpace sys =
      frf::decoupled_state_space(frf::two_mass_chain({.J_m = J_m, .J_g = J_g, .k_g = k, .d_g = d}));
  const std::vector<frf::Mode> p = frf::poles(sys);
  const std::vector<frf::Mode> z = frf::zeros(sys, kAccM);
  ASSERT_EQ(p.size(), 1U);
  ASSERT_EQ(z.size(), 1U);
  EXPECT_NEAR(z[0].omega_rad_s, std::sqrt(k / J_g), 1e-13 * std::sqrt(k / J_g));
  EXPECT_NEAR(z[0].zeta, d / (2.0 * std::sqrt(k * J_g)), 1e-13);
  const double wp = std::sqrt(J * k / (J_m * J_g));
  EXPECT_NEAR(p[0].omega_rad_s, wp, 1e-13 * wp);
  EXPECT_NEAR(p[0].zeta, J * d / (2.0 * std::sqrt(J_m * J_g * J * k)), 1e-13);
}

TEST(Modes, ThreeMassPairsEqualTheEigenvaluesOfTheFreeAndTheMotorHeldChain) {
  const frf::Chain chain = frf::three_mass_chain(
      {.J_m = 0.006, .J_g = 0.03, .J_l = 0.06, .k_g = 5.0, .k_l = 5.0, .d_g = 0.03, .d_l = 0.03});
  std::vector<frfkit::test::Truth> tz, tp;
  frfkit::test::chain_pairs(chain, tz, tp);
  const frf::StateSpace sys = frf::decoupled_state_space(chain);
  const std::vector<frf::Mode> p = frf::poles(sys);
  const std::vector<frf::Mode> z = frf::zeros(sys, kAccM);
  ASSERT_EQ(p.size(), 2U);
  ASSERT_EQ(z.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(p[i].omega_rad_s, tp[i].omega, 1e-12 * tp[i].omega) << i;
    EXPECT_NEAR(p[i].zeta, tp[i].zeta, 1e-12) << i;
    EXPECT_NEAR(z[i].omega_rad_s, tz[i].omega, 1e-12 * tz[i].omega) << i;
    EXPECT_NEAR(z[i].zeta, tz[i].zeta, 1e-12) << i;
  }
}

TEST(Modes, AnOutputWithoutFeedThroughHasNoZerosByThisDefinition) {
  const frf::StateSpace sys =
      frf::decoupled_state_space(frf::two_mass_chain({.J_m = 1, .J_g = 1, .k_g = 1, .d_g = 0}));
  EXPECT_THROW(static_cast<void>(frf::zeros(sys, kPosM)), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(frf::zeros(sys, 9)), std::invalid_argument);
}

}  // namespace
