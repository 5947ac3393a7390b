// SPDX-License-Identifier: GPL-3.0-or-later
// A time log in memory as views of its columns, which the estimate reads without a copy
// (the Python module's numpy arrays, or a log read from a file).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"
#include "frf/time_log.hpp"

namespace frfkit::cli {

/// One log: its metadata and named columns, all of one length unless the maker says otherwise
/// (estimate_frf checks). Whoever makes it keeps the columns alive while it is used.
struct LogView {
  frf::Metadata metadata;
  std::vector<std::pair<std::string, std::span<const double>>> columns;

  bool has(std::string_view name) const;
  /// The column `name`; throws std::out_of_range naming it if there is none.
  std::span<const double> column(std::string_view name) const;
};

/// The view of every column of `log`.
LogView view_of(const frf::TimeLog& log);

/// A copy of the viewed log. Throws std::invalid_argument for columns of different lengths.
frf::TimeLog time_log_of(const LogView& log);

}  // namespace frfkit::cli
