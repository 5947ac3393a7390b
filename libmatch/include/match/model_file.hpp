// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "match/inverse_model.hpp"

namespace match {

/// Reads a `frfkit.model/1` file as an inverse model. The file is checked by
/// frf::read_plant_model (format, model, every parameter, with FILE:LINE: KEY errors); a
/// plant-only model is refused, e.g. "p.json:3: model: multi_mass is a plant-only model, not
/// an inverse model (two_mass or three_mass)". The optional `matched`, `std`, `fit`, `source`
/// and `generator` are not read. Throws frf::InputError.
InverseModel read_inverse_model(const std::string& path);

/// The same from text; `name` stands for the file in error messages.
InverseModel parse_inverse_model(const std::string& text, const std::string& name);

/// Everything `match` and `identify` write (docs/FORMATS.md §4).
struct ModelFile {
  InverseModel model;
  /// `matched`: what the closed form was given. `strategy` is a two-mass Strategy's name, or
  /// "lowest_pairs" for a three-mass model (its two lowest pairs).
  std::string strategy;
  std::vector<double> anti_resonances_rad_s, resonances_rad_s;  ///< the pairs used [rad/s]
  double dc_gain = 0.0;                                         ///< [(rad/s²)/(N·m)]
  /// `std`: standard deviations in docs/FORMATS.md §4's names; empty writes no `std` object.
  std::vector<std::pair<std::string, double>> std;
  /// `fit`: `method` is the `--method` used, `start` what it started from.
  std::string method, start;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  double rms_log_error = 0.0, rms_db = 0.0, rms_deg = 0.0;
  int iterations = 0;
  /// Extras fitted with `--extras` (written in `fit` only when fitted): dead time [s] and
  /// motor friction to ground d_m [N·m·s/rad].
  bool has_delay = false, has_friction = false;
  double delay_s = 0.0, friction = 0.0;
  /// `source`: the log or FRF the model came from, and its SHA-256 (64 hex digits).
  std::string source_file, source_sha256;
  /// `generator`, e.g. "frfkit 0.1.0".
  std::string generator;
};

/// Writes `m` as docs/FORMATS.md §4 atomically (frf::write_file_atomically; "-" for stdout):
/// format, model, parameters, matched, std (when given), fit (status "ok": only results are
/// written), source, generator. Numbers are written with the shortest text that reads back to the
/// same double. Throws frf::InputError naming the parameter when the parameters do not validate
/// (nothing is written) and when the file cannot be written.
void write_model_file(const std::string& path, const ModelFile& m);

}  // namespace match
