// SPDX-License-Identifier: GPL-3.0-or-later
// The window-cascade trajectory of docs/MATH.md §10: the thesis's default move and its realised
// maxima (the figures docs/MATH.md §10 gives), derivatives against central differences of the
// analytic lower derivative, every limit respected over a sweep of moves and limits (short
// moves included), continuity at the breakpoints, and bad options.
#include "match/trajectory.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "frf/error.hpp"

namespace {

TEST(Trajectory, ThesisMoveHasTheSevenWindowsAndTheRealisedMaximaOfMath10) {
  const match::ffw::Trajectory traj({});
  const std::vector<double> want{1.0, 0.2, 0.1, 0.05, 0.05, 0.05, 0.05};
  ASSERT_EQ(traj.windows().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(traj.windows()[i], want[i], 1e-15);
  EXPECT_NEAR(traj.duration(), 1.5, 1e-15);
  EXPECT_EQ(traj.continuous_derivatives(), 6);
  const match::ffw::TrajectoryMaxima m = traj.realised_maxima();
  // docs/MATH.md §10: v 1, a 4.958, j 45.8, s 666.7.
  EXPECT_NEAR(m.velocity, 1.0, 5e-4);
  EXPECT_NEAR(m.acceleration, 4.958, 5e-4);
  EXPECT_NEAR(m.jerk, 45.8, 0.05);
  EXPECT_NEAR(m.snap, 666.7, 0.05);
}

TEST(Trajectory, RestsAtTheEndsAndReachesQ1) {
  const match::ffw::Trajectory traj({.q0 = 0.3, .q1 = -0.9});
  std::array<double, 7> d{};
  for (const double t : {-1.0, 0.0}) {
    traj.evaluate(t, d);
    EXPECT_EQ(d[0], 0.3);
    for (std::size_t k = 1; k < d.size(); ++k) EXPECT_EQ(d[k], 0.0);
  }
  for (const double t : {traj.duration(), traj.duration() + 2.0}) {
    traj.evaluate(t, d);
    EXPECT_EQ(d[0], -0.9);
    for (std::size_t k = 1; k < d.size(); ++k) EXPECT_EQ(d[k], 0.0);
  }
  // Just inside the ends the position is within rounding of its rest values.
  traj.evaluate(1e-9, d);
  EXPECT_NEAR(d[0], 0.3, 1e-12);
  traj.evaluate(traj.duration() - 1e-9, d);
  EXPECT_NEAR(d[0], -0.9, 1e-12);
}

// q⁽ᵏ⁾ ≈ (q⁽ᵏ⁻¹⁾(t + h) − q⁽ᵏ⁻¹⁾(t − h)) / 2h with error h² q⁽ᵏ⁺²⁾/6; for the highest orders,
// whose next derivatives jump, only away from the breakpoints.
TEST(Trajectory, DerivativesMatchCentralDifferencesOfTheAnalyticLowerDerivative) {
  for (const match::ffw::TrajectoryOptions& o :
       {match::ffw::TrajectoryOptions{}, match::ffw::TrajectoryOptions{.q0 = 0.0, .q1 = 0.2},
        match::ffw::TrajectoryOptions{.q0 = 1.0, .q1 = -2.0, .limits = {2.0, 3.0, 100.0, 500.0}}}) {
    const match::ffw::Trajectory traj(o);
    const int n = traj.continuous_derivatives() + 1;
    const double h = 1e-5 * traj.duration();
    for (int i = 1; i < 200; ++i) {
      const double t = traj.duration() * (i + 0.37) / 200.0;
      for (int k = 1; k < n; ++k) {
        const double fd = (traj.derivative(t + h, k - 1) - traj.derivative(t - h, k - 1)) / (2 * h);
        const double exact = traj.derivative(t, k);
        // Scale: the realised peak of this order, approximated by limit-free peak bounds.
        const double scale = std::abs(o.q1 - o.q0) / std::pow(traj.windows()[3], k) + 1.0;
        EXPECT_NEAR(fd, exact, 1e-5 * scale) << "t " << t << " k " << k;
      }
    }
  }
}

TEST(Trajectory, EveryLimitHoldsOverASweepOfMovesAndLimitsShortMovesIncluded) {
  const std::vector<std::array<double, 4>> limit_sets{{1.0, 5.0, 50.0, 1000.0},
                                                      {2.0, 3.0, 100.0, 500.0},
                                                      {0.5, 20.0, 30.0, 5000.0},
                                                      {10.0, 10.0, 10.0, 10.0}};
  for (const auto& limits : limit_sets) {
    for (const double dq : {1e-3, 0.02, 0.2, 1.0, 5.0, -3.0}) {
      for (const int extra : {0, 3}) {
        const match::ffw::Trajectory traj(
            {.q0 = 0.1, .q1 = 0.1 + dq, .limits = limits, .extra_smoothing = extra});
        const match::ffw::TrajectoryMaxima m = traj.realised_maxima();
        const std::string what = "dq " + std::to_string(dq) + " v " + std::to_string(limits[0]) +
                                 " extra " + std::to_string(extra);
        EXPECT_LE(m.velocity, limits[0] * (1 + 1e-9)) << what;
        EXPECT_LE(m.acceleration, limits[1] * (1 + 1e-9)) << what;
        EXPECT_LE(m.jerk, limits[2] * (1 + 1e-9)) << what;
        EXPECT_LE(m.snap, limits[3] * (1 + 1e-9)) << what;
        EXPECT_NEAR(traj.derivative(traj.duration() * (1 - 1e-12), 0), 0.1 + dq, 1e-9) << what;
      }
    }
  }
}

TEST(Trajectory, FourWindowsMeetEachLimitExactlyWhenEveryWindowIsLongEnough) {
  // T = 1, 0.2, 0.1, 0.05: each at least the sum of the later ones, so every peak is its limit.
  const match::ffw::Trajectory traj({.extra_smoothing = 0});
  const match::ffw::TrajectoryMaxima m = traj.realised_maxima();
  EXPECT_NEAR(m.velocity, 1.0, 1e-9);
  EXPECT_NEAR(m.acceleration, 5.0, 1e-9);
  EXPECT_NEAR(m.jerk, 50.0, 1e-6);
  EXPECT_NEAR(m.snap, 1000.0, 1e-6);
}

TEST(Trajectory, ShortMoveLengthensItsWindowsFromTheLastOneUp) {
  // Δq = 0.2: T₁ = 0.2 would be shorter than T₂ + T₃ + T₄ = 0.35 (docs/MATH.md §10).
  const match::ffw::Trajectory traj({.q0 = 0.0, .q1 = 0.2, .extra_smoothing = 0});
  ASSERT_EQ(traj.windows().size(), 4U);
  EXPECT_NEAR(traj.windows()[0], 0.35, 1e-15);
  EXPECT_NEAR(traj.windows()[1], 0.2, 1e-15);
}

TEST(Trajectory, DerivativesBelowTheLastAreContinuousAtTheBreakpoints) {
  const match::ffw::Trajectory traj({});
  const int n = traj.continuous_derivatives() + 1;
  // Breakpoints: every subset sum of the windows; check a few inside the move.
  for (const double t : {1.0, 1.2, 0.05, 0.3, 1.35}) {
    for (int k = 0; k < n; ++k) {
      const double left = traj.derivative(t - 1e-10, k);
      const double right = traj.derivative(t + 1e-10, k);
      const double scale = std::pow(20.0, k) * 2.0;
      EXPECT_NEAR(left, right, 1e-6 * scale) << "t " << t << " k " << k;
    }
  }
}

std::string error_of(const match::ffw::TrajectoryOptions& o) {
  try {
    const match::ffw::Trajectory traj(o);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Trajectory, BadOptionsNameTheField) {
  EXPECT_EQ(error_of({.limits = {1.0, 5.0, 0.0, 1000.0}}),
            "limits[2]: must be positive and finite, got 0");
  EXPECT_EQ(error_of({.limits = {-1.0, 5.0, 50.0, 1000.0}}),
            "limits[0]: must be positive and finite, got -1");
  EXPECT_EQ(error_of({.q0 = 1.0, .q1 = 1.0}), "q1: must differ from q0 (no move)");
  EXPECT_EQ(error_of({.extra_smoothing = 9}), "extra_smoothing: must be between 0 and 8, got 9");
  EXPECT_EQ(error_of({.settle_s = -1.0}), "settle_s: must not be negative, got -1");
}

}  // namespace
