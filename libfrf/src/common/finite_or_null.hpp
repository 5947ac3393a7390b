// SPDX-License-Identifier: GPL-3.0-or-later
// A number for a JSON file that may not be finite: the validation result's and the model file's
// predicted tracking errors are +∞ where draws ran unstable (docs/FORMATS.md §4, §6).
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

namespace frf {

/// `v`, or null when it is not finite (as `Json`, nlohmann's ordered_json or json).
template <class Json = nlohmann::ordered_json>
Json finite_or_null(double v) {
  return std::isfinite(v) ? Json(v) : Json();
}

}  // namespace frf
