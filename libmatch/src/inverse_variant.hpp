// SPDX-License-Identifier: GPL-3.0-or-later
// The inverse model of a model file as the feed-forward's variant. model_file.hpp's struct and
// feedforward.hpp's alias share the name match::InverseModel, so no translation unit can see
// both; this header names the variant's type without either.
#pragma once

#include <string>
#include <variant>

#include "match/params.hpp"

namespace match::detail {

/// read_inverse_model(path) as the variant (the same type as feedforward.hpp's InverseModel).
/// Throws frf::InputError as read_inverse_model.
std::variant<TwoMassParams, ThreeMassParams> read_inverse_variant(const std::string& path);

}  // namespace match::detail
