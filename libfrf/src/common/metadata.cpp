// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/metadata.hpp"

namespace frf {

std::optional<std::string> find_meta(const Metadata& metadata, std::string_view key) {
  for (const auto& [k, v] : metadata) {
    if (k == key) return v;
  }
  return std::nullopt;
}

void set_meta(Metadata& metadata, std::string key, std::string value) {
  for (auto& [k, v] : metadata) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  metadata.emplace_back(std::move(key), std::move(value));
}

}  // namespace frf
