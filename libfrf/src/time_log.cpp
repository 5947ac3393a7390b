// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/time_log.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <iterator>
#include <ostream>
#include <stdexcept>
#include <system_error>
#include <unordered_set>

#include "frf/atomic_file.hpp"
#include "frf/error.hpp"

namespace frf {
namespace {

constexpr std::string_view kFormat = "frfkit.log/1";
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
constexpr double kMaxJitter = 1e-6;  // FORMATS.md §1

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits a stream into lines (without '\n') through one large buffer that grows only for a
/// line longer than itself. The text after the last '\n' is a line only if it is not empty.
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& file) : in_(in), file_(file), buf_(kChunkBytes) {}

  bool next(std::string_view& line) {
    for (;;) {
      const char* first = buf_.data() + begin_;
      if (const void* nl = std::memchr(first, '\n', end_ - begin_)) {
        const auto* last = static_cast<const char*>(nl);
        line = {first, static_cast<std::size_t>(last - first)};
        begin_ += line.size() + 1;
        return true;
      }
      if (at_end_) {
        if (begin_ == end_) return false;
        line = {first, end_ - begin_};
        begin_ = end_;
        return true;
      }
      refill();
    }
  }

 private:
  void refill() {
    const std::size_t kept = end_ - begin_;
    std::memmove(buf_.data(), buf_.data() + begin_, kept);
    begin_ = 0;
    end_ = kept;
    if (end_ == buf_.size()) buf_.resize(2 * buf_.size());
    errno = 0;
    in_.read(buf_.data() + end_, static_cast<std::streamsize>(buf_.size() - end_));
    if (in_.bad()) {
      const int err = errno;
      throw InputError(file_, 0, "file",
                       "cannot read: " + std::string(err != 0 ? std::strerror(err) : "read error"));
    }
    end_ += static_cast<std::size_t>(in_.gcount());
    if (!in_) at_end_ = true;
  }

  std::istream& in_;
  const std::string& file_;
  std::vector<char> buf_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool at_end_ = false;
};

/// Maps row indices to file lines; rows are contiguous except where comments interrupt them.
class RowLines {
 public:
  void add(std::size_t row, std::size_t line) {
    if (starts_.empty() || starts_.back().second + (row - starts_.back().first) != line) {
      starts_.emplace_back(row, line);
    }
  }
  std::size_t line(std::size_t row) const {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), row,
                                     [](std::size_t r, const auto& s) { return r < s.first; });
    const auto& [first_row, first_line] = *std::prev(it);
    return first_line + (row - first_row);
  }

 private:
  std::vector<std::pair<std::size_t, std::size_t>> starts_;
};

std::string short_number(double x) {
  std::array<char, 32> buf{};
  const auto res =
      std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::general, 3);
  return {buf.data(), res.ptr};
}

class LogParser {
 public:
  LogParser(const std::string& file, const ReadLogOptions& options)
      : file_(file), options_(options) {}

  TimeLog parse(std::istream& in) {
    LineReader reader(in, file_);
    std::string_view line;
    std::size_t line_no = 0;
    std::size_t pending_empty = 0;  // line of an empty line not yet known to be at the end
    while (reader.next(line)) {
      ++line_no;
      if (line_no == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (trim(line).empty()) {
        if (pending_empty == 0) pending_empty = line_no;
        continue;
      }
      if (pending_empty != 0) {
        throw InputError(file_, pending_empty, "row",
                         "empty line (allowed only at the end of the file)");
      }
      if (line.front() == '#') {
        comment(line, line_no);
      } else if (header_line_ == 0) {
        header(line, line_no);
      } else {
        row(line, line_no);
      }
    }
    return finish();
  }

 private:
  void comment(std::string_view line, std::size_t line_no) {
    if (!line.starts_with("# ")) return;
    const std::string_view text = line.substr(2);
    const std::size_t colon = text.find(": ");
    if (colon == std::string_view::npos) return;
    const std::string_view key = trim(text.substr(0, colon));
    if (key.empty()) return;
    const std::string_view value = trim(text.substr(colon + 2));
    if (key == "format" && value != kFormat) {
      throw InputError(file_, line_no, "format",
                       "unsupported format '" + std::string(value) + "' (expected " +
                           std::string(kFormat) + ")");
    }
    const auto it = std::find_if(log_.metadata.begin(), log_.metadata.end(),
                                 [&](const auto& kv) { return kv.first == key; });
    if (it == log_.metadata.end()) {
      log_.metadata.emplace_back(key, value);
      meta_lines_.push_back(line_no);
    } else {
      it->second = value;
      meta_lines_[static_cast<std::size_t>(it - log_.metadata.begin())] = line_no;
    }
  }

  void header(std::string_view line, std::size_t line_no) {
    header_line_ = line_no;
    std::unordered_set<std::string_view> seen;
    std::size_t pos = 0;
    for (;;) {
      const std::size_t comma = std::min(line.find(',', pos), line.size());
      const std::string_view name = trim(line.substr(pos, comma - pos));
      if (name.empty()) {
        throw InputError(file_, line_no, "header",
                         "column " + std::to_string(log_.names.size() + 1) + " has no name");
      }
      if (!seen.insert(name).second) {
        throw InputError(file_, line_no, "header", "duplicate column '" + std::string(name) + "'");
      }
      log_.names.emplace_back(name);
      if (comma == line.size()) break;
      pos = comma + 1;
    }
    log_.columns.resize(log_.names.size());
    const auto t = std::find(log_.names.begin(), log_.names.end(), "t");
    if (t != log_.names.end()) t_index_ = static_cast<std::size_t>(t - log_.names.begin());
  }

  void row(std::string_view line, std::size_t line_no) {
    const std::size_t n = log_.names.size();
    const auto fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (fields != n) {
      throw InputError(file_, line_no, "row",
                       "expected " + std::to_string(n) + " fields, got " + std::to_string(fields));
    }
    const std::size_t row_index = log_.columns.front().size();
    std::size_t pos = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t comma = std::min(line.find(',', pos), line.size());
      const double v = number(trim(line.substr(pos, comma - pos)), line_no, log_.names[i]);
      if (i == t_index_ && row_index > 0) {
        const double previous = log_.columns[i].back();
        if (!(v > previous)) {
          throw InputError(file_, line_no, "t",
                           "time does not increase (" + format_double(v) + " after " +
                               format_double(previous) + ")");
        }
      }
      log_.columns[i].push_back(v);
      pos = comma + 1;
    }
    row_lines_.add(row_index, line_no);
  }

  double number(std::string_view text, std::size_t line_no, const std::string& column) const {
    if (text.empty()) throw InputError(file_, line_no, column, "empty field");
    std::string_view digits = text;
    if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec == std::errc::result_out_of_range && end == digits.data() + digits.size()) {
      throw InputError(file_, line_no, column,
                       "'" + std::string(text) + "' is out of the range of a double");
    }
    if (ec != std::errc() || end != digits.data() + digits.size()) {
      throw InputError(file_, line_no, column, "'" + std::string(text) + "' is not a number");
    }
    if (!std::isfinite(v)) {
      throw InputError(file_, line_no, column, std::string(text) + " is not a finite number");
    }
    return v;
  }

  std::size_t meta_line(std::string_view key) const {
    for (std::size_t i = 0; i < log_.metadata.size(); ++i) {
      if (log_.metadata[i].first == key) return meta_lines_[i];
    }
    return 0;
  }

  void check_sample_rate() const {
    const std::optional<std::string> rate = log_.meta("sample_rate_hz");
    if (!rate) {
      if (t_index_ != kNone) return;
      throw InputError(file_, 0, "sample_rate_hz",
                       "missing: a log without a 't' column needs '# sample_rate_hz: <Hz>'");
    }
    const std::string_view text = *rate;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v) || v <= 0.0) {
      throw InputError(file_, meta_line("sample_rate_hz"), "sample_rate_hz",
                       "'" + *rate + "' is not a positive number");
    }
  }

  void check_even_time() const {
    const std::vector<double>& t = log_.columns[t_index_];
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
      throw InputError(file_, 0, "t",
                       "uneven sampling: step at line " +
                           std::to_string(row_lines_.line(worst_row)) + " deviates by " +
                           short_number(worst) + " of the mean step (limit 1e-6)");
    }
  }

  TimeLog finish() {
    if (header_line_ == 0) {
      throw InputError(file_, 0, "file", "no header line (the file is empty or only comments)");
    }
    if (log_.columns.front().empty()) {
      throw InputError(file_, 0, "file",
                       "no data rows after the header (line " + std::to_string(header_line_) + ")");
    }
    check_sample_rate();
    if (t_index_ != kNone && options_.require_even_time) check_even_time();
    return std::move(log_);
  }

  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  const std::string& file_;
  const ReadLogOptions& options_;
  TimeLog log_;
  std::vector<std::size_t> meta_lines_;  // file line of each metadata entry
  std::size_t header_line_ = 0;
  std::size_t t_index_ = kNone;
  RowLines row_lines_;
};

bool clean_text(std::string_view s) {
  return s.find_first_of("\n\r") == std::string_view::npos && trim(s) == s;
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
    if (name.empty() || !clean_text(name) || name.find(',') != std::string::npos ||
        (i == 0 && name.front() == '#') || !seen.insert(name).second) {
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

}  // namespace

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
  return LogParser(name_for_errors, options).parse(in);
}

TimeLog read_log(const std::string& path, const ReadLogOptions& options) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(
        path, 0, "file",
        "cannot open: " + std::string(err != 0 ? std::strerror(err) : "unknown error"));
  }
  return read_log(in, path, options);
}

void write_log(std::ostream& out, const TimeLog& log) {
  check_writable(log);
  std::string text = "# format: " + std::string(kFormat) + "\n";
  for (const auto& [key, value] : log.metadata) {
    if (key != "format") text.append("# ").append(key).append(": ").append(value).append("\n");
  }
  for (std::size_t i = 0; i < log.names.size(); ++i) {
    if (i > 0) text += ',';
    text += log.names[i];
  }
  text += '\n';
  out << text;
  const std::size_t n = log.rows();
  for (std::size_t r = 0; r < n; ++r) {
    text.clear();
    for (std::size_t i = 0; i < log.columns.size(); ++i) {
      if (i > 0) text += ',';
      text += format_double(log.columns[i][r]);
    }
    text += '\n';
    out << text;
  }
}

void write_log(const std::string& path, const TimeLog& log) {
  write_file_atomically(path, [&log](std::ostream& out) { write_log(out, log); });
}

}  // namespace frf
