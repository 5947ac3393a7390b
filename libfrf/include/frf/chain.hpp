// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <vector>

#include "frf/signal.hpp"
#include "frf/state_space.hpp"

namespace frf {

/// A free chain of inertias J_0 (the motor, driven and measured) … J_n joined by
/// springs k_1…k_n and dampers d_1…d_n (docs/MATH.md §4). SI, motor side.
struct Chain {
  std::vector<double> inertias;     ///< J_0 … J_n [kg·m²], all positive
  std::vector<double> stiffnesses;  ///< k_1 … k_n [N·m/rad], all positive
  std::vector<double> dampings;     ///< d_1 … d_n [N·m·s/rad], non-negative

  double total_inertia() const;
  /// Throws frf::InputError("", 0, "chain", …) when sizes disagree or a value is out of range,
  /// naming the value: "inertia J_1 must be > 0, got -1".
  void check() const;
};

/// The lumped flexible link of docs/MATH.md §4 (thesis §2.2.3, Eq. 2.7–2.9 cleaned).
struct LumpedLink {
  double J_m = 0.0, J_g = 0.0, k_g = 0.0, d_g = 0.0;  ///< motor and gearbox
  double J_l = 0.0, k_l = 0.0, d_l = 0.0;             ///< the link as a whole
  int elements = 1;                                   ///< n_e ≥ 1
  double J_tip = 0.0;                                 ///< optional tip inertia on the last element
};

/// The parameters of a two-mass chain (docs/MATH.md §2), SI, motor side.
struct TwoMassChainParams {
  double J_m = 0.0, J_g = 0.0;  ///< motor and load inertia [kg·m²]
  double k_g = 0.0, d_g = 0.0;  ///< gearbox stiffness [N·m/rad] and damping [N·m·s/rad]
};

/// The parameters of a three-mass chain (docs/MATH.md §3), SI, motor side.
struct ThreeMassChainParams {
  double J_m = 0.0, J_g = 0.0, J_l = 0.0;  ///< motor, gearbox output and link inertia [kg·m²]
  double k_g = 0.0, k_l = 0.0;             ///< gearbox and link stiffness [N·m/rad]
  double d_g = 0.0, d_l = 0.0;             ///< gearbox and link damping [N·m·s/rad]
};

/// Two-mass chain (docs/MATH.md §2): J_m —(k_g, d_g)— J_g. Checked (Chain::check).
Chain two_mass_chain(const TwoMassChainParams& p);
/// Three-mass chain (docs/MATH.md §3): J_m —(k_g, d_g)— J_g —(k_l, d_l)— J_l. Checked.
Chain three_mass_chain(const ThreeMassChainParams& p);
/// Motor, gearbox, J_g, then n_e link elements with inertia J_l i²/Σj² and springs
/// n_e k_l, dampers n_e d_l (docs/MATH.md §4); J_tip adds to the last element. Throws
/// frf::InputError naming "elements" (< 1), "J_tip" (< 0) or, from Chain::check, "chain".
Chain lumped_link_chain(const LumpedLink& link);

/// The output rows of the chain state spaces: pos_m, vel_m, acc_m, pos_l (the last inertia).
inline constexpr std::array<Signal, 4> kChainOutputs = kAllSignals;

/// docs/MATH.md §4 literally: x = [φ; φ̇], A = [0 I; −M⁻¹K −M⁻¹D], B = [0; M⁻¹e_0],
/// rows pos_m, vel_m, acc_m (= row 0 of [−M⁻¹K −M⁻¹D], D = 1/J_0), pos_l.
StateSpace physical_state_space(const Chain& chain);

/// The same system in coordinates that separate the rigid-body mode exactly:
/// x = [r, δ_1…δ_n, ṙ, δ̇_1…δ̇_n] with r = Σ J_i φ_i / J_tot the centre-of-inertia angle and
/// δ_i = φ_{i−1} − φ_i the spring deflections. J_tot r̈ = u is decoupled from the elastic
/// part by construction (zeros are exact), which lets LtiPlant realise the chain modally
/// in O(n) per sample although A has a defective double eigenvalue at 0.
StateSpace decoupled_state_space(const Chain& chain);

}  // namespace frf
