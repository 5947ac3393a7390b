// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/pole_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/modes.hpp"
#include "match/inverse_model.hpp"
#include "match/params.hpp"
#include "match/pipeline.hpp"

namespace match {
namespace {

constexpr int kMaxPasses = 4;
/// Converged when every pole moved by less than this fraction of ζω (docs/MATH.md §6.6).
constexpr double kPoleTolerance = 0.01;
/// A refined estimate whose fit's rms log error exceeds the first's by more is not kept.
constexpr double kWorseFactor = 1.1;

/// The lightly damped modes of a fitted model (0 < ζ < 1, as frf::LpmOptions::poles takes them).
std::vector<frf::Mode> model_poles(const InverseModel& m) {
  std::vector<frf::Mode> modes = frf::poles(frf::physical_state_space(chain(m)));
  std::erase_if(modes, [](const frf::Mode& p) { return !(p.zeta > 0.0 && p.zeta < 1.0); });
  return modes;
}

bool converged(const std::vector<frf::Mode>& a, const std::vector<frf::Mode>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double width = a[i].zeta * a[i].omega_rad_s;
    if (std::abs(a[i].s() - b[i].s()) > kPoleTolerance * width) return false;
  }
  return true;
}

/// The reference fit of an estimate: three-mass, else two-mass (lowest pair), by Ceres on the
/// default band; `options` keeps the one that is ok.
MatchOutcome reference_fit(const frf::Frf& frf, const frf::Features& features,
                           MatchOptions& options) {
  options.model = ModelType::three_mass;
  MatchOutcome r = match_frf(frf, features, options);
  if (r.status == MatchStatus::ok) return r;
  options.model = ModelType::two_mass;
  return match_frf(frf, features, options);
}

}  // namespace

RefinedEstimate refine_by_poles(frf::Frf first, const PoleEstimator& estimate) {
  RefinedEstimate out;
  MatchOptions options;
  options.method = MatchOptions::Method::ceres;
  options.max_pairs = 2;  // the reference models hold at most two pairs
  frf::Features features;
  MatchOutcome r0;
  try {
    features = match_features(first, options);
    r0 = reference_fit(first, features, options);
  } catch (const frf::InputError& e) {  // not a drive train's FRF that match takes
    out.frf = std::move(first);
    out.note = "the estimate cannot be matched: " + e.reason();
    return out;
  }
  out.frf = std::move(first);
  if (r0.status != MatchStatus::ok) {
    out.note = "no lumped fit of the estimate is ok (" + std::string(to_string(r0.status)) + ")";
    return out;
  }
  out.model = std::string(to_string(options.model));
  const double limit = kWorseFactor * r0.fit.rms_log_error;
  std::vector<frf::Mode> poles = model_poles(r0.fit.model);
  for (int pass = 1; pass <= kMaxPasses; ++pass) {
    frf::Frf g = estimate(poles);
    const MatchOutcome r = match_frf(g, features, options);
    if (r.status != MatchStatus::ok || !(r.fit.rms_log_error <= limit)) {
      out.note =
          "the fit of the estimate with poles is " +
          (r.status != MatchStatus::ok ? std::string(to_string(r.status)) : "worse than without");
      return out;
    }
    out.frf = std::move(g);
    out.poles = poles;
    out.passes = pass;
    std::vector<frf::Mode> next = model_poles(r.fit.model);
    if (converged(poles, next)) {
      out.note = "converged";
      return out;
    }
    poles = std::move(next);
  }
  out.note = "stopped after " + std::to_string(kMaxPasses) + " passes";
  return out;
}

}  // namespace match
