// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace frf {

/// The `# key: value` lines of a log or FRF file (docs/FORMATS.md §1–§2), in file order, keys
/// unique. A vector of (key, value) pairs that also remembers where it was read, for messages.
class Metadata : public std::vector<std::pair<std::string, std::string>> {
 public:
  using Entries = std::vector<std::pair<std::string, std::string>>;
  using Entries::Entries;
  Metadata() = default;
  Metadata(Entries entries) : Entries(std::move(entries)) {}  // NOLINT(google-explicit-constructor)

  std::string file;                ///< the file read, empty when built in memory
  std::vector<std::size_t> lines;  ///< lines[i]: file line of entry i, 0 (or absent) if unknown

  /// The file line of `key`, 0 when it is not there or was not read from a file.
  std::size_t line(std::string_view key) const;
};

/// The value of `key`, or nothing.
std::optional<std::string> find_meta(const Metadata& metadata, std::string_view key);

/// Replaces the value of `key` in place (its line forgotten), or appends the pair.
void set_meta(Metadata& metadata, std::string key, std::string value);

/// `text` as a finite number (std::from_chars, a leading '+' allowed, nothing else around it),
/// or nothing: the one rule for a number in metadata or flag text.
std::optional<double> parse_number(std::string_view text);

/// The number `key` holds, or nothing when there is no `key`. The whole value must be a number
/// (parse_number), else throws InputError(metadata.file, line of key, key, "must be a number, got
/// 'VALUE'").
std::optional<double> meta_number(const Metadata& metadata, std::string_view key);

}  // namespace frf
