// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "frf/error.hpp"

TEST(InputError, ComposesFileLineFieldAndReason) {
  const frf::InputError e("log.csv", 12, "acc_m", "'abc' is not a number");
  EXPECT_STREQ(e.what(), "log.csv:12: acc_m: 'abc' is not a number");
}
