// SPDX-License-Identifier: GPL-3.0-or-later
// The inverse-model helpers (match/inverse_model.hpp) against docs/MATH.md §2, §3's limits.
#include "match/inverse_model.hpp"

#include <complex>
#include <string>

#include <gtest/gtest.h>

#include "frf/error.hpp"

namespace {

constexpr match::TwoMassParams kFig27{0.006, 0.030, 5.0, 0.030};
constexpr match::ThreeMassParams kFig210{0.006, 0.030, 0.060, 5.0, 8.0, 0.030, 0.020};

TEST(InverseModel, ModelTypeFollowsTheAlternative) {
  EXPECT_EQ(match::model_type(match::InverseModel{kFig27}), match::ModelType::two_mass);
  EXPECT_EQ(match::model_type(match::InverseModel{kFig210}), match::ModelType::three_mass);
}

TEST(InverseModel, NamedParametersAreInTheFormatsOrder) {
  const auto two = match::named_parameters(kFig27);
  ASSERT_EQ(two.size(), 4U);
  EXPECT_EQ(two[1].first, "J_g");
  EXPECT_EQ(two[1].second, 0.030);
  EXPECT_EQ(two[3].first, "d_g");
  const auto three = match::named_parameters(kFig210);
  ASSERT_EQ(three.size(), 7U);
  EXPECT_EQ(three[2].first, "J_l");
  EXPECT_EQ(three[2].second, 0.060);
  EXPECT_EQ(three[4].first, "k_l");
  EXPECT_EQ(three[4].second, 8.0);
  EXPECT_EQ(three[6].first, "d_l");
  EXPECT_EQ(three[6].second, 0.020);
}

// Acceleration over torque tends to 1/J_tot at low frequency and to 1/J_m at high frequency
// (docs/MATH.md §2, §3).
TEST(InverseModel, MotorFrfTendsToTheInertiasAtBothEnds) {
  const std::complex<double> low(0.0, 1e-4);
  const std::complex<double> high(0.0, 1e7);
  EXPECT_NEAR(std::abs(match::motor_frf(kFig27, low)) * 0.036, 1.0, 1e-6);
  EXPECT_NEAR(std::abs(match::motor_frf(kFig27, high)) * 0.006, 1.0, 1e-6);
  EXPECT_NEAR(std::abs(match::motor_frf(kFig210, low)) * 0.096, 1.0, 1e-6);
  EXPECT_NEAR(std::abs(match::motor_frf(kFig210, high)) * 0.006, 1.0, 1e-6);
}

TEST(InverseModel, ValidateNamesTheParameter) {
  match::ThreeMassParams p = kFig210;
  p.k_l = 0.0;
  try {
    match::validate(p);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(e.field(), "k_l");
  }
  EXPECT_NO_THROW(match::validate(kFig27));
}

}  // namespace
