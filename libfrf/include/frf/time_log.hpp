// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"

namespace frf {

/// A time log (docs/FORMATS.md §1): metadata, then named columns of equal length, one value per
/// sample. Units are SI, motor side (`t` [s], `tau_m` [N·m], `acc_m` [rad/s²], …); columns with
/// other names are kept as they are.
///
/// ```cpp
/// const frf::TimeLog log = frf::read_log("log.csv");
/// const std::vector<double>& tau = log.column("tau_m");
/// ```
struct TimeLog {
  /// "# key: value" lines in file order (`format` first once written), keys unique.
  Metadata metadata;
  /// Column names in file order, unique.
  std::vector<std::string> names;
  /// columns[i] holds the samples of names[i]; all have rows() entries.
  std::vector<std::vector<double>> columns;

  /// Number of samples (0 without columns).
  std::size_t rows() const;
  /// Whether a column of that name exists.
  bool has(std::string_view name) const;
  /// The samples of a column; throws std::out_of_range naming the column if there is none.
  const std::vector<double>& column(std::string_view name) const;
  /// Appends a column, or replaces the values of the one with the same name in place. Throws
  /// std::invalid_argument when `values` does not have rows() entries (unless it is the only
  /// column). Returns the stored column.
  std::vector<double>& add_column(std::string name, std::vector<double> values);
  /// The value of a metadata key, or nothing.
  std::optional<std::string> meta(std::string_view key) const;
  /// Replaces the value of `key` in place, or appends the pair.
  void set_meta(std::string key, std::string value);
};

/// Which column read_log takes for the time, how strictly it checks it, and whether the caller
/// knows the sample rate (docs/FORMATS.md §1).
struct ReadLogOptions {
  /// true: `t` must be evenly sampled, every step within 1e-6 (relative) of the mean step
  /// (docs/FORMATS.md §1). false: `t` need only increase strictly (for a later resampling).
  bool require_even_time = true;
  /// (`--time`) The column that holds the sample times [s]; empty: `t`, if the log has one. A
  /// column named here must be in the log, is checked as `t` is, and is returned as `t` (the log
  /// must not have another column `t`).
  std::string time_column = {};
  /// (`--fs`) The caller knows the sample rate: a log with neither a time column nor
  /// `sample_rate_hz` metadata is read too (whether the rates agree is the caller's to check).
  bool sample_rate_known = false;
};

/// Reads a time log (docs/FORMATS.md §1), streaming, in one pass through a large buffer.
///
/// Throws frf::InputError(file, line, field, reason) on anything that breaks §1: a missing
/// file ("file", "cannot open: <strerror>"); no header or no data rows; an empty or duplicate
/// column name ("header"); a `format` other than "frfkit.log/1"; an empty line before the end
/// of the file; a row with the wrong number of fields ("row"); an empty field, text, a partly
/// numeric field ("1.0abc"), nan, inf or a value out of double range (field = column name); a
/// time column that does not increase strictly, or (with require_even_time) is unevenly sampled
/// (line 0, the reason names the worst line); a ReadLogOptions::time_column that is not in the
/// header, or beside a column `t` ("header"); no time column, no positive `sample_rate_hz`
/// metadata and no ReadLogOptions::sample_rate_known. Lines count from 1 at the top of the file,
/// comments and header included. Later duplicates of a metadata key replace the earlier value.
TimeLog read_log(const std::string& path, const ReadLogOptions& options = {});
/// As above, from a stream; `name_for_errors` is the file named in errors.
TimeLog read_log(std::istream& in, const std::string& name_for_errors,
                 const ReadLogOptions& options = {});

/// How write_log lays a log out: frfkit's own file by default, or the file a drive's logger
/// writes (docs/FORMATS.md §1, "Logger-style files"; the `simulate` flags of §5 named below).
/// Every option names the log's own (frfkit, SI) columns.
struct WriteLogOptions {
  /// false (--no-metadata): no "# key: value" lines, the header is the first line.
  bool metadata = true;
  /// (--columns) The columns to write, in this order; empty: all, in the log's order.
  std::vector<std::string> columns;
  /// (--rename) {column, name written in the header instead}.
  std::vector<std::pair<std::string, std::string>> rename;
  /// (--scale) {column, factor}: the column is written in other units, logged value = SI value /
  /// factor, the factor in SI units per logged unit (the number `estimate --input-scale` and
  /// `--output-scale` take back). A logged value whose nearest integer n gives back the SI value
  /// exactly (n · factor == value) is written as n (−0 as 0), so an encoder angle comes out in
  /// whole counts.
  std::vector<std::pair<std::string, double>> scale;
  /// (--digits) Significant digits of every column but `t` (which keeps its exact steps), 1–17;
  /// 0: shortest round trip, so read_log gives back the same bits.
  int digits = 0;

  /// Throws InputError naming the flag when the options do not fit `log`: a column that is not
  /// in the log or is given twice (--columns, --rename, --scale), an option for a column that is
  /// not written, a written name that would not read back or repeats another (--rename), a
  /// factor that is not a finite non-zero number (--scale), digits outside 0–17 (--digits).
  void validate(const TimeLog& log) const;
};

/// Writes a log (docs/FORMATS.md §1) atomically through write_file_atomically; "-" is stdout.
/// Throws as write_file_atomically and as the stream overload.
void write_log(const std::string& path, const TimeLog& log, const WriteLogOptions& options = {});
/// Writes "# format: frfkit.log/1", the other metadata, the header and the rows, by default every
/// number in shortest round-trip form (frf::format_double), so read_log gives back the same bits;
/// `options` change the layout as WriteLogOptions says.
/// Throws InputError as WriteLogOptions::validate, and std::invalid_argument, both before writing
/// anything, for a log that could not be read back: no columns, columns of unequal length, a
/// non-finite value, a column name that is empty, repeated, has surrounding blanks or contains
/// ',', '\n' or '\r', or a metadata key or value that would not read back as itself.
void write_log(std::ostream& out, const TimeLog& log, const WriteLogOptions& options = {});

}  // namespace frf
