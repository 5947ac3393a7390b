// SPDX-License-Identifier: GPL-3.0-or-later
// What a model's uncertainty means for the controller (docs/MATH.md §14): inverse models drawn
// from the fit's covariance, each run in closed loop on a plant, give the spread of the max
// tracking error a repeated identification would give.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "frf/state_space.hpp"
#include "match/inverse_model.hpp"
#include "match/parameter_covariance.hpp"
#include "match/validate.hpp"

namespace match::ffw {

/// How many models are drawn, from which seed, and the covariance's scale (1: as fitted; s < 1
/// stands for a record 1/s times longer, since the std goes as 1/√T, docs/MATH.md §14).
struct DrawOptions {
  std::size_t draws = 200;
  std::uint64_t seed = 1;
  double covariance_scale = 1.0;

  /// Throws frf::InputError("", 0, "draws", …) below 20 (p5 and p95 need a draw beyond each)
  /// and ("covariance_scale", …) unless positive and finite.
  void validate() const;
};

/// `draws` models around `nominal`: log θ ~ N(log θ̂, s D⁻¹ Σ D⁻¹), D = diag θ̂, over the
/// parameters `covariance` names (others, `delay_s` and `d_m` included, are held). The fit works
/// in log θ, so every draw is positive. The same seed gives the same draws for every scale
/// (z fixed, scaled by √s). Throws frf::InputError("", 0, "covariance", …) when no parameter of
/// the model is named.
std::vector<InverseModel> draw_models(const InverseModel& nominal,
                                      const ParameterCovariance& covariance,
                                      const DrawOptions& options);

/// The max link angle error over the drawn inverses, run on one plant [rad].
struct TrackingSpread {
  std::size_t draws = 0;
  std::size_t unstable = 0;               ///< draws whose run was unstable (counted as +∞ error)
  double p5 = 0.0, p50 = 0.0, p95 = 0.0;  ///< quantiles (linear between order statistics); +∞
                                          ///< when one falls on unstable runs

  /// `error_rad` within p5 … p95.
  bool holds(double error_rad) const { return error_rad >= p5 && error_rad <= p95; }
};

/// Runs each model of draw_models(nominal, covariance, draw) as the inverse of
/// validate_tracking(plant, model, options) and returns the spread of their max angle errors.
/// Thread safe; cost draws × one validation run.
TrackingSpread tracking_spread(const frf::StateSpace& plant, const InverseModel& nominal,
                               const ParameterCovariance& covariance,
                               const ValidationOptions& options, const DrawOptions& draw);

/// What an identified model predicts for the tracking of each of `inverses` on the true plant,
/// which it knows only as `reference` within `covariance` (docs/MATH.md §14): the max angle error
/// of the inverse run on the plants of draw_models(reference, covariance, draw) (their
/// frf::decoupled_state_space), one spread per inverse. Each drawn plant is discretised once for
/// all the inverses. For inverse = reference its spread is tracking_spread's on the true plant,
/// to first order. Thread safe; cost draws × (one discretisation + one validation run per
/// inverse).
std::vector<TrackingSpread> predicted_tracking(const InverseModel& reference,
                                               const ParameterCovariance& covariance,
                                               const std::vector<InverseModel>& inverses,
                                               const ValidationOptions& options,
                                               const DrawOptions& draw);

/// How much more data brings the p95 of predicted_tracking to `target_rad` (docs/MATH.md §14):
/// the factor f = 1/s on the record length at which the p95 with the covariance scaled by s
/// equals the target (the std goes as 1/√T; not as 1/√SNR, whose gain the fit's weight floor
/// limits, tests/std_scaling_test.cpp), by bisection on log s in [1e-6, 1e2] with the
/// draws' z held. f < 1: a shorter record would do; f = 0.01, the search's end, means 0.01 or
/// less. std::nullopt when even s = 1e-6 misses the
/// target: the inverse's error on the reference itself is above it, and more data will not
/// help. Throws frf::InputError("", 0, "target_error", …) unless target_rad is positive.
std::optional<double> record_factor_for(double target_rad, const InverseModel& reference,
                                        const ParameterCovariance& covariance,
                                        const InverseModel& inverse,
                                        const ValidationOptions& options, DrawOptions draw);

}  // namespace match::ffw
