// SPDX-License-Identifier: GPL-3.0-or-later
// The model file, `frfkit.model/1` (docs/FORMATS.md §4), read and written in one place: a plant
// is read from it (simulate, response, validate), an inverse model is written to it (match,
// identify) and read back through the same reader, with the same rules for every parameter.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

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

/// One inverse model's predicted max link angle error on the default move (docs/FORMATS.md §4
/// `tracking` and `selection`; docs/MATH.md §14) [rad].
struct PredictedTracking {
  std::string model, method;              ///< "two_mass" … and the `--method` that made it
  std::string status = "ok";              ///< or the match status that kept it out
  bool predicted = false;                 ///< the figures below were computed (a reference)
  double nominal = 0.0;                   ///< on the reference plant itself
  double p5 = 0.0, p50 = 0.0, p95 = 0.0;  ///< over the plants drawn (+∞: unstable runs)
  bool chosen = false;
};

/// Everything `match` and `identify` write (docs/FORMATS.md §4); match::model_file fills it from
/// a match.
struct ModelFile {
  std::string model;  ///< "two_mass" or "three_mass"
  /// `parameters` in docs/FORMATS.md §4's order (match::named_parameters).
  std::vector<std::pair<std::string, double>> parameters;
  /// `matched`: what the closed form was given. `strategy` is a two-mass Strategy's name, or
  /// "lowest_pairs" for a three-mass model (its two lowest pairs).
  std::string strategy;
  std::vector<double> anti_resonances_rad_s, resonances_rad_s;  ///< the pairs used [rad/s]
  double dc_gain = 0.0;                                         ///< [(rad/s²)/(N·m)]
  /// `std`: standard deviations in docs/FORMATS.md §4's names; empty writes no `std` object.
  std::vector<std::pair<std::string, double>> std;
  /// `covariance`: the parameters' covariance, row-major in std's order (docs/MATH.md §8.4);
  /// written as {"parameters": [names], "matrix": [[…], …]} when it has std's size squared.
  std::vector<double> covariance;
  /// `fit`: `method` is the `--method` used, `start` what it started from.
  std::string method, start;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  std::string band_reason;  ///< why this band (Features::band_reason)
  double rms_log_error = 0.0, rms_db = 0.0, rms_deg = 0.0;
  int iterations = 0;
  /// `fit.status`: "ok", or "poor_fit" for a model written with --keep-poor for inspection.
  std::string status = "ok";
  /// Extras fitted with `--extras` (written in `fit` only when fitted): dead time [s] and
  /// motor friction to ground d_m [N·m·s/rad].
  bool has_delay = false, has_friction = false;
  double delay_s = 0.0, friction = 0.0;
  /// `source`: the log or FRF the model came from, and its SHA-256 (64 hex digits).
  std::string source_file, source_sha256;
  /// `source.frf_unit`: the unit of the FRF the parameters came from, (rad/s²)/(N·m) unless the
  /// input was not torque (then the inertias are per that input's unit); empty writes none.
  std::string frf_unit;
  /// `generator`, e.g. "frfkit 0.1.0".
  std::string generator;
  /// `tracking`: this model's prediction (written when `tracking.model` is set), the model and
  /// method of the reference the plants were drawn around, how many, from which seed, and the
  /// servo gains; with --target-error the target [rad] and the record-length factor (NaN: more
  /// data will not reach it).
  PredictedTracking tracking;
  std::string reference_model, reference_method;
  std::size_t draws = 0;
  std::uint64_t seed = 0;
  double k_p = 0.0, k_v = 0.0, T_i = 0.0;
  double target_error_rad = 0.0;  ///< 0: none asked
  double record_factor = 0.0;
  /// `selection` (--model auto): every candidate, the chosen one marked; empty writes none.
  std::vector<PredictedTracking> selection;
};

/// Writes `m` as docs/FORMATS.md §4 atomically (write_file_atomically; "-" for stdout): format,
/// model, parameters, matched, std (when given), fit (status "ok", or "poor_fit" with --keep-poor),
/// source, generator. Numbers are written with the shortest text that reads back to the same
/// double. The model and parameters are checked first by the reader's own rules
/// (parse_plant_model), so a file written is a file read. Throws InputError naming the
/// parameter ("m.json: parameters.k_g: must be positive, got -1"; nothing is written) and when
/// the file cannot be written.
void write_model_file(const std::string& path, const ModelFile& m);

/// The JSON text write_model_file writes (without its final newline), checked as it checks;
/// `path` names the model in its errors.
std::string model_file_text(const std::string& path, const ModelFile& m);

}  // namespace frf
