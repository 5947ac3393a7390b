// SPDX-License-Identifier: GPL-3.0-or-later
#include "csv_table.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <iterator>
#include <system_error>
#include <unordered_set>

#include "frf/error.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace frf::detail {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
/// Rows read before the columns are reserved for the rest of a seekable stream.
constexpr std::size_t kRowsBeforeEstimate = 4096;

bool is_blank(char c) { return c == ' ' || c == '\t'; }

/// Asks for transparent huge pages for the reserved storage of a large column, as numpy does for
/// its large arrays: the first touch of each 4 KiB page is a page fault, and on a virtual machine
/// these faults can cost more than parsing the numbers. A hint only (Linux; without effect where
/// transparent huge pages are off).
void advise_huge_pages(std::vector<double>& column) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  static const auto kPage = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  const std::size_t bytes = column.capacity() * sizeof(double);
  if (bytes < (std::size_t{4} << 20)) return;
  char* const begin = reinterpret_cast<char*>(column.data());
  const std::size_t lead = (kPage - reinterpret_cast<std::uintptr_t>(begin) % kPage) % kPage;
  madvise(begin + lead, (bytes - lead) / kPage * kPage, MADV_HUGEPAGE);
#else
  (void)column;
#endif
}

/// Bytes from the read position to the end of a seekable stream; 0 when unknown (a pipe).
std::size_t bytes_left(std::istream& in) {
  if (!in.good()) return 0;
  const std::istream::pos_type here = in.tellg();
  if (here == std::istream::pos_type(-1)) return 0;
  in.seekg(0, std::ios::end);
  const std::istream::pos_type end = in.tellg();
  in.clear();  // a failed seek sets failbit only
  in.seekg(here);
  if (!in || end == std::istream::pos_type(-1) || end < here) {
    in.clear();
    return 0;
  }
  return static_cast<std::size_t>(end - here);
}

/// Splits a stream into lines (without '\n') through one large buffer that grows only for a
/// line longer than itself. The text after the last '\n' is a line only if it is not empty.
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& file) : in_(in), file_(file), buf_(kChunkBytes) {}

  /// Bytes handed out so far, line ends included.
  std::size_t consumed() const { return offset_ + begin_; }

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
    offset_ += begin_;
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
  std::size_t offset_ = 0;  // bytes of the stream before buf_[0]
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool at_end_ = false;
};

class TableParser {
 public:
  TableParser(const std::string& file, const CsvTableOptions& options)
      : file_(file), options_(options) {}

  CsvTable parse(std::istream& in) {
    bytes_total_ = bytes_left(in);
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
      } else if (table_.header_line == 0) {
        header(line, line_no);
        rows_start_ = reader.consumed();
      } else {
        row(line, line_no);
        const std::size_t rows = table_.rows();
        if (bytes_total_ != 0 && rows >= kRowsBeforeEstimate &&
            rows == table_.columns.front().capacity()) {
          reserve(reader.consumed());
        }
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
    if (key == "format" && value != options_.format) {
      throw InputError(file_, line_no, "format",
                       "unsupported format '" + std::string(value) + "' (expected " +
                           std::string(options_.format) + ")");
    }
    Metadata& metadata = table_.metadata;
    const auto it = std::find_if(metadata.begin(), metadata.end(),
                                 [&](const auto& kv) { return kv.first == key; });
    if (it == metadata.end()) {
      metadata.emplace_back(key, value);
      table_.meta_lines.push_back(line_no);
    } else {
      it->second = value;
      table_.meta_lines[static_cast<std::size_t>(it - metadata.begin())] = line_no;
    }
  }

  void header(std::string_view line, std::size_t line_no) {
    table_.header_line = line_no;
    std::vector<std::string>& names = table_.names;
    std::unordered_set<std::string_view> seen;
    std::size_t pos = 0;
    for (;;) {
      const std::size_t comma = std::min(line.find(',', pos), line.size());
      const std::string_view name = trim(line.substr(pos, comma - pos));
      if (name.empty()) {
        throw InputError(file_, line_no, "header",
                         "column " + std::to_string(names.size() + 1) + " has no name");
      }
      if (!seen.insert(name).second) {
        throw InputError(file_, line_no, "header", "duplicate column '" + std::string(name) + "'");
      }
      names.emplace_back(name);
      if (comma == line.size()) break;
      pos = comma + 1;
    }
    for (const std::string_view name : options_.required) {
      if (table_.find(name) == CsvTable::npos) {
        throw InputError(file_, line_no, "header", "missing column '" + std::string(name) + "'");
      }
    }
    table_.columns.resize(names.size());
    fields_.resize(names.size());
    checks_.assign(names.size(), nullptr);
    for (const ColumnCheck& c : options_.checks) {
      const std::size_t i = table_.find(c.column);
      if (i != CsvTable::npos) checks_[i] = c.check;
    }
  }

  /// Reserves the columns for the rows still to come, estimated from the bytes per row so far
  /// with 10 % to spare (at least half the rows so far, as a vector grows, so that a poor
  /// estimate costs no more than the vector's own growth).
  void reserve(std::size_t consumed) {
    const std::size_t rows = table_.rows();
    const double per_row = static_cast<double>(consumed - rows_start_) / static_cast<double>(rows);
    const auto left = static_cast<double>(bytes_total_ > consumed ? bytes_total_ - consumed : 0);
    const auto more = static_cast<std::size_t>(1.1 * left / per_row) + 1024;
    for (std::vector<double>& column : table_.columns) {
      column.reserve(rows + std::max(more, rows / 2));
      advise_huge_pages(column);
    }
  }

  /// Reads a well-formed row (n fields, each a finite number with optional blanks around it)
  /// into fields_ in one pass; false, with nothing stored, for anything else, which row() then
  /// reads field by field for the exact error.
  bool read_fields(std::string_view line) {
    const char* p = line.data();
    const char* const end = p + line.size();
    const std::size_t n = fields_.size();
    for (std::size_t i = 0; i < n; ++i) {
      while (p != end && is_blank(*p)) ++p;
      const auto [next, ec] = std::from_chars(p, end, fields_[i]);
      if (ec != std::errc() || !std::isfinite(fields_[i])) return false;
      p = next;
      while (p != end && is_blank(*p)) ++p;
      if (i + 1 == n) return p == end;
      if (p == end || *p != ',') return false;
      ++p;
    }
    return false;
  }

  void row(std::string_view line, std::size_t line_no) {
    const std::size_t n = table_.names.size();
    const std::size_t row_index = table_.columns.front().size();
    if (read_fields(line)) {
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<double>& column = table_.columns[i];
        if (checks_[i] != nullptr) {
          const std::string reason =
              checks_[i](fields_[i], row_index > 0 ? &column.back() : nullptr);
          if (!reason.empty()) throw InputError(file_, line_no, table_.names[i], reason);
        }
        column.push_back(fields_[i]);
      }
      table_.row_lines.add(row_index, line_no);
      return;
    }
    const auto fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (fields != n) {
      throw InputError(file_, line_no, "row",
                       "expected " + std::to_string(n) + " fields, got " + std::to_string(fields));
    }
    std::size_t pos = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t comma = std::min(line.find(',', pos), line.size());
      const double v = number(trim(line.substr(pos, comma - pos)), line_no, table_.names[i]);
      std::vector<double>& column = table_.columns[i];
      if (checks_[i] != nullptr) {
        const std::string reason = checks_[i](v, row_index > 0 ? &column.back() : nullptr);
        if (!reason.empty()) throw InputError(file_, line_no, table_.names[i], reason);
      }
      column.push_back(v);
      pos = comma + 1;
    }
    table_.row_lines.add(row_index, line_no);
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

  CsvTable finish() {
    if (table_.header_line == 0) {
      throw InputError(file_, 0, "file", "no header line (the file is empty or only comments)");
    }
    if (table_.columns.front().empty()) {
      throw InputError(
          file_, 0, "file",
          "no data rows after the header (line " + std::to_string(table_.header_line) + ")");
    }
    return std::move(table_);
  }

  const std::string& file_;
  const CsvTableOptions& options_;
  CsvTable table_;
  std::vector<ValueCheck> checks_;  // per column, nullptr where there is none
  std::vector<double> fields_;      // the values of the row being read
  std::size_t bytes_total_ = 0;     // bytes of a seekable stream, 0 when unknown
  std::size_t rows_start_ = 0;      // bytes before the first row
};

}  // namespace

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

void RowLines::add(std::size_t row, std::size_t line) {
  if (starts_.empty() || starts_.back().second + (row - starts_.back().first) != line) {
    starts_.emplace_back(row, line);
  }
}

std::size_t RowLines::line(std::size_t row) const {
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), row,
                                   [](std::size_t r, const auto& s) { return r < s.first; });
  const auto& [first_row, first_line] = *std::prev(it);
  return first_line + (row - first_row);
}

std::size_t CsvTable::find(std::string_view name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? npos : static_cast<std::size_t>(it - names.begin());
}

std::size_t CsvTable::meta_line(std::string_view key) const {
  for (std::size_t i = 0; i < metadata.size(); ++i) {
    if (metadata[i].first == key) return meta_lines[i];
  }
  return 0;
}

CsvTable read_csv_table(std::istream& in, const std::string& file, const CsvTableOptions& options) {
  return TableParser(file, options).parse(in);
}

std::ifstream open_input(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(
        path, 0, "file",
        "cannot open: " + std::string(err != 0 ? std::strerror(err) : "unknown error"));
  }
  return in;
}

}  // namespace frf::detail
