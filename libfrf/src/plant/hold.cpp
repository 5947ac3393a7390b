// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/hold.hpp"

#include "common/enum_names.hpp"

namespace frf {

constexpr frfkit::EnumNames<Hold, 2> kHoldNames{{{{Hold::zoh, "zoh"}, {Hold::foh, "foh"}}}};

std::string_view to_string(Hold h) { return kHoldNames.name(h); }

std::optional<Hold> hold_from_string(std::string_view name) { return kHoldNames.value(name); }

}  // namespace frf
