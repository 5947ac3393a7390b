// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

#include "frf/chain.hpp"

namespace frf {

/// A plant read from a model file (FORMATS.md §4): the chain it describes.
struct PlantModel {
  std::string model;  ///< "two_mass", "three_mass" or "multi_mass"
  Chain chain;        ///< motor first, SI, motor side
};

/// Reads a `frfkit.model/1` file as a plant. two_mass (J_m, J_g, k_g, d_g), three_mass
/// (J_m, J_g, J_l, k_g, k_l, d_g, d_l) and multi_mass (`inertias`, `stiffnesses`, `dampings`
/// arrays, motor first, or the lumped link J_m, J_g, k_g, d_g, J_l, k_l, d_l, elements,
/// optional J_tip of MATH.md §4) are chains. Keys it does not know are ignored.
///
/// Throws InputError naming the file, the line of the key and the key ("parameters.J_m")
/// for a syntax error, a missing or non-numeric parameter, a non-positive inertia or
/// stiffness, a negative damping, a wrong `format`, or an unknown model.
PlantModel read_plant_model(const std::string& path);

/// The same from text; `name` stands for the file in error messages.
PlantModel parse_plant_model(const std::string& text, const std::string& name);

}  // namespace frf
