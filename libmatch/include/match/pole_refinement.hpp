// SPDX-License-Identifier: GPL-3.0-or-later
// An LPM estimate refined by the poles of the lumped model fitted to it (docs/MATH.md §6.6).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "frf/frf.hpp"
#include "frf/modes.hpp"

namespace match {

/// What refine_by_poles made of an estimate.
struct RefinedEstimate {
  frf::Frf frf;                  ///< the last estimate kept (the first when none was)
  std::vector<frf::Mode> poles;  ///< the poles it was estimated with; empty: the first
  int passes = 0;                ///< estimates made with poles and kept
  std::string model;             ///< the lumped model whose poles they are (three_mass …)
  std::string note;              ///< why it stopped, or why no pole was used
};

/// An estimator of the same data with given poles (frf::LpmOptions::poles), returning the
/// acceleration-over-torque FRF with the metadata match_frf reads.
using PoleEstimator = std::function<frf::Frf(const std::vector<frf::Mode>&)>;

/// Refines `first` (estimate({}), a plain LPM estimate) by the poles of its own lumped fit
/// (docs/MATH.md §6.6): the three-mass Ceres fit of its default band (the two-mass one when that
/// is not ok) from features of at most two pairs, its poles fed back as estimate(poles), the same
/// model refitted on that estimate from the same features, and so on until the poles move by less
/// than 1 % of their half-power half-width ζω or 4 estimates with poles were made. An estimate is
/// kept only while its fit is ok and its rms log error is at most 1.1 times the first's (a
/// refinement that fits worse is not one); with no ok fit of `first` it comes back unchanged, with
/// the reason in `note`. Throws what estimate throws; numerical failures are notes, never
/// exceptions.
RefinedEstimate refine_by_poles(frf::Frf first, const PoleEstimator& estimate);

}  // namespace match
