// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/hold.hpp"

namespace frf {

std::string_view to_string(Hold h) { return h == Hold::foh ? "foh" : "zoh"; }

std::optional<Hold> hold_from_string(std::string_view name) {
  if (name == "zoh") return Hold::zoh;
  if (name == "foh") return Hold::foh;
  return std::nullopt;
}

}  // namespace frf
