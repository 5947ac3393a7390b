// SPDX-License-Identifier: GPL-3.0-or-later
// The matching `match` and `identify` run, as one library call (docs/MATH.md §8): features → closed
// form (or Appendix E) → full-FRF fit (Ceres or NLopt). No file I/O, no globals: thread safe.
//
// Strategy-aware two-mass fit: with a two_mass model and ≥ 2 pairs in the features, a
// full-FRF two-mass fit would wander away from the strategy's pair (it tries to explain every
// pair with one). The fit then holds the closed form's frequencies and inertias and fits only
// the damping (FitOptions::fit_all = false) on a band around the chosen pair: lowest_pair from
// the band's start to √(ω_p1 ω_z2), highest_pair from √(ω_p,N−1 ω_zN) to the band's end,
// terminal_pair the whole band. The outcome's message says so.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "frf/model_file.hpp"
#include "match/closed_form.hpp"
#include "match/fit.hpp"
#include "match/inverse_model.hpp"
#include "match/params.hpp"

namespace match {

/// What match_frf does (`--model`, `--strategy`, `--method`, `--band`, `--extras`,
/// `--min-coherence`).
struct MatchOptions {
  /// The closed form, the thesis's Appendix E, or a full-FRF fit started from the closed form.
  enum class Method { closed_form, appendix_e, ceres, nlopt };

  ModelType model = ModelType::two_mass;
  Strategy strategy = Strategy::lowest_pair;  ///< two_mass only
  Method method = Method::ceres;
  /// Band [Hz] of the features and the fit; 0, 0 takes the whole FRF.
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  bool delay = false, friction = false;  ///< fits only
  double min_coherence = 0.5;            ///< lines below it are not used for the features
  int max_pairs = 6;  ///< the most pairs the features try (frf::FeatureOptions::max_pairs)

  bool is_fit() const { return method == Method::ceres || method == Method::nlopt; }
  /// Throws frf::InputError("", 0, FLAG, REASON): extras without a fit ("--extras"), a
  /// min_coherence outside 0…1 ("--min-coherence"), an inverted or negative band ("--band").
  void validate() const;
};

/// "closed_form", "appendix_e", "ceres" or "nlopt".
std::string_view to_string(MatchOptions::Method m);
std::optional<MatchOptions::Method> match_method_from_string(std::string_view name);

/// What match_frf found.
struct MatchOutcome {
  MatchStatus status = MatchStatus::no_pair_in_band;
  /// One line: what was matched (ok), or why not. With a fit, fit_message adds what it did.
  std::string message;
  std::string fit_message;  ///< the fit's message (and the strategy-aware note), or empty
  frf::Features features;
  std::string strategy;         ///< "lowest_pair" … for two_mass, "lowest_pairs" for three_mass
  TwoMassMatch two_mass_start;  ///< the closed form (or Appendix E) when model is two_mass
  ThreeMassMatch three_mass_start;  ///< the closed form (with d = βk) when model is three_mass
  std::vector<double> zeros_rad_s, poles_rad_s;  ///< the pair(s) matched
  double dc_gain = 0.0;
  bool strategy_fit = false;  ///< the fit held frequencies and inertias (see the header note)
  /// The final parameters and their quality, as docs/FORMATS.md §4 writes them. With a fit
  /// method (once the closed form was ok) the full-FRF fit's result, whatever its status.
  /// Otherwise the closed form's (or Appendix E's) as a result: its status and message (converged
  /// when ok), start "features", no std, Appendix E.1's iterations (0 for the closed form), the rms
  /// errors on the features' band (zero without a match), and that band.
  FitResult fit;
};

/// Matches `frf` (motor acceleration over torque) by `options`. Statuses other than ok (no
/// pair in band, not interlacing, no positive solution, diverged, a fit that does not
/// converge) come back in the outcome; throws frf::InputError for bad input (as
/// options.validate(), frf::extract_features and the fits). Thread safe, no file I/O.
MatchOutcome match_frf(const frf::Frf& frf, const MatchOptions& options);

/// The features match_frf(frf, options) finds (its band and min_coherence), with its checks of
/// the options and the FRF.
frf::Features match_features(const frf::Frf& frf, const MatchOptions& options);

/// match_frf with the features already found (match_features(frf, options), or another model's
/// match of the same FRF): a second model or method costs only its own matching.
MatchOutcome match_frf(const frf::Frf& frf, const frf::Features& features,
                       const MatchOptions& options);

/// What `match` and `identify` write for an ok `outcome` of match_frf(…, options)
/// (docs/FORMATS.md §4): the parameters, the pairs matched, the std, the fit's method, start,
/// band and quality, and the extras that were fitted. The source and generator are the
/// caller's to fill.
frf::ModelFile model_file(const MatchOutcome& outcome, const MatchOptions& options);

}  // namespace match
