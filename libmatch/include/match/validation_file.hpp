// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <string>

#include "match/feedforward.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/trajectory.hpp"
#include "match/validate.hpp"

namespace match::ffw {

/// Reads a `frfkit.trajectory/1` file (docs/FORMATS.md §7): format, q0, q1, limits (exactly four
/// numbers: velocity, acceleration, jerk, snap maxima), extra_smoothing (a whole number),
/// settle_s. Every key is required; unknown keys are ignored. Throws frf::InputError naming
/// the file, the line of the key and the key, e.g. "t.json:3: limits: needs 4 numbers
/// (velocity, acceleration, jerk, snap), got 3", "t.json:3: limits[1]: must be positive and
/// finite, got 0", "t.json:2: q1: must differ from q0 (no move)", and for a syntax error
/// ("t.json:4: json: …"), a wrong format or a file that cannot be opened.
TrajectoryOptions read_trajectory_file(const std::string& path);

/// The same from text; `name` stands for the file in error messages.
TrajectoryOptions parse_trajectory(const std::string& text, const std::string& name);

/// `validate --inverse`: std::nullopt for "none", else read_inverse_model(path) (plant-only
/// models refused with "p.json:3: model: multi_mass is a plant-only model, …").
std::optional<InverseModel> read_validation_inverse(const std::string& path);

/// The thesis's servo gains for a plant of model type `plant_model` (docs/FORMATS.md §4 `model`):
/// Eq. 4.1 (0.75, 1.5, 0.25) for two_mass and three_mass, Eq. 4.2 (0.3, 0.3, 3) for multi_mass
/// and beam_fem (docs/MATH.md §11).
ServoGains thesis_gains(const std::string& plant_model);

/// "two_mass", "three_mass", or "none" for no inverse.
std::string inverse_name(const std::optional<InverseModel>& inverse);

/// What a validation result file records besides the run itself.
struct ValidationReport {
  std::string plant;          ///< the plant's model type (docs/FORMATS.md §4 `model`)
  std::string inverse;        ///< inverse_name()
  ValidationOptions options;  ///< what was run
  ValidationResult result;
  /// `validate --uncertainty N --seed S`: how the inverse models were drawn from the model
  /// file's covariance, and the spread of their max angle errors on the same plant.
  std::optional<DrawOptions> draw;
  TrackingSpread spread;
};

/// docs/FORMATS.md §6 as one JSON object's text: format frfkit.validation/1, plant, inverse,
/// feedforward, compensation, gains {k_p, k_v, T_i}, sample_rate_hz, duration_s, then
/// max_error and rms_error {angle_rad, speed_rad_s, acceleration_rad_s2} and status "ok", or
/// status "unstable" and its reason without error figures; with `draw`, `uncertainty` {draws,
/// seed, unstable_draws, max_error_angle_rad {p5, p50, p95} (null where +∞),
/// nominal_within_p5_p95}. Shortest round-trip digits.
std::string validation_result_json(const ValidationReport& report);

/// Writes validation_result_json atomically (frf::write_file_atomically; "-" for stdout).
/// Throws frf::InputError when it cannot write.
void write_validation_result(const std::string& path, const ValidationReport& report);

/// Writes the recorded series (ValidationOptions::record) as CSV atomically: a "# format:
/// frfkit.validation-series/1" line, "# status: ok|unstable", then columns t, pos_l_ref, pos_l,
/// vel_l_ref, vel_l, acc_l_ref, acc_l, pos_m_ref, pos_m, tau_ff, tau_m (SI: s, rad, rad/s,
/// rad/s², N·m), one row per servo sample (up to the stop when unstable; all finite).
void write_validation_series(const std::string& path, const ValidationResult& result);

}  // namespace match::ffw
