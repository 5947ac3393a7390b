// SPDX-License-Identifier: GPL-3.0-or-later
// The page-fault hints of the CSV reader's columns (libfrf/src/column_pages.hpp): hints only,
// so a column reserved or prefaulted through them holds exactly what it held before.
#include "../libfrf/src/column_pages.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

namespace {

/// 0.5, 1.5, 2.5, …: every value distinct and exact.
std::vector<double> ramp(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i) + 0.5;
  return v;
}

TEST(ColumnPages, ReserveKeepsValuesAndReservesSmallAndLargeColumns) {
  // 1000 values (8 kB, no hint) and 2^20 values (8 MiB, above the huge-page threshold).
  for (const std::size_t capacity : {std::size_t{1000}, std::size_t{1} << 20}) {
    std::vector<double> column = ramp(100);
    frf::detail::reserve_column(column, capacity);
    EXPECT_GE(column.capacity(), capacity);
    EXPECT_EQ(column, ramp(100));
  }
}

TEST(ColumnPages, PrefaultLeavesValuesAsTheyAre) {
  constexpr std::size_t kRows = std::size_t{1} << 20;
  const std::vector<double> values = ramp(kRows / 2);
  std::vector<double> column;
  frf::detail::reserve_column(column, kRows);
  column.assign(values.begin(), values.end());  // within the reserved storage
  ASSERT_GE(column.capacity(), kRows);
  // Ranges already written, an empty one, and the reserved storage past the values (as the
  // chunked reader prefaults it before it resizes the column).
  frf::detail::prefault(column, 0, kRows / 4);
  frf::detail::prefault(column, kRows / 4, kRows / 2);
  frf::detail::prefault(column, kRows / 8, kRows / 8);
  frf::detail::prefault(column, kRows / 2, kRows);
  EXPECT_EQ(column, values);
  const double* storage = column.data();
  column.resize(kRows);
  EXPECT_EQ(column.data(), storage);  // no reallocation: the prefaulted pages are the ones used
  for (std::size_t i = kRows / 2; i < kRows; ++i) ASSERT_EQ(column[i], 0.0) << i;
  column.resize(kRows / 2);
  EXPECT_EQ(column, values);
}

}  // namespace
