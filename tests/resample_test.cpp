// SPDX-License-Identifier: GPL-3.0-or-later
// `--resample`: a jittery log linearly interpolated onto its mean step (docs/FORMATS.md §1).
#include "frf/resample.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace {

TEST(Resample, InterpolatesEveryColumnOntoTheMeanStep) {
  // t jitters by ±0.2 of a 1 ms step; x = 3 + 2t is linear, so interpolation is exact.
  frf::TimeLog log;
  std::vector<double> t, x;
  for (int k = 0; k <= 1000; ++k) {
    const double jitter = (k == 0 || k == 1000) ? 0.0 : 0.2e-3 * std::sin(1.7 * k);
    t.push_back(k * 1e-3 + jitter);
    x.push_back(3.0 + 2.0 * t.back());
  }
  log.add_column("t", t);
  log.add_column("acc_m", x);
  log.set_meta("hold", "zoh");
  frf::ResampleReport rep;
  const frf::TimeLog out = frf::resample_to_mean_step(log, &rep);
  EXPECT_DOUBLE_EQ(rep.step_s, 1e-3);
  EXPECT_EQ(out.meta("sample_rate_hz"), "1000");
  EXPECT_EQ(out.meta("hold"), "zoh");
  ASSERT_EQ(out.rows(), 1001U);
  for (std::size_t k = 0; k < out.rows(); ++k) {
    EXPECT_NEAR(out.column("t")[k], 1e-3 * static_cast<double>(k), 1e-15);
    EXPECT_NEAR(out.column("acc_m")[k], 3.0 + 2.0 * out.column("t")[k], 1e-12);
  }
  // The worst jitter and where it was.
  double worst = 0.0;
  std::size_t row = 0;
  for (int k = 1; k < 1000; ++k) {
    const double j = std::abs(0.2 * std::sin(1.7 * k));
    if (j > worst) {
      worst = j;
      row = static_cast<std::size_t>(k);
    }
  }
  EXPECT_NEAR(rep.worst_jitter, worst, 1e-9);
  EXPECT_EQ(rep.worst_row, row);
}

}  // namespace
