// SPDX-License-Identifier: GPL-3.0-or-later
// The shared message and figure helpers (common/text.hpp) against hand-worked values.
#include "common/text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "frf/error.hpp"

namespace {

TEST(Text, NumbersInMessagesHaveSixSignificantDigits) {
  EXPECT_EQ(frf::num(1.0 / 3.0), "0.333333");
  EXPECT_EQ(frf::num(123456789.0), "1.23457e+08");
  EXPECT_EQ(frf::num(2.0), "2");
  EXPECT_EQ(frf::num(-0.000125), "-0.000125");
  EXPECT_EQ(frf::band_text(0.1, 20.0), "0.1–20 Hz");
}

TEST(Text, FailThrowsTheFieldAndTheReasonWithoutAFile) {
  try {
    frf::fail("--fs", "must be positive");
    FAIL() << "no throw";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--fs: must be positive");
  }
}

TEST(Text, CoherenceWeightIsCappedAtUnitCoherence) {
  // docs/MATH.md §8: γ²/(1 − min(γ², 0.999)).
  EXPECT_DOUBLE_EQ(frf::coherence_weight(0.5), 1.0);
  EXPECT_DOUBLE_EQ(frf::coherence_weight(0.0), 0.0);
  EXPECT_NEAR(frf::coherence_weight(1.0), 1000.0, 1e-9);
}

TEST(Text, RmsFiguresOfOneNeperAndOneRadian) {
  // Four lines, each e = 1 + 1j: rms |e| = √2, 20/ln 10 dB (one neper), 180/π degrees.
  const frf::RmsFigures e = frf::rms_figures(4.0, 4.0, 4);
  EXPECT_DOUBLE_EQ(e.log, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(e.db, 20.0 / std::log(10.0));
  EXPECT_DOUBLE_EQ(e.deg, 180.0 / std::numbers::pi);
}

}  // namespace
