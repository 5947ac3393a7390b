// SPDX-License-Identifier: GPL-3.0-or-later
// A number for a JSON file that may not be finite: the validation result's and the model file's
// predicted tracking errors are +∞ where draws ran unstable (docs/FORMATS.md §4, §6).
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

namespace frf {

/// `v`, or null when it is not finite.
inline nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}

}  // namespace frf
