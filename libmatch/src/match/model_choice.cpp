// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/model_choice.hpp"

#include <cmath>
#include <limits>

#include "common/text.hpp"
#include "match/parameter_covariance.hpp"
#include "match/servo.hpp"

namespace match {
namespace {

using Method = MatchOptions::Method;

Candidate candidate(const frf::Frf& frf, const frf::Features& features, MatchOptions o,
                    ModelType model, Method method, bool eligible) {
  o.model = model;
  o.method = method;
  if (model == ModelType::three_mass) o.strategy = Strategy::lowest_pair;
  if (!o.is_fit()) o.delay = o.friction = false;
  return {o, match_frf(frf, features, o), eligible, std::nullopt, 0.0};
}

/// The candidates: the asked match, or auto's four, then a reference fit if none is among them.
std::vector<Candidate> candidates(const frf::Frf& frf, const MatchOptions& o, bool automatic) {
  const frf::Features features = match_features(frf, o);
  const Method fit = o.is_fit() ? o.method : Method::ceres;
  std::vector<Candidate> out;
  if (automatic) {
    const Method closed = o.is_fit() ? Method::closed_form : o.method;
    for (const ModelType m : {ModelType::two_mass, ModelType::three_mass}) {
      out.push_back(candidate(frf, features, o, m, closed, true));
      out.push_back(candidate(frf, features, o, m, fit, o.is_fit()));
    }
    return out;
  }
  out.push_back(candidate(frf, features, o, o.model, o.method, true));
  if (o.model == ModelType::two_mass && features.resonances.size() >= 2) {
    out.push_back(candidate(frf, features, o, ModelType::three_mass, fit, false));
  }
  if (!o.is_fit()) out.push_back(candidate(frf, features, o, o.model, fit, false));
  return out;
}

bool usable(const Candidate& c) { return c.outcome.status == MatchStatus::ok; }

std::optional<std::size_t> pick_reference(const std::vector<Candidate>& cs) {
  for (const ModelType m : {ModelType::three_mass, ModelType::two_mass}) {
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const Candidate& c = cs[i];
      if (c.options.model == m && c.options.is_fit() && usable(c) &&
          !c.outcome.fit.covariance.empty()) {
        return i;
      }
    }
  }
  return std::nullopt;
}

/// The reference fit as the prediction uses it: its model, covariance and plant.
struct Reference {
  const InverseModel& model;
  ParameterCovariance covariance;
  frf::StateSpace plant;
};

Reference reference_of(const Candidate& c) {
  const FitResult& fit = c.outcome.fit;
  return {fit.model, parameter_covariance(fit.std, fit.covariance),
          frf::decoupled_state_space(chain(fit.model))};
}

/// The predicted tracking of every usable candidate over one set of drawn plants, and each one's
/// error on the reference itself.
void predict(std::vector<Candidate>& cs, const Reference& ref, const ChoiceOptions& choice) {
  std::vector<Candidate*> usable_ones;
  std::vector<InverseModel> inverses;
  for (Candidate& c : cs) {
    if (!usable(c)) continue;
    usable_ones.push_back(&c);
    inverses.push_back(c.outcome.fit.model);
  }
  const std::vector<ffw::TrackingSpread> spreads =
      ffw::predicted_tracking(ref.model, ref.covariance, inverses, choice.tracking, choice.draw);
  for (std::size_t i = 0; i < usable_ones.size(); ++i) {
    Candidate& c = *usable_ones[i];
    c.predicted = spreads[i];
    const ffw::ValidationResult r =
        ffw::validate_tracking(ref.plant, c.outcome.fit.model, choice.tracking);
    c.nominal = r.status == ffw::ValidationStatus::ok ? r.max_error.angle_rad
                                                      : std::numeric_limits<double>::infinity();
  }
}

/// auto's choice: the smallest predicted p95 among the eligible ok candidates; without a
/// prediction the first ok one of three_mass fit, two_mass fit, the closed forms; with none ok
/// the fit of the most pairs the features hold, for its status.
std::size_t pick_automatic(const std::vector<Candidate>& cs) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (!cs[i].eligible || !usable(cs[i]) || !cs[i].predicted) continue;
    if (!best || cs[i].predicted->p95 < cs[*best].predicted->p95) best = i;
  }
  if (best) return *best;
  for (const std::size_t i : {3U, 1U, 2U, 0U}) {
    if (cs[i].eligible && usable(cs[i])) return i;
  }
  const std::size_t three = cs[3].eligible ? 3 : 2, two = cs[1].eligible ? 1 : 0;
  return cs[3].outcome.features.resonances.size() >= 2 ? three : two;
}

}  // namespace

ffw::ValidationOptions ChoiceOptions::default_tracking() {
  ffw::ValidationOptions o;
  o.servo.gains = ffw::ServoGains::thesis_lumped();
  return o;
}

ModelChoice choose_model(const frf::Frf& frf, const MatchOptions& options,
                         const ChoiceOptions& choice) {
  choice.draw.validate();
  ModelChoice out;
  out.candidates = candidates(frf, options, choice.automatic);
  out.reference = pick_reference(out.candidates);
  out.chosen = 0;
  if (!out.reference) {
    out.message = "no prediction of the tracking: no fit with a covariance";
    if (choice.automatic) out.chosen = pick_automatic(out.candidates);
    return out;
  }
  const Candidate& by = out.candidates[*out.reference];
  const Reference ref = reference_of(by);
  predict(out.candidates, ref, choice);
  out.message = std::to_string(choice.draw.draws) + " plants drawn around the " +
                std::string(to_string(by.options.model)) + " " +
                std::string(to_string(by.options.method)) + " fit";
  if (choice.automatic) out.chosen = pick_automatic(out.candidates);
  const Candidate& chosen = out.candidates[out.chosen];
  if (choice.target_error_rad > 0.0 && usable(chosen)) {
    out.record_factor =
        ffw::record_factor_for(choice.target_error_rad, ref.model, ref.covariance,
                               chosen.outcome.fit.model, choice.tracking, choice.draw);
  }
  return out;
}

frf::ModelFile model_file(const ModelChoice& c, const ChoiceOptions& choice) {
  const Candidate& chosen = c.candidates[c.chosen];
  frf::ModelFile file = model_file(chosen.outcome, chosen.options);
  const auto figures = [](const Candidate& k) {
    frf::PredictedTracking t{std::string(to_string(k.options.model)),
                             std::string(to_string(k.options.method)),
                             std::string(to_string(k.outcome.status))};
    if (k.predicted) {
      t.predicted = true;
      t.nominal = k.nominal;
      t.p5 = k.predicted->p5;
      t.p50 = k.predicted->p50;
      t.p95 = k.predicted->p95;
    }
    return t;
  };
  if (c.reference && chosen.predicted) {
    const Candidate& ref = c.candidates[*c.reference];
    file.tracking = figures(chosen);
    file.reference_model = to_string(ref.options.model);
    file.reference_method = to_string(ref.options.method);
    file.draws = choice.draw.draws;
    file.seed = choice.draw.seed;
    const ffw::ServoGains& g = choice.tracking.servo.gains;
    file.k_p = g.k_p;
    file.k_v = g.k_v;
    file.T_i = g.T_i;
    file.target_error_rad = choice.target_error_rad;
    file.record_factor = c.record_factor.value_or(std::numeric_limits<double>::quiet_NaN());
  }
  if (choice.automatic) {
    for (std::size_t i = 0; i < c.candidates.size(); ++i) {
      if (!c.candidates[i].eligible) continue;
      file.selection.push_back(figures(c.candidates[i]));
      file.selection.back().chosen = i == c.chosen;
    }
  }
  return file;
}

}  // namespace match
