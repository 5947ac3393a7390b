// SPDX-License-Identifier: GPL-3.0-or-later
#include "log_view.hpp"

#include <algorithm>
#include <stdexcept>

namespace frfkit::cli {

bool LogView::has(std::string_view name) const {
  return std::any_of(columns.begin(), columns.end(),
                     [name](const auto& c) { return c.first == name; });
}

std::span<const double> LogView::column(std::string_view name) const {
  const auto it = std::find_if(columns.begin(), columns.end(),
                               [name](const auto& c) { return c.first == name; });
  if (it == columns.end()) throw std::out_of_range("no column '" + std::string(name) + "'");
  return it->second;
}

LogView view_of(const frf::TimeLog& log) {
  LogView view{.metadata = log.metadata, .columns = {}};
  for (std::size_t i = 0; i < log.names.size(); ++i) {
    view.columns.emplace_back(log.names[i], log.columns[i]);
  }
  return view;
}

frf::TimeLog time_log_of(const LogView& log) {
  frf::TimeLog copy;
  copy.metadata = log.metadata;
  for (const auto& [name, values] : log.columns) {
    copy.add_column(name, {values.begin(), values.end()});
  }
  return copy;
}

}  // namespace frfkit::cli
