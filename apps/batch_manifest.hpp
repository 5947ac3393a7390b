// SPDX-License-Identifier: GPL-3.0-or-later
// The batch manifest (docs/FORMATS.md §8): one row per item, RFC 4180 fields.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace frfkit::cli {

/// One manifest row, its fields as written (paths relative to the manifest's folder).
struct ManifestItem {
  std::size_t row = 0;   ///< 0-based index among the data rows
  std::size_t line = 0;  ///< 1-based line in the manifest file
  std::string log, model, method, strategy, true_plant, options;
};

/// A manifest read: its items, where it lies, and its hash (which results parts must share).
struct Manifest {
  std::string path;
  std::string folder;  ///< what relative paths are relative to
  std::string sha256;
  std::vector<ManifestItem> items;

  /// `relative` resolved against `folder` (an absolute path unchanged).
  std::string resolve(const std::string& relative) const;
};

/// Reads a manifest. The header must name log, model, method, strategy and true_plant (any
/// order; options is optional); every row has the header's field count, and log, model and
/// method are not empty. Blank lines are skipped. Throws frf::InputError(path, line, field).
Manifest read_manifest(const std::string& path);

/// The fields of one RFC 4180 record on one line: comma separated, a field in double quotes may
/// hold commas and doubled quotes. Throws frf::InputError(file, line, "csv") on an unclosed quote
/// or text after a closing one.
std::vector<std::string> split_csv_record(std::string_view text, const std::string& file,
                                          std::size_t line);

/// `field` as RFC 4180 writes it: in double quotes (inner quotes doubled) when it holds a comma,
/// a quote or a line break, else as it is.
std::string csv_field(std::string_view field);

}  // namespace frfkit::cli
