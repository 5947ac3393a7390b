// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <string_view>

namespace frf {

/// How the torque behaves between samples (docs/MATH.md §6; the log's `hold` metadata).
enum class Hold {
  zoh,  ///< held constant over [t_k, t_k+1), as a drive's current loop does
  foh,  ///< linear from tau_k to tau_k+1 (the triangle hold)
};

std::string_view to_string(Hold h);
std::optional<Hold> hold_from_string(std::string_view name);

}  // namespace frf
