// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace frf {

/// The `# key: value` lines of a log or FRF file (docs/FORMATS.md §1–§2), in file order, keys
/// unique.
using Metadata = std::vector<std::pair<std::string, std::string>>;

/// The value of `key`, or nothing.
std::optional<std::string> find_meta(const Metadata& metadata, std::string_view key);

/// Replaces the value of `key` in place, or appends the pair.
void set_meta(Metadata& metadata, std::string key, std::string value);

}  // namespace frf
