// SPDX-License-Identifier: GPL-3.0-or-later
// The matching flags `match` and `identify` share, parsed into match::MatchOptions; the
// algorithm is match::match_frf (match/pipeline.hpp); here: summary and model file
// (docs/FORMATS.md §4, §5; docs/MATH.md §8).
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli.hpp"
#include "frf/frf.hpp"
#include "frf/model_file.hpp"
#include "match/model_choice.hpp"

namespace frfkit::cli {

/// The matching flags (all but the input and -o).
struct MatchFlags {
  std::string model = "auto";    ///< two_mass | three_mass | auto (by predicted tracking)
  std::string strategy;          ///< two_mass only; empty: lowest_pair
  std::string method = "ceres";  ///< closed_form | appendix_e | ceres | nlopt
  std::string band;              ///< LO:HI [Hz] for the features and the fit; empty: automatic
  std::string extras;            ///< "delay,friction", a subset; fits only
  double min_coherence = 0.5;    ///< lines below it are not used for the features
  bool keep_poor = false;        ///< write a poor_fit model, marked so, for inspection
  double target_error = 0.0;     ///< --target-error [rad]; 0: none
};

/// Registers --model … --min-coherence on `app`, filling `flags`.
void add_match_options(CLI::App& app, MatchFlags& flags);

/// Throws InputError naming the flag when a match flag is unknown or does not fit the others.
/// Call before any expensive work.
void validate(const MatchFlags& flags);

/// Where the FRF came from, for the model file's `source` and the summary.
struct MatchSource {
  std::string command;  ///< "match" or "identify"
  std::string file;     ///< the FRF or log file (hashed for source.sha256); empty: no hash
};

/// A match by `flags` in memory: what match::choose_model found, and the model file (source,
/// hash and generator filled in) when the chosen outcome is ok, or a poor_fit with --keep-poor.
struct MatchedModel {
  match::ModelChoice choice;
  std::optional<frf::ModelFile> file;
};

/// Matches `frf` as match_and_write does, writing nothing. Throws InputError for bad input.
MatchedModel match_model(const frf::Frf& frf, const MatchFlags& flags, const MatchSource& source);

/// Matches `frf` (motor acceleration over torque) by `flags` and writes the model file to
/// `out_file` when the outcome is ok. Anything else (no pair in band, not interlacing, no
/// positive solution, a fit that diverges or does not converge) writes nothing and returns
/// exit code 1 with the status and reason in the summary. Throws InputError for bad input.
Outcome match_and_write(const frf::Frf& frf, const MatchFlags& flags, const MatchSource& source,
                        const std::string& out_file);

}  // namespace frfkit::cli
