// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

#include "frf/chain.hpp"
#include "frf/state_space.hpp"

namespace frf {

/// A plant read from a model file (docs/FORMATS.md §4) and its continuous state space.
struct PlantModel {
  std::string model;  ///< "two_mass", "three_mass", "multi_mass" or "beam_fem"
  Chain chain;        ///< the chain models, motor first, SI, motor side; empty for beam_fem
  /// Rows kChainOutputs (pos_m, vel_m, acc_m, pos_l), motor side, the rigid-body mode apart
  /// from the rest (decoupled_state_space for a chain, beam_fem_state_space for beam_fem),
  /// ready for LtiPlant and frequency_response.
  StateSpace system;
  double total_inertia = 0.0;  ///< J_tot [kg·m²], the low-frequency 1/|G| of τ_m → acc_m
};

/// Reads a `frfkit.model/1` file as a plant. two_mass (J_m, J_g, k_g, d_g), three_mass
/// (J_m, J_g, J_l, k_g, k_l, d_g, d_l) and multi_mass (`inertias`, `stiffnesses`, `dampings`
/// arrays, motor first, or the lumped link J_m, J_g, k_g, d_g, J_l, k_l, d_l, elements,
/// optional J_tip of docs/MATH.md §4) are chains; beam_fem is the finite-element link of
/// docs/MATH.md §5 (J_m, k_g, d_g, optional gear_ratio, J_hub, length_m, EI, mass_per_length,
/// elements, tip_mass, tip_inertia, damping {type modal, zeta | type rayleigh, alpha, beta},
/// optional modes; beam_fem.hpp). Keys it does not know are ignored.
///
/// Throws InputError naming the file, the line of the key and the key ("parameters.J_m",
/// "parameters.damping.zeta") for a syntax error, a missing or non-numeric parameter, a
/// non-positive inertia, stiffness, length or mass, a negative damping, a count out of
/// range (elements, modes above the model's flexible modes), a wrong `format`, or an
/// unknown model.
PlantModel read_plant_model(const std::string& path);

/// The same from text; `name` stands for the file in error messages.
PlantModel parse_plant_model(const std::string& text, const std::string& name);

}  // namespace frf
