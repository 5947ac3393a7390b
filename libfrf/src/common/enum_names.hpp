// SPDX-License-Identifier: GPL-3.0-or-later
// The names of an enumeration's values as docs/FORMATS.md spells them, in one table per
// enumeration: to_string and *_from_string of every public enum read the same table.
//
//     constexpr frfkit::EnumNames<Hold, 2> kHoldNames{{{{Hold::zoh, "zoh"}, {Hold::foh, "foh"}}}};
//     std::string_view to_string(Hold h) { return kHoldNames.name(h); }
//     std::optional<Hold> hold_from_string(std::string_view n) { return kHoldNames.value(n); }
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace frfkit {

template <class E, std::size_t N>
struct EnumNames {
  std::array<std::pair<E, std::string_view>, N> entries;

  /// The value's name; "?" for a value outside the table (a cast integer).
  constexpr std::string_view name(E value) const {
    for (const auto& [v, n] : entries) {
      if (v == value) return n;
    }
    return "?";
  }
  /// The value of that name (exact, case-sensitive), or nothing.
  constexpr std::optional<E> value(std::string_view name) const {
    for (const auto& [v, n] : entries) {
      if (n == name) return v;
    }
    return std::nullopt;
  }
};

}  // namespace frfkit
