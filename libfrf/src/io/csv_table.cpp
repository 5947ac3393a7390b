// SPDX-License-Identifier: GPL-3.0-or-later
#include "csv_table.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <functional>
#include <istream>
#include <iterator>
#include <span>
#include <system_error>
#include <thread>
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
/// Files larger than this are parsed in chunks at once by read_csv_table_file.
constexpr std::size_t kParallelBytes = std::size_t{8} << 20;

bool is_blank(char c) { return c == ' ' || c == '\t'; }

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
/// Bytes [begin, end) of a file.
struct ByteRange {
  std::size_t begin = 0;
  std::size_t end = static_cast<std::size_t>(-1);
};

class LineReader {
 public:
  /// Reads `in` from its position, which is byte `range.begin` of the file, up to byte
  /// `range.end` (the end of the stream at most).
  LineReader(std::istream& in, const std::string& file, ByteRange range = {})
      : in_(in), file_(file), buf_(kChunkBytes), offset_(range.begin), limit_(range.end) {}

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
    const std::size_t want =
        std::min(buf_.size() - end_, limit_ - std::min(limit_, offset_ + end_));
    errno = 0;
    in_.read(buf_.data() + end_, static_cast<std::streamsize>(want));
    if (in_.bad()) {
      const int err = errno;
      throw InputError(file_, 0, "file",
                       "cannot read: " + std::string(err != 0 ? std::strerror(err) : "read error"));
    }
    const auto got = static_cast<std::size_t>(in_.gcount());
    end_ += got;
    if (!in_ || got < want || want == 0) at_end_ = true;
  }

  std::istream& in_;
  const std::string& file_;
  std::vector<char> buf_;
  std::size_t offset_ = 0;  // bytes of the stream before buf_[0]
  std::size_t limit_;       // byte of the stream to stop at
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool at_end_ = false;
};

/// Reads a well-formed row (fields.size() fields, each a finite number with optional blanks
/// around it) into `fields` in one pass; false, with `fields` unspecified, for anything else.
bool read_fields(std::string_view line, std::span<double> fields) {
  const char* p = line.data();
  const char* const end = p + line.size();
  const std::size_t n = fields.size();
  for (std::size_t i = 0; i < n; ++i) {
    while (p != end && is_blank(*p)) ++p;
    const auto [next, ec] = std::from_chars(p, end, fields[i]);
    if (ec != std::errc() || !std::isfinite(fields[i])) return false;
    p = next;
    while (p != end && is_blank(*p)) ++p;
    if (i + 1 == n) return p == end;
    if (p == end || *p != ',') return false;
    ++p;
  }
  return false;
}

/// Runs task(0) … task(n - 1), task(0) on this thread and each other one on a thread of its own,
/// and returns when all have; rethrows the first exception of a task.
void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task) {
  std::vector<std::exception_ptr> errors(n);
  const auto guarded = [&](std::size_t k) {
    try {
      task(k);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(n - 1);
  for (std::size_t k = 1; k < n; ++k) threads.emplace_back(guarded, k);
  guarded(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

/// A piece of the data rows of a file, read by one thread (TableParser::parse_file).
struct Chunk {
  std::size_t begin = 0;      // byte offset of its first line
  std::size_t end = 0;        // byte offset after its last line (after a '\n' but in the last)
  std::size_t lines = 0;      // lines in [begin, end)
  std::size_t first_row = 0;  // table row of its first line if all lines before are rows
  std::size_t rows = 0;       // well-formed rows read before it stopped
  std::size_t stop = 0;       // byte offset of the line it stopped at; `end` if none
};

/// Sizes every column to `total` values for a parse in which each chunk's thread writes the
/// rows of its chunk. On Linux it first asks for transparent huge pages, as numpy does for its
/// large arrays, and has each chunk's thread fault in the pages of its own rows
/// (MADV_POPULATE_WRITE, Linux 5.14 and later) before the zero fill: the first touch of each
/// 4 KiB page is a page fault, and on a virtual machine these faults can cost more than parsing
/// the numbers. Hints only, without effect where they are not supported.
void size_columns(std::vector<std::vector<double>>& columns, const std::vector<Chunk>& chunks,
                  std::size_t total) {
  for (std::vector<double>& column : columns) column.reserve(total);
#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(MADV_POPULATE_WRITE)
  static const auto kPage = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto advise = [](double* first, const double* last, int advice) {
    char* const begin = reinterpret_cast<char*>(first);
    const std::uintptr_t lead = reinterpret_cast<std::uintptr_t>(begin) % kPage;  // to a page
    madvise(begin - lead, lead + static_cast<std::size_t>(last - first) * sizeof(double), advice);
  };
  for (std::vector<double>& column : columns) {
    advise(column.data(), column.data() + total, MADV_HUGEPAGE);
  }
  run_parallel(chunks.size(), [&](std::size_t k) {
    for (std::vector<double>& column : columns) {
      double* const first = column.data() + chunks[k].first_row;
      advise(first, first + chunks[k].lines, MADV_POPULATE_WRITE);
    }
  });
#endif
  for (std::vector<double>& column : columns) column.resize(total);
}

/// Opens `path` positioned at byte `offset`.
std::ifstream open_at(const std::string& path, std::size_t offset) {
  std::ifstream in = open_input(path);
  in.seekg(static_cast<std::streamoff>(offset));
  if (!in) throw InputError(path, 0, "file", "cannot read: seek failed");
  return in;
}

/// Byte offset after the first '\n' at or after byte `at` of the file, or `size` if none.
std::size_t after_newline(const std::string& path, std::size_t at, std::size_t size) {
  std::ifstream in = open_at(path, at);
  LineReader reader(in, path, {.begin = at, .end = size});
  std::string_view line;
  return reader.next(line) ? reader.consumed() : size;
}

/// The '\n's in `text`; in blocks with a 32-bit count, which GCC vectorizes (3 times faster
/// than std::count's 64-bit one).
std::size_t count_newlines(std::string_view text) {
  constexpr std::size_t kBlock = 4096;
  std::size_t n = 0;
  for (std::size_t at = 0; at < text.size(); at += kBlock) {
    const std::string_view block = text.substr(at, kBlock);
    std::uint32_t in_block = 0;
    for (const char c : block) in_block += c == '\n' ? 1U : 0U;
    n += in_block;
  }
  return n;
}

/// Lines in bytes [begin, end) of the file, begin at a line start: the '\n's, and the text
/// after the last one if there is any (as LineReader splits them).
std::size_t count_lines(const std::string& path, std::size_t begin, std::size_t end) {
  std::ifstream in = open_at(path, begin);
  std::vector<char> buf(kChunkBytes);
  std::size_t lines = 0;
  char last = '\n';
  for (std::size_t at = begin; at < end;) {
    errno = 0;
    in.read(buf.data(), static_cast<std::streamsize>(std::min(buf.size(), end - at)));
    if (in.bad()) {
      const int err = errno;
      throw InputError(path, 0, "file",
                       "cannot read: " + std::string(err != 0 ? std::strerror(err) : "read error"));
    }
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    lines += count_newlines(std::string_view(buf.data(), got));
    last = buf[got - 1];
    at += got;
  }
  return last == '\n' ? lines : lines + 1;
}

class TableParser {
 public:
  TableParser(const std::string& file, const CsvTableOptions& options)
      : file_(file), options_(options) {}

  CsvTable parse(std::istream& in) {
    bytes_total_ = bytes_left(in);
    LineReader reader(in, file_);
    read_lines(reader, false);
    return finish();
  }

  /// As parse(in) for `in` opened on the file `file_`; a file larger than kParallelBytes has
  /// its data rows read in `chunks` pieces at once (see read_csv_table_file).
  CsvTable parse_file(std::istream& in, std::size_t chunks) {
    bytes_total_ = bytes_left(in);
    if (chunks < 2 || bytes_total_ <= kParallelBytes) return parse(in);
    std::size_t data_begin = 0;
    {
      LineReader reader(in, file_);
      if (!read_lines(reader, true)) return finish();
      data_begin = reader.consumed();
    }
    const std::size_t resume = parse_chunks(data_begin, chunks);
    if (resume < bytes_total_) {
      in.clear();
      in.seekg(static_cast<std::streamoff>(resume));
      if (!in) throw InputError(file_, 0, "file", "cannot read: seek failed");
      LineReader reader(in, file_, {.begin = resume});
      read_lines(reader, false);
    }
    return finish();
  }

 private:
  /// Reads lines on from the reader, which starts at a line start; with `header_only`, stops
  /// after the header and returns whether it has read one.
  bool read_lines(LineReader& reader, bool header_only) {
    std::string_view line;
    while (reader.next(line)) {
      ++line_no_;
      if (line_no_ == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (trim(line).empty()) {
        if (pending_empty_ == 0) pending_empty_ = line_no_;
        continue;
      }
      if (pending_empty_ != 0) {
        throw InputError(file_, pending_empty_, "row",
                         "empty line (allowed only at the end of the file)");
      }
      if (line.front() == '#') {
        comment(line, line_no_);
      } else if (table_.header_line == 0) {
        header(line, line_no_);
        rows_start_ = reader.consumed();
        if (header_only) return true;
      } else {
        row(line, line_no_);
        const std::size_t rows = table_.rows();
        if (bytes_total_ != 0 && rows >= kRowsBeforeEstimate &&
            rows == table_.columns.front().capacity()) {
          reserve(reader.consumed());
        }
      }
    }
    return table_.header_line != 0;
  }

  /// Reads the rows of bytes [data_begin, end) of the file (just after the header) in chunks at
  /// once, each split after a '\n', each chunk up to its first line that is not a well-formed row
  /// passing its checks (its first row unchecked but in chunk 0). Keeps the rows of the chunks in
  /// file order up to the first that stopped early or whose first row fails the checks against the
  /// row before, and returns the byte offset where the sequential reader takes over then (the
  /// size of the file when every line was read).
  std::size_t parse_chunks(std::size_t data_begin, std::size_t n) {
    std::vector<Chunk> chunks;
    const std::size_t size = bytes_total_;
    for (std::size_t k = 0, begin = data_begin; k < n && begin < size; ++k) {
      const std::size_t at = data_begin + (size - data_begin) / n * (k + 1);
      const std::size_t end = k + 1 < n ? after_newline(file_, std::max(at, begin), size) : size;
      chunks.push_back({.begin = begin, .end = end});
      begin = end;
    }
    if (chunks.empty()) return size;
    run_parallel(chunks.size(), [&](std::size_t k) {
      Chunk& c = chunks[k];
      c.lines = count_lines(file_, c.begin, c.end);
    });
    for (std::size_t k = 1; k < chunks.size(); ++k) {
      chunks[k].first_row = chunks[k - 1].first_row + chunks[k - 1].lines;
    }
    const std::size_t total = chunks.back().first_row + chunks.back().lines;
    size_columns(table_.columns, chunks, total);
    run_parallel(chunks.size(), [&](std::size_t k) { read_chunk(chunks[k], k == 0); });
    std::size_t rows = 0;
    std::size_t resume = size;
    for (std::size_t k = 0; k < chunks.size(); ++k) {
      const Chunk& c = chunks[k];
      if (k > 0 && (c.rows == 0 || !first_row_passes(c.first_row))) {
        resume = c.begin;
        break;
      }
      if (c.rows > 0) table_.row_lines.add(c.first_row, line_no_ + 1);
      rows += c.rows;
      line_no_ += c.rows;
      if (c.stop != c.end) {
        resume = c.stop;
        break;
      }
    }
    for (std::vector<double>& column : table_.columns) column.resize(rows);
    return resume;
  }

  /// Reads the lines of a chunk into the columns from row c.first_row on, up to the first that
  /// is not a well-formed row passing the checks (the first row checked only if `check_first`).
  void read_chunk(Chunk& c, bool check_first) {
    std::ifstream in = open_at(file_, c.begin);
    LineReader reader(in, file_, {.begin = c.begin, .end = c.end});
    std::vector<double> fields(table_.names.size());
    const std::size_t n = fields.size();
    std::size_t row = c.first_row;
    std::size_t stop = c.begin;
    std::string_view line;
    while (reader.next(line)) {
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!read_fields(line, fields)) break;
      bool passes = true;
      if (row > c.first_row || check_first) {
        for (std::size_t i = 0; i < n && passes; ++i) {
          if (checks_[i] == nullptr) continue;
          const double* previous = row > 0 ? &table_.columns[i][row - 1] : nullptr;
          passes = checks_[i](fields[i], previous).empty();
        }
      }
      if (!passes) break;
      for (std::size_t i = 0; i < n; ++i) table_.columns[i][row] = fields[i];
      ++row;
      stop = reader.consumed();
    }
    c.rows = row - c.first_row;
    c.stop = stop;
  }

  /// Whether the row at `row` (> 0) passes the checks against the row before.
  bool first_row_passes(std::size_t row) const {
    for (std::size_t i = 0; i < checks_.size(); ++i) {
      if (checks_[i] == nullptr) continue;
      const std::vector<double>& column = table_.columns[i];
      if (!checks_[i](column[row], &column[row - 1]).empty()) return false;
    }
    return true;
  }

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
    }
  }

  void row(std::string_view line, std::size_t line_no) {
    const std::size_t n = table_.names.size();
    const std::size_t row_index = table_.columns.front().size();
    if (read_fields(line, fields_)) {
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
  std::size_t line_no_ = 0;         // lines read so far
  std::size_t pending_empty_ = 0;   // line of an empty line not yet known to be at the end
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

CsvTable read_csv_table_file(const std::string& path, const CsvTableOptions& options,
                             std::size_t chunks) {
  std::ifstream in = open_input(path);
  if (chunks == 0) chunks = std::max(1U, std::thread::hardware_concurrency());
  return TableParser(path, options).parse_file(in, chunks);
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
