// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <string_view>

#include "frf/chain.hpp"

namespace match {

/// The inverse-model types of docs/FORMATS.md §4 (`model`).
enum class ModelType { two_mass, three_mass };

/// "two_mass" or "three_mass".
std::string_view to_string(ModelType m);
/// The type named `name`, or nothing (plant-only models such as multi_mass are not inverse
/// models).
std::optional<ModelType> model_type_from_string(std::string_view name);

/// Two-mass model (docs/MATH.md §2): motor J_m —(k_g, d_g)— load J_g. SI, motor side.
struct TwoMassParams {
  double J_m = 0.0;  ///< motor inertia [kg·m²]
  double J_g = 0.0;  ///< load (gearbox output) inertia [kg·m²]
  double k_g = 0.0;  ///< gearbox stiffness [N·m/rad]
  double d_g = 0.0;  ///< gearbox damping [N·m·s/rad]

  double total_inertia() const { return J_m + J_g; }
  /// Motor acceleration over torque, (J_g s² + d_g s + k_g) / (J_m J_g s² + J_tot d_g s +
  /// J_tot k_g) (docs/MATH.md §2).
  std::complex<double> motor_frf(std::complex<double> s) const;
  /// Load acceleration over torque, (d_g s + k_g) / (same denominator).
  std::complex<double> link_frf(std::complex<double> s) const;
  frf::Chain chain() const;
  /// Throws frf::InputError("", 0, NAME, REASON) for the first parameter that is not finite,
  /// an inertia or stiffness that is not positive, or a negative damping, e.g.
  /// "J_m: must be positive, got -0.001".
  void validate() const;
};

/// Three-mass model (docs/MATH.md §3): J_m —(k_g, d_g)— J_g —(k_l, d_l)— J_l. SI, motor side.
struct ThreeMassParams {
  double J_m = 0.0, J_g = 0.0, J_l = 0.0;  ///< inertias [kg·m²]
  double k_g = 0.0, k_l = 0.0;             ///< stiffnesses [N·m/rad]
  double d_g = 0.0, d_l = 0.0;             ///< dampings [N·m·s/rad]

  double total_inertia() const { return J_m + J_g + J_l; }
  /// Motor acceleration over torque N(s)/D(s) with docs/MATH.md §3's coefficients.
  std::complex<double> motor_frf(std::complex<double> s) const;
  /// Link acceleration over torque (d_g s + k_g)(d_l s + k_l)/D(s).
  std::complex<double> link_frf(std::complex<double> s) const;
  frf::Chain chain() const;
  /// As TwoMassParams::validate.
  void validate() const;
};

}  // namespace match
