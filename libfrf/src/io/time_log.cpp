// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/time_log.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <system_error>
#include <unordered_set>

#include "common/atomic_file.hpp"
#include "common/text.hpp"
#include "csv_table.hpp"
#include "frf/error.hpp"

namespace frf {
namespace {

constexpr std::string_view kFormat = "frfkit.log/1";
constexpr double kMaxJitter = 1e-6;  // docs/FORMATS.md §1

using detail::trim;

std::string short_number(double x) {
  std::array<char, 32> buf{};
  const auto res =
      std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::general, 3);
  return {buf.data(), res.ptr};
}

std::string time_increases(double t, const double* previous) {
  if (previous == nullptr || t > *previous) return {};
  return "time does not increase (" + format_double(t) + " after " + format_double(*previous) + ")";
}

/// The name of the time column in the file (docs/FORMATS.md §1): `t` unless `options` name one.
std::string_view time_name(const ReadLogOptions& options) {
  return options.time_column.empty() ? std::string_view("t") : options.time_column;
}

/// The table rules of a log: a time column that increases, and is there if `options` name it.
detail::CsvTableOptions log_table_options(const ReadLogOptions& options) {
  detail::CsvTableOptions table{
      .format = kFormat, .required = {}, .checks = {{time_name(options), &time_increases}}};
  if (!options.time_column.empty()) table.required.emplace_back(options.time_column);
  return table;
}

void check_sample_rate(const detail::CsvTable& table, const std::string& file,
                       const ReadLogOptions& options) {
  const std::optional<std::string> rate = find_meta(table.metadata, "sample_rate_hz");
  if (!rate) {
    if (table.find(time_name(options)) != detail::CsvTable::npos || options.sample_rate_known) {
      return;
    }
    throw InputError(file, 0, "sample_rate_hz",
                     "missing: a log without a 't' column needs '# sample_rate_hz: <Hz>'");
  }
  const std::optional<double> v = parse_number(*rate);
  if (!v || *v <= 0.0) {
    throw InputError(file, table.meta_line("sample_rate_hz"), "sample_rate_hz",
                     "'" + *rate + "' is not a positive number");
  }
}

void check_even_time(const detail::CsvTable& table, std::size_t column, const std::string& file) {
  const std::vector<double>& t = table.columns[column];
  if (t.size() < 3) return;
  const double mean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  double worst = 0.0;
  std::size_t worst_row = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double deviation = std::abs((t[k] - t[k - 1]) - mean) / mean;
    if (deviation > worst) {
      worst = deviation;
      worst_row = k;
    }
  }
  if (worst > kMaxJitter) {
    throw InputError(file, 0, table.names[column],
                     "uneven sampling: step at line " + std::to_string(table.line(worst_row)) +
                         " deviates by " + short_number(worst) + " of the mean step (limit 1e-6)");
  }
}

bool clean_text(std::string_view s) {
  return s.find_first_of("\n\r") == std::string_view::npos && trim(s) == s;
}

/// Whether a header field reads back as itself (the first one must not start a comment).
bool readable_name(std::string_view name, bool first) {
  return !name.empty() && clean_text(name) && name.find(',') == std::string_view::npos &&
         !(first && name.front() == '#');
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text.append(text.empty() ? "" : ", ").append(name);
  return text;
}

void check_writable(const TimeLog& log) {
  if (log.names.empty()) throw std::invalid_argument("write_log: the log has no columns");
  if (log.columns.size() != log.names.size()) {
    throw std::invalid_argument("write_log: " + std::to_string(log.names.size()) + " names but " +
                                std::to_string(log.columns.size()) + " columns");
  }
  std::unordered_set<std::string_view> seen;
  for (std::size_t i = 0; i < log.names.size(); ++i) {
    const std::string& name = log.names[i];
    if (!readable_name(name, i == 0) || !seen.insert(name).second) {
      throw std::invalid_argument("write_log: column name '" + name + "' would not read back");
    }
    if (log.columns[i].size() != log.columns.front().size()) {
      throw std::invalid_argument("write_log: column '" + name + "' has " +
                                  std::to_string(log.columns[i].size()) + " values, column '" +
                                  log.names.front() + "' " +
                                  std::to_string(log.columns.front().size()));
    }
    const auto bad = std::find_if(log.columns[i].begin(), log.columns[i].end(),
                                  [](double v) { return !std::isfinite(v); });
    if (bad != log.columns[i].end()) {
      throw std::invalid_argument("write_log: column '" + name + "' row " +
                                  std::to_string(bad - log.columns[i].begin()) + " is not finite");
    }
  }
  for (const auto& [key, value] : log.metadata) {
    if (key.empty() || !clean_text(key) || key.find(": ") != std::string::npos ||
        !clean_text(value)) {
      std::string what = "write_log: metadata '";
      what.append(key).append(": ").append(value).append("' would not read back");
      throw std::invalid_argument(what);
    }
  }
}

/// One column as write_log writes it (docs/FORMATS.md §1, "Logger-style files").
struct WrittenColumn {
  const std::vector<double>* values = nullptr;
  std::string source;  // the log's name
  std::string name;    // the header's
  double factor = 1.0;
  bool scaled = false;
  int digits = 0;
};

std::string logged_number(double value, const WrittenColumn& c) {
  const double x = c.scaled ? value / c.factor : value;
  if (c.scaled && std::round(x) * c.factor == value) {
    std::array<char, 320> buf{};               // room for any whole double in fixed notation
    const double whole = std::round(x) + 0.0;  // a count of −0 is written 0
    const auto res =
        std::to_chars(buf.data(), buf.data() + buf.size(), whole, std::chars_format::fixed);
    return {buf.data(), res.ptr};
  }
  if (c.digits == 0) return format_double(x);
  std::array<char, 32> buf{};
  const auto res =
      std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::general, c.digits);
  return {buf.data(), res.ptr};
}

/// The columns `options` (already validated against `log`) ask for.
std::vector<WrittenColumn> written_columns(const TimeLog& log, const WriteLogOptions& options) {
  std::vector<WrittenColumn> out;
  const std::vector<std::string>& names = options.columns.empty() ? log.names : options.columns;
  out.reserve(names.size());
  for (const std::string& name : names) {
    out.push_back({&log.column(name), name, name, 1.0, false, name == "t" ? 0 : options.digits});
  }
  auto find = [&out](const std::string& source) {
    return std::find_if(out.begin(), out.end(),
                        [&source](const WrittenColumn& c) { return c.source == source; });
  };
  for (const auto& [source, name] : options.rename) find(source)->name = name;
  for (const auto& [source, factor] : options.scale) {
    const auto it = find(source);
    it->factor = factor;
    it->scaled = true;
  }
  return out;
}

/// The log of a table read, after the checks of docs/FORMATS.md §1 that need the whole table.
TimeLog log_from_table(detail::CsvTable table, const std::string& file,
                       const ReadLogOptions& options) {
  check_sample_rate(table, file, options);
  const std::size_t t = table.find(time_name(options));
  if (t != detail::CsvTable::npos && options.require_even_time) check_even_time(table, t, file);
  if (t != detail::CsvTable::npos && table.names[t] != "t") {
    if (table.find("t") != detail::CsvTable::npos) {
      throw InputError(file, table.header_line, "header",
                       "column 't' beside the time column '" + table.names[t] + "'");
    }
    table.names[t] = "t";
  }
  TimeLog log;
  log.metadata = std::move(table.metadata);
  log.metadata.file = file;
  log.metadata.lines = std::move(table.meta_lines);
  log.names = std::move(table.names);
  log.columns = std::move(table.columns);
  return log;
}

}  // namespace

void WriteLogOptions::validate(const TimeLog& log) const {
  const std::vector<std::string>& written = columns.empty() ? log.names : columns;
  // The names one option lists: each in the log, written, and given once.
  auto check_names = [&](const char* flag, const std::vector<std::string>& names) {
    std::unordered_set<std::string_view> seen;
    for (const std::string& name : names) {
      if (!log.has(name)) {
        fail(flag, "no column '" + name + "' in the log (it has " + joined(log.names) + ")");
      }
      if (std::find(written.begin(), written.end(), name) == written.end()) {
        fail(flag,
             "column '" + name + "' is not written (the written ones: " + joined(written) + ")");
      }
      if (!seen.insert(name).second) fail(flag, "column '" + name + "' is given twice");
    }
  };
  auto firsts = [](const auto& pairs) {
    std::vector<std::string> out;
    out.reserve(pairs.size());
    for (const auto& pair : pairs) out.push_back(pair.first);
    return out;
  };
  check_names("--columns", columns);
  check_names("--rename", firsts(rename));
  check_names("--scale", firsts(scale));
  std::vector<std::string> header = written;
  for (const auto& [from, to] : rename) {
    *std::find(header.begin(), header.end(), from) = to;
  }
  std::unordered_set<std::string_view> seen;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (!readable_name(header[i], i == 0)) {
      fail("--rename", "'" + header[i] + "' would not read back as a column name");
    }
    if (!seen.insert(header[i]).second) {
      fail("--rename", "the header would name two columns '" + header[i] + "'");
    }
  }
  for (const auto& [name, factor] : scale) {
    if (!(std::isfinite(factor) && factor != 0.0)) {
      fail("--scale",
           name + ": the factor must be a non-zero number, got " + format_double(factor));
    }
  }
  if (digits < 0 || digits > 17) {
    fail("--digits",
         "must be from 1 to 17 (0: shortest round trip), got " + std::to_string(digits));
  }
}

std::size_t TimeLog::rows() const { return columns.empty() ? 0 : columns.front().size(); }

bool TimeLog::has(std::string_view name) const {
  return std::find(names.begin(), names.end(), name) != names.end();
}

const std::vector<double>& TimeLog::column(std::string_view name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw std::out_of_range("TimeLog: no column '" + std::string(name) + "'");
  }
  return columns.at(static_cast<std::size_t>(it - names.begin()));
}

std::vector<double>& TimeLog::add_column(std::string name, std::vector<double> values) {
  const auto index =
      static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  const bool replacing = index < names.size();
  const bool only = names.empty() || (replacing && names.size() == 1);
  if (!only && values.size() != columns[replacing && index == 0 ? 1 : 0].size()) {
    throw std::invalid_argument("TimeLog: column '" + name + "' has " +
                                std::to_string(values.size()) + " values, the log " +
                                std::to_string(rows()) + " rows");
  }
  if (replacing) {
    columns[index] = std::move(values);
    return columns[index];
  }
  names.push_back(std::move(name));
  columns.push_back(std::move(values));
  return columns.back();
}

std::optional<std::string> TimeLog::meta(std::string_view key) const {
  return find_meta(metadata, key);
}

void TimeLog::set_meta(std::string key, std::string value) {
  frf::set_meta(metadata, std::move(key), std::move(value));
}

TimeLog read_log(std::istream& in, const std::string& name_for_errors,
                 const ReadLogOptions& options) {
  return log_from_table(detail::read_csv_table(in, name_for_errors, log_table_options(options)),
                        name_for_errors, options);
}

TimeLog read_log(const std::string& path, const ReadLogOptions& options) {
  return log_from_table(detail::read_csv_table_file(path, log_table_options(options)), path,
                        options);
}

void write_log(std::ostream& out, const TimeLog& log, const WriteLogOptions& options) {
  check_writable(log);
  options.validate(log);
  const std::vector<WrittenColumn> columns = written_columns(log, options);
  std::string text;
  if (options.metadata) {
    text = "# format: " + std::string(kFormat) + "\n";
    for (const auto& [key, value] : log.metadata) {
      if (key != "format") text.append("# ").append(key).append(": ").append(value).append("\n");
    }
  }
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) text += ',';
    text += columns[i].name;
  }
  text += '\n';
  out << text;
  const std::size_t n = log.rows();
  for (std::size_t r = 0; r < n; ++r) {
    text.clear();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (i > 0) text += ',';
      text += logged_number((*columns[i].values)[r], columns[i]);
    }
    text += '\n';
    out << text;
  }
}

void write_log(const std::string& path, const TimeLog& log, const WriteLogOptions& options) {
  write_file_atomically(path,
                        [&log, &options](std::ostream& out) { write_log(out, log, options); });
}

}  // namespace frf
