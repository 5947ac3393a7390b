// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/metadata.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include "frf/error.hpp"

namespace frf {
namespace {

/// The index of `key`, or the size when it is not there.
std::size_t index_of(const Metadata& metadata, std::string_view key) {
  std::size_t i = 0;
  while (i < metadata.size() && metadata[i].first != key) ++i;
  return i;
}

}  // namespace

std::optional<double> parse_number(std::string_view text) {
  if (text.starts_with('+')) text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::size_t Metadata::line(std::string_view key) const {
  const std::size_t i = index_of(*this, key);
  return i < lines.size() ? lines[i] : 0;
}

std::optional<std::string> find_meta(const Metadata& metadata, std::string_view key) {
  const std::size_t i = index_of(metadata, key);
  if (i == metadata.size()) return std::nullopt;
  return metadata[i].second;
}

void set_meta(Metadata& metadata, std::string key, std::string value) {
  const std::size_t i = index_of(metadata, key);
  if (i == metadata.size()) {
    metadata.emplace_back(std::move(key), std::move(value));
    return;
  }
  metadata[i].second = std::move(value);
  if (i < metadata.lines.size()) metadata.lines[i] = 0;
}

std::optional<double> meta_number(const Metadata& metadata, std::string_view key) {
  const std::size_t i = index_of(metadata, key);
  if (i == metadata.size()) return std::nullopt;
  const std::string& value = metadata[i].second;
  if (const auto v = parse_number(value)) return v;
  throw InputError(metadata.file, metadata.line(key), std::string(key),
                   "must be a number, got '" + value + "'");
}

}  // namespace frf
