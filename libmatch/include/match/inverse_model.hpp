// SPDX-License-Identifier: GPL-3.0-or-later
// One inverse model (docs/FORMATS.md §4 `model`, `parameters`): a two- or three-mass model's
// parameters. The fit returns it, the model file writes and reads it, the feed-forward and the
// closed-loop validation run it.
#pragma once

#include <complex>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "match/params.hpp"

namespace match {

/// A two-mass (docs/MATH.md §2) or three-mass (§3) model's parameters.
using InverseModel = std::variant<TwoMassParams, ThreeMassParams>;

/// two_mass or three_mass, by the alternative `m` holds.
ModelType model_type(const InverseModel& m);

/// The parameters as (name, value) in docs/FORMATS.md §4's order: J_m, J_g, k_g, d_g, or J_m, J_g,
/// J_l, k_g, k_l, d_g, d_l.
std::vector<std::pair<std::string, double>> named_parameters(const InverseModel& m);

/// The model of type `type` with the values of named_parameters' order (4 or 7 of them; throws
/// std::invalid_argument otherwise).
InverseModel inverse_model(ModelType type, std::span<const double> values);

/// The model's chain (TwoMassParams::chain, ThreeMassParams::chain): as a plant,
/// frf::decoupled_state_space(chain(m)).
frf::Chain chain(const InverseModel& m);

/// As TwoMassParams::validate and ThreeMassParams::validate.
void validate(const InverseModel& m);

/// Motor acceleration over torque at s (docs/MATH.md §2, §3).
std::complex<double> motor_frf(const InverseModel& m, std::complex<double> s);

/// Reads a `frfkit.model/1` file as an inverse model. The file is checked by
/// frf::read_plant_model (format, model, every parameter, with FILE:LINE: KEY errors); a
/// plant-only model is refused, e.g. "p.json:3: model: multi_mass is a plant-only model, not
/// an inverse model (two_mass or three_mass)". The optional `matched`, `std`, `fit`, `source`
/// and `generator` are not read. Throws frf::InputError.
InverseModel read_inverse_model(const std::string& path);

/// The same from text; `name` stands for the file in error messages.
InverseModel parse_inverse_model(const std::string& text, const std::string& name);

}  // namespace match
