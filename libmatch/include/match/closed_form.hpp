// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "frf/features.hpp"
#include "match/params.hpp"

namespace match {

/// The outcome of a match or fit (docs/FORMATS.md §4–§5: anything but ok writes no model file and
/// exits 1).
enum class MatchStatus {
  ok,
  no_pair_in_band,       ///< the features hold fewer pairs than the model or strategy needs
  non_collocated,        ///< the features are of a non-collocated FRF (collocated: false)
  not_interlacing,       ///< the pairs do not satisfy ω_z1 < ω_p1 < ω_z2 < ω_p2
  no_positive_solution,  ///< the closed form gives a non-positive inertia or stiffness
  diverged,              ///< Appendix E.1 diverges (J_g < J_m, docs/MATH.md §8)
  not_converged,         ///< an iteration or fit stopped before converging
  poor_fit,  ///< a result a controller must not be handed (docs/MATH.md §8.3): see the message
};

std::string_view to_string(MatchStatus s);
std::optional<MatchStatus> match_status_from_string(std::string_view name);

/// Which pair a two-mass model is matched to on a plant with several (thesis Table 4.3).
enum class Strategy {
  lowest_pair,    ///< (ω_z1, ω_p1): best
  terminal_pair,  ///< (ω_z1, ω_pN)
  highest_pair,   ///< (ω_zN, ω_pN): worst
};

std::string_view to_string(Strategy s);
std::optional<Strategy> strategy_from_string(std::string_view name);

/// A two-mass match: parameters (d_g from the pair's damping, or 0) and what it came from.
struct TwoMassMatch {
  MatchStatus status = MatchStatus::no_positive_solution;
  std::string message;  ///< one line: what was matched, or which condition fails
  TwoMassParams params;
  double dc_gain = 0.0;                 ///< 1/J_tot used [(rad/s²)/(N·m)]
  double omega_z = 0.0, omega_p = 0.0;  ///< the pair used [rad/s]
  int iterations = 0;                   ///< Appendix E.1 only
};

/// A three-mass match.
struct ThreeMassMatch {
  MatchStatus status = MatchStatus::no_positive_solution;
  std::string message;
  ThreeMassParams params;
  double dc_gain = 0.0;
  double omega_z1 = 0.0, omega_z2 = 0.0, omega_p1 = 0.0, omega_p2 = 0.0;  ///< [rad/s]
};

/// A two-mass model's pair as measured (docs/MATH.md §8).
struct TwoMassPair {
  double dc_gain = 0.0;  ///< 1/J_tot [(rad/s²)/(N·m)]
  double omega_z = 0.0;  ///< anti-resonance [rad/s]
  double omega_p = 0.0;  ///< resonance [rad/s]
  double zeta_z = 0.0;   ///< the anti-resonance's damping ratio; 0 gives d_g = 0
};

/// A three-mass model's two pairs as measured (docs/MATH.md §8).
struct ThreeMassPairs {
  double dc_gain = 0.0;                   ///< 1/J_tot [(rad/s²)/(N·m)]
  double omega_z1 = 0.0, omega_z2 = 0.0;  ///< anti-resonances [rad/s]
  double omega_p1 = 0.0, omega_p2 = 0.0;  ///< resonances [rad/s]
};

/// docs/MATH.md §8, two-mass: J_tot = 1/dc_gain, J_m = J_tot ω_z²/ω_p², J_g = J_tot − J_m,
/// k_g = J_g ω_z², and d_g = 2 ζ_z √(J_g k_g) (docs/MATH.md §2; 0 by default). Status
/// not_interlacing unless 0 < ω_z < ω_p, no_positive_solution for a non-positive or
/// non-finite dc_gain. Exact for the undamped frequencies; O(1) and allocation-free apart
/// from the message.
TwoMassMatch closed_form_two_mass(const TwoMassPair& pair);

/// docs/MATH.md §8, three-mass, with a₁ = ω_z1² + ω_z2², a₀ = ω_z1² ω_z2², b₁, b₀ likewise:
/// J_m = J_tot a₀/b₀, k_g = J_m (b₁ − a₁), J_g = k_g / (a₁ − a₀ (J_tot − J_m)/k_g),
/// J_l = J_tot − J_m − J_g, k_l = a₀ J_g J_l / k_g; d_g = d_l = 0. The solution is unique;
/// status not_interlacing unless 0 < ω_z1 < ω_p1 < ω_z2 < ω_p2, no_positive_solution (naming
/// the parameter) when J_g, J_l or k_l is not positive. This is also Appendix E.2 (the
/// thesis's "symbolic solver" solution of the same four equations).
ThreeMassMatch closed_form_three_mass(const ThreeMassPairs& pairs);

/// Options of the thesis's Appendix E.1 iteration.
struct AppendixE1Options {
  double start_J_m = 0.0;  ///< first J_m [kg·m²]; 0 means J_tot/2
  int max_iterations = 200;
  double tolerance = 1e-12;  ///< stop when |ΔJ_m| ≤ tolerance · J_m
};

/// The thesis's Appendix E.1 (docs/MATH.md §8): J_g = J_tot − J_m, k_g = J_g ω_z²,
/// J_m ← k_g/(ω_p² − k_g/J_g), repeated. That is J_m ← r (J_tot − J_m) with
/// r = ω_z²/(ω_p² − ω_z²): it converges when ω_p² > 2ω_z² (J_g > J_m) and diverges
/// otherwise. Status diverged (with r in the message) when r ≥ 1 or an iterate leaves
/// (0, J_tot); not_converged after max_iterations; otherwise the closed form's parameters
/// (d_g = 0) and the iteration count.
TwoMassMatch appendix_e1(const TwoMassPair& pair, const AppendixE1Options& options = {});

/// The two-mass match of features by a strategy: the pair it names (natural frequencies),
/// the features' DC gain, and d_g from the anti-resonance's ζ. Status non_collocated when the
/// features are not collocated and hold unequal numbers of anti-resonances and resonances
/// (docs/MATH.md §7.2), no_pair_in_band when they hold no pair (or are not ok).
TwoMassMatch match_two_mass(const frf::Features& features, Strategy strategy);

/// The three-mass match of features: their two lowest pairs and DC gain. Status non_collocated
/// as match_two_mass, no_pair_in_band with fewer than two pairs.
ThreeMassMatch match_three_mass(const frf::Features& features);

}  // namespace match
