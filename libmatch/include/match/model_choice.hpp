// SPDX-License-Identifier: GPL-3.0-or-later
// The model that tracks best (docs/MATH.md §14): `match` and `identify` predict the tracking of
// the inverse they write from the fit's covariance, and with `--model auto` choose between the
// closed form and the full fit, two_mass and three_mass, by that prediction.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "frf/frf.hpp"
#include "frf/model_file.hpp"
#include "match/pipeline.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/validate.hpp"

namespace match {

/// What is compared, and how the tracking is predicted.
struct ChoiceOptions {
  /// --model auto: the closed form and the fit of two_mass and three_mass are the candidates
  /// (the fit by the options' method when it is a fit, else Ceres); otherwise only the match the
  /// options ask for.
  bool automatic = false;
  /// The run the prediction makes: the thesis's lumped gains (Eq. 4.1) on the default move.
  ffw::ValidationOptions tracking = default_tracking();
  ffw::DrawOptions draw{};  ///< 200 plants, seed 1
  /// > 0: how much longer a record brings the chosen model's predicted p95 to this [rad].
  double target_error_rad = 0.0;

  static ffw::ValidationOptions default_tracking();
};

/// One match of the FRF and what it predicts.
struct Candidate {
  MatchOptions options;
  MatchOutcome outcome;
  bool eligible = true;  ///< false: matched only as the reference of the prediction
  /// The max angle error on the plants drawn around the reference (with status ok and a
  /// reference), and on the reference itself [rad].
  std::optional<ffw::TrackingSpread> predicted;
  double nominal = 0.0;
};

struct ModelChoice {
  std::vector<Candidate> candidates;
  /// The candidate the plants are drawn around: the three_mass fit when it is ok, else the
  /// two_mass fit; none when neither is (no prediction is made then).
  std::optional<std::size_t> reference;
  std::size_t chosen = 0;  ///< automatic: the eligible ok candidate of smallest predicted p95
  /// With target_error_rad: the record-length factor (ffw::record_factor_for); nullopt when
  /// more data will not reach the target or nothing was predicted.
  std::optional<double> record_factor;
  std::string message;  ///< one line: what the prediction was drawn around, or why there is none
};

/// Matches `frf` as `options` asks (features found once), adds as references the three_mass fit
/// when the asked model is simpler and the features hold two pairs, and the same model's fit when
/// a closed form is asked for, predicts each ok candidate's tracking on plants
/// drawn around the reference, and chooses. Thread safe; throws as match_frf.
ModelChoice choose_model(const frf::Frf& frf, const MatchOptions& options,
                         const ChoiceOptions& choice);

/// What `match` and `identify` write for the chosen candidate: model_file(outcome, options)
/// with `tracking` and, when automatic, `selection` (docs/FORMATS.md §4).
frf::ModelFile model_file(const ModelChoice& c, const ChoiceOptions& choice);

}  // namespace match
