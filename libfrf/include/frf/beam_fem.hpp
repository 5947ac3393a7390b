// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <Eigen/Core>

#include "frf/state_space.hpp"

namespace frf {

/// The bending damping of the beam, acting on the deflection coordinates only, so that the
/// rigid rotation stays undamped (docs/MATH.md §5).
struct BeamDamping {
  enum class Type {
    modal,     ///< the ratio `zeta` on every mode of the beam with the hub locked
    rayleigh,  ///< D_ww = α M_ww + β K_ww
  };
  Type type = Type::modal;
  double zeta = 0.0;   ///< modal: damping ratio [-], ≥ 0
  double alpha = 0.0;  ///< rayleigh: mass-proportional coefficient [1/s], ≥ 0
  double beta = 0.0;   ///< rayleigh: stiffness-proportional coefficient [s], ≥ 0
};

/// A finite-element flexible link (docs/MATH.md §5, docs/FORMATS.md §4 `beam_fem`): the motor J_m,
/// the gearbox spring and damper (motor side), then on the link side of a gear ratio N the
/// hub J_hub and an Euler–Bernoulli beam clamped to it, n Hermite cubic elements with a
/// consistent mass matrix, a point mass with rotary inertia at the tip, rotating in a
/// horizontal plane.
///
/// Motor-side coordinates: q = [φ_m, Nθ, N w_1, N w′_1, …, N w_n, N w′_n] with θ the hub
/// angle and (w_i, w′_i) the deflection and slope of node i (at x = iL/n, node 0 clamped),
/// so link-side inertias, stiffnesses and dampings appear divided by N² and a link-side
/// angle times N. The tip "fake" angle pos_l = N (θ + w(L)/L) is the link angle on the motor side,
/// like the last inertia of a chain.
struct BeamFem {
  double J_m = 0.0;              ///< motor inertia [kg·m²], > 0
  double k_g = 0.0;              ///< gearbox stiffness, motor side [N·m/rad], > 0
  double d_g = 0.0;              ///< gearbox damping, motor side [N·m·s/rad], ≥ 0
  double gear_ratio = 1.0;       ///< N ≥ 1 (motor angle / link angle)
  double J_hub = 0.0;            ///< hub inertia, link side [kg·m²], > 0
  double length_m = 0.0;         ///< beam length L [m], > 0
  double EI = 0.0;               ///< bending stiffness [N·m²], > 0
  double mass_per_length = 0.0;  ///< ρA [kg/m], > 0
  int elements = 1;              ///< n ≥ 1
  double tip_mass = 0.0;         ///< point mass at x = L [kg], ≥ 0
  double tip_inertia = 0.0;      ///< its rotary inertia [kg·m²], ≥ 0
  BeamDamping damping;
  int modes = 0;  ///< flexible modes kept, 1 … flexible_modes(); 0 keeps them all

  /// Coordinates of the finite-element model: 2 + 2n.
  int coordinates() const { return 2 + 2 * elements; }
  /// Modes besides the rigid rotation: 2n + 1.
  int flexible_modes() const { return coordinates() - 1; }
  /// J_m + (J_hub + ρA L³/3 + m_tip L² + I_tip) / N², the rigid-body inertia [kg·m²].
  double total_inertia() const;
  /// Throws std::invalid_argument naming the field when a value is out of range.
  void check() const;
};

/// The second-order model M q̈ + D q̇ + K q = e_0 τ_m in the motor-side coordinates of
/// BeamFem (docs/MATH.md §5 with the gearbox of §2), each (2 + 2n)². K and D annihilate the
/// rigid rotation r = [1, 1, 0, …]; rᵀ M q̇ = J_m φ̇_m + (first row of the link's M) N q̇_link
/// / N² is the angular momentum about the motor axis.
struct BeamFemMatrices {
  Eigen::MatrixXd M;
  Eigen::MatrixXd K;
  Eigen::MatrixXd D;
};

/// Assembles M, K, D, O(n) plus O(n³) for modal damping (the hub-locked beam's modes).
/// Throws std::invalid_argument (BeamFem::check).
BeamFemMatrices beam_fem_matrices(const BeamFem& beam);

/// Output rows of BeamFemModel::system: kChainOutputs, then the hub angle θ [rad] and the
/// tip deflection w(L) [m], both link side.
inline constexpr Eigen::Index kBeamHubRow = 4;
inline constexpr Eigen::Index kBeamTipDeflectionRow = 5;

/// A modal realisation of the beam_fem plant.
struct BeamFemModel {
  /// States [η_0, η_1…η_m, η̇_0, η̇_1…η̇_m]: η_0 the rigid rotation (J_tot-normalised,
  /// decoupled, so LtiPlant realises the rest modally) and η_i the first m flexible modes
  /// of the undamped system (mass-normalised, coupled only through the projected damping
  /// Φᵀ D Φ). Rows pos_m, vel_m, acc_m, pos_l, hub angle, tip deflection. With m below
  /// flexible_modes() the truncated modes' static response is a feedthrough on the
  /// displacement rows (pos_m, pos_l, hub, tip deflection).
  StateSpace system;
  /// q = modes · [η_0; η_1…η_m]: the rigid mode r/√J_tot, then the kept modes.
  Eigen::MatrixXd modes;
  /// Undamped natural frequencies of the kept flexible modes [rad/s], ascending.
  Eigen::VectorXd omega_rad_s;
};

/// The realisation above, O(n³) (one symmetric-definite eigenproblem of size 2 + 2n).
/// Throws std::invalid_argument (BeamFem::check).
BeamFemModel beam_fem_model(const BeamFem& beam);

/// The plant's continuous state space with rows kChainOutputs (pos_m, vel_m, acc_m, pos_l):
/// the first four rows of beam_fem_model(beam).system, for LtiPlant and frequency_response.
StateSpace beam_fem_state_space(const BeamFem& beam);

}  // namespace frf
