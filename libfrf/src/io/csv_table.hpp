// SPDX-License-Identifier: GPL-3.0-or-later
// Internal: the strict CSV reader shared by the time log (docs/FORMATS.md §1) and the frequency
// response (docs/FORMATS.md §2). Not installed.
#pragma once

#include <cstddef>
#include <fstream>
#include <iosfwd>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"

namespace frf::detail {

/// `s` without leading and trailing blanks (' ', '\t').
std::string_view trim(std::string_view s);

/// Maps row indices to file lines; rows are contiguous except where comments interrupt them.
class RowLines {
 public:
  /// Records that row `row` (the next one, in order) is on file line `line`.
  void add(std::size_t row, std::size_t line);
  /// The file line of a row already added.
  std::size_t line(std::size_t row) const;

 private:
  std::vector<std::pair<std::size_t, std::size_t>> starts_;  // (first row, its line) of each run
};

/// Checks one value of a column as soon as it is read, so that the error names the first line
/// that breaks the rule. `previous` is the column's value on the row before, nullptr on the first
/// row. Returns the reason for an error ("time does not increase (1 after 2)"), or "" if fine.
using ValueCheck = std::string (*)(double value, const double* previous);

/// A rule for one column; ignored when the header has no such column.
struct ColumnCheck {
  std::string_view column;
  ValueCheck check = nullptr;
};

/// What a particular format adds to the generic CSV rules.
struct CsvTableOptions {
  /// The value a `# format:` line must have, e.g. "frfkit.log/1"; a file may have none.
  std::string_view format;
  /// Columns the header must have; else "header: missing column 'NAME'" at the header line,
  /// naming the first missing one in this order.
  std::vector<std::string_view> required;
  /// Per-column value rules (see ValueCheck).
  std::vector<ColumnCheck> checks;
};

/// A CSV file read: metadata, header and one number per column per row.
struct CsvTable {
  Metadata metadata;                         ///< "# key: value" lines in file order, keys unique
  std::vector<std::size_t> meta_lines;       ///< file line of each metadata entry (the last one)
  std::vector<std::string> names;            ///< column names in file order, unique, not empty
  std::vector<std::vector<double>> columns;  ///< columns[i] holds the values of names[i]
  std::size_t header_line = 0;               ///< file line of the header
  RowLines row_lines;                        ///< file line of each row

  /// Number of data rows (at least 1 once read).
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// Index of a column in names/columns, or npos.
  std::size_t find(std::string_view name) const;
  /// File line of a metadata key, 0 if the key is not there.
  std::size_t meta_line(std::string_view key) const;
  /// File line of a data row.
  std::size_t line(std::size_t row) const { return row_lines.line(row); }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Reads a table strictly, streaming, in one pass through a large buffer. From a seekable stream
/// the columns are reserved, after the first 4096 rows, for the rows the rest of the stream holds
/// at the bytes per row so far (with a huge-page hint on Linux): no regrowth, fewer page faults.
///
/// Lines count from 1 at the top of the file, comments and header included; a UTF-8 BOM and
/// CRLF line ends are accepted. Lines starting with '#' are comments; "# key: value" ones are
/// metadata (keys and values trimmed; a later duplicate key replaces the value). The first other
/// line is the header, every later one a row of numbers (std::from_chars, a leading '+' allowed).
/// Throws frf::InputError(file, line, field, reason) for: a read failure ("file", "cannot read:
/// <strerror>"); a `format` other than options.format; an empty or duplicate column name or a
/// missing required column ("header"); an empty line before the end of the file or a row with
/// the wrong number of fields ("row"); an empty field, text, a partly numeric field ("1.0abc"),
/// nan, inf or a value out of double range, or a value that fails its ColumnCheck (field = the
/// column name); no header or no data rows (line 0, "file").
CsvTable read_csv_table(std::istream& in, const std::string& file, const CsvTableOptions& options);

/// read_csv_table of the file at `path` (errors name `path`): the same table, or the same first
/// error, on every input. The data rows of a seekable file larger than 8 MiB are read by `chunks`
/// threads at once (0: one per hardware thread), each through a stream of its own, into columns
/// reserved from a count of the lines: after the header, chunk k + 1 starts after the first '\n'
/// at or after byte h + (size - h) / chunks * (k + 1), h the offset just after the header line.
/// A chunk reads well-formed rows only, with their checks (its first row is checked against the
/// row before when the chunks are joined), and stops at the first other line (a comment, an empty
/// or malformed line, a failed check); the rows are kept in file order up to there, and the
/// sequential reader reads the rest of the file from that line on. Throws as read_csv_table, and
/// as open_input when the file cannot be opened.
CsvTable read_csv_table_file(const std::string& path, const CsvTableOptions& options,
                             std::size_t chunks = 0);

/// Opens `path` for reading in binary mode; throws frf::InputError(path, 0, "file",
/// "cannot open: <strerror>") when it cannot.
std::ifstream open_input(const std::string& path);

}  // namespace frf::detail
