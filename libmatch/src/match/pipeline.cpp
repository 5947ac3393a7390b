// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/hold.hpp"
#include "frf/metadata.hpp"

namespace match {
namespace {

using Method = MatchOptions::Method;

constexpr frfkit::EnumNames<Method, 4> kMethods{{{{Method::closed_form, "closed_form"},
                                                  {Method::appendix_e, "appendix_e"},
                                                  {Method::ceres, "ceres"},
                                                  {Method::nlopt, "nlopt"}}}};

/// docs/MATH.md §8's closed form, d_g from ζ_z1 and, for three masses, stiffness-proportional
/// dampings d = β k with β the mean of 2ζ/ω over the four sections: every mode of such a chain,
/// and of its motor-clamped part (the zeros), has ζ = βω/2.
void closed_form(const frf::Features& feat, const MatchOptions& o, MatchOutcome& out) {
  if (o.model == ModelType::two_mass) {
    TwoMassMatch m = match_two_mass(feat, o.strategy);
    out.strategy = std::string(to_string(o.strategy));
    if (m.status == MatchStatus::ok && o.method == Method::appendix_e) {
      const double d_g = m.params.d_g;  // E.1 leaves damping to be tuned: keep the closed form's
      m = appendix_e1({m.dc_gain, m.omega_z, m.omega_p});
      if (m.status == MatchStatus::ok) m.params.d_g = d_g;
    }
    out.status = m.status;
    out.message = m.message;
    out.fit.model = m.params;
    out.zeros_rad_s = {m.omega_z};
    out.poles_rad_s = {m.omega_p};
    out.dc_gain = m.dc_gain;
    out.fit.iterations = m.iterations;
    out.two_mass_start = std::move(m);
    return;
  }
  ThreeMassMatch m = match_three_mass(feat);
  out.strategy = "lowest_pairs";
  out.status = m.status;
  out.message = m.message;
  out.zeros_rad_s = {m.omega_z1, m.omega_z2};
  out.poles_rad_s = {m.omega_p1, m.omega_p2};
  out.dc_gain = m.dc_gain;
  if (m.status == MatchStatus::ok) {
    double beta = 0.0;
    for (std::size_t i = 0; i < 2; ++i) {
      beta += feat.anti_resonances[i].zeta / feat.anti_resonances[i].omega_rad_s +
              feat.resonances[i].zeta / feat.resonances[i].omega_rad_s;
    }
    beta /= 2.0;  // mean of 2ζ/ω over four sections
    if (std::isfinite(beta) && beta > 0.0) {
      m.params.d_g = beta * m.params.k_g;
      m.params.d_l = beta * m.params.k_l;
    }
  }
  out.fit.model = m.params;
  out.three_mass_start = std::move(m);
}

/// Unweighted rms errors of the model's FRF against `frf` on the lines in [lo, hi] (as the fit
/// reports them): the sampled-data FRF of the FRF's hold at a known rate (docs/MATH.md §6),
/// continuous otherwise (FitOptions::sampled_period_s).
frf::RmsFigures model_errors(const frf::Frf& frf, const InverseModel& model, double lo, double hi) {
  std::vector<double> omega;
  std::vector<std::complex<double>> measured;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (frf.freq_hz[i] >= lo && frf.freq_hz[i] <= hi) {
      omega.push_back(2.0 * std::numbers::pi * frf.freq_hz[i]);
      measured.push_back(frf.G[i]);
    }
  }
  if (omega.empty()) return {};
  const FitOptions o = options_for(frf);
  std::vector<std::complex<double>> G;
  if (const double T = o.sampled_period_s(); T > 0.0) {
    G = std::visit(
        [&](const auto& p) { return sampled_motor_frf(p, omega, T, o.hold, o.sensor_order); },
        model);
  } else {
    for (const double w : omega) G.push_back(motor_frf(model, {0.0, w}));
  }
  double sum_re2 = 0.0, sum_im2 = 0.0;
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const std::complex<double> e = std::log(G[i] / measured[i]);
    sum_re2 += e.real() * e.real();
    sum_im2 += e.imag() * e.imag();
  }
  return frf::rms_figures(sum_re2, sum_im2, omega.size());
}

/// The strategy-aware band [Hz] of a two-mass fit on features with ≥ 2 pairs (header note):
/// the features' band cut at the geometric mean between the chosen pair's pole and the next
/// pair's zero (lowest_pair), or the previous pair's pole and the chosen pair's zero
/// (highest_pair); the whole band for terminal_pair. Snapped inward to FRF lines so that the
/// fit's band lies within them.
std::pair<double, double> strategy_band(const frf::Features& feat, Strategy s) {
  constexpr double kRadToHz = 0.5 / std::numbers::pi;
  const std::size_t n = feat.resonances.size();
  double lo = feat.band_lo_hz, hi = feat.band_hi_hz;
  if (s == Strategy::lowest_pair) {
    hi = std::sqrt(feat.resonances[0].omega_rad_s * feat.anti_resonances[1].omega_rad_s) * kRadToHz;
  } else if (s == Strategy::highest_pair) {
    lo = std::sqrt(feat.resonances[n - 2].omega_rad_s * feat.anti_resonances[n - 1].omega_rad_s) *
         kRadToHz;
  }
  return {std::max(lo, feat.band_lo_hz), std::min(hi, feat.band_hi_hz)};
}

/// The closed form's (or Appendix E's) parameters as the final result: start "features", the rms
/// errors on the features' band.
void closed_form_result(const frf::Frf& frf, MatchOutcome& out) {
  FitResult& r = out.fit;
  const frf::RmsFigures e = model_errors(frf, r.model, r.band_lo_hz, r.band_hi_hz);
  r.rms_log_error = e.log;
  r.rms_db = e.db;
  r.rms_deg = e.deg;
}

/// The full-FRF fit from the closed form, strategy-aware for a two-mass model on several pairs
/// (header note); its status replaces the outcome's when it is not ok.
/// How far (as a factor, either way) a fit may move a parameter from the closed form it started
/// from and still be its refinement. The closed form is exact for the pairs (docs/MATH.md §8), so
/// a fit that goes further has found a minimum the data do not determine (a rank-deficient
/// Jacobian, a parameter running off to 1e59): a numerical failure, not a model.
constexpr double kMaxFitMove = 1e3;

/// Why `fit` is not a refinement of `start`, or empty.
std::string implausible_move(const InverseModel& start, const InverseModel& fit) {
  const auto from = named_parameters(start);
  const auto to = named_parameters(fit);
  for (std::size_t i = 0; i < from.size() && i < to.size(); ++i) {
    const double ratio = to[i].second / from[i].second;
    if (from[i].second > 0.0 && !(ratio < kMaxFitMove && ratio > 1.0 / kMaxFitMove)) {
      return "the fit is not credible: " + from[i].first + " went from " +
             frf::num(from[i].second) + " (closed form) to " + frf::num(to[i].second) +
             ", more than " + frf::num(kMaxFitMove) + "x away";
    }
  }
  return {};
}

void fit_from_closed_form(const frf::Frf& frf, const MatchOptions& options, MatchOutcome& out) {
  const frf::Features& feat = out.features;
  FitOptions base;
  base.method = options.method == Method::ceres ? FitMethod::ceres : FitMethod::nlopt;
  base.band_lo_hz = feat.band_lo_hz;
  base.band_hi_hz = feat.band_hi_hz;
  base.delay = options.delay;
  base.friction = options.friction;
  const bool two = options.model == ModelType::two_mass;
  out.strategy_fit = two && feat.resonances.size() >= 2;
  std::string note;
  if (out.strategy_fit) {
    base.fit_all = false;
    std::tie(base.band_lo_hz, base.band_hi_hz) = strategy_band(feat, options.strategy);
    note = std::to_string(feat.resonances.size()) + " pairs in the features: " + out.strategy +
           " fit of the damping only (frequencies and inertias held at the closed form) in " +
           frf::num(base.band_lo_hz) + "-" + frf::num(base.band_hi_hz) + " Hz";
  }
  const FitOptions fit_options = options_for(frf, base);
  FitResult fit = two ? fit_two_mass(frf, std::get<TwoMassParams>(out.fit.model), fit_options)
                      : fit_three_mass(frf, std::get<ThreeMassParams>(out.fit.model), fit_options);
  out.fit_message = note.empty() ? fit.message : note + "; " + fit.message;
  if (const std::string why = implausible_move(out.fit.model, fit.model);
      fit.status == MatchStatus::ok && !why.empty()) {
    fit.status = MatchStatus::diverged;
    out.fit_message += "; " + why;
  }
  if (fit.status != MatchStatus::ok) {
    out.status = fit.status;
    out.message = out.fit_message;
  }
  out.fit = std::move(fit);
}

/// The sanity gate on every result (docs/MATH.md §8.3): the largest rms complex log error of a
/// credible match over its band, ln 2 (a factor of 2 in |G|, 6 dB, or 40° in phase), and the
/// largest standard deviation of a parameter relative to its value.
const double kMaxRmsLogError = std::log(2.0);
constexpr double kMaxRelativeStd = 1.0;

/// The rms of the estimate's own noise in log G over the lines of [lo, hi]: √(mean of
/// (std_re² + std_im²)/|G|²), each line's share capped at 1 (the log of a line drowned in noise
/// errs by about 1); 0 for an FRF without std.
double noise_log_rms(const frf::Frf& frf, double lo, double hi) {
  if (frf.std_re.empty()) return 0.0;
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (frf.freq_hz[i] < lo || frf.freq_hz[i] > hi) continue;
    const double var =
        (frf.std_re[i] * frf.std_re[i] + frf.std_im[i] * frf.std_im[i]) / std::norm(frf.G[i]);
    sum += std::min(var, 1.0);
    ++n;
  }
  return n == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(n));
}

/// Why a controller must not be handed `fit` (a fit by Ceres or NLopt when `fitted`), or empty:
/// a parameter that is not finite, a non-positive inertia or stiffness or a negative damping, a
/// standard deviation above the parameter's value, no standard deviations from a fit (a
/// rank-deficient Jacobian), or an rms log error beyond the estimate's own noise (`noise`,
/// noise_log_rms) by more than kMaxRmsLogError, √(rms² − noise²), where the model describes the
/// whole of its band (`complete`; a model of fewer pairs than its band holds is reduced by
/// choice, and its rms says so).
std::string poor_fit_reason(const FitResult& fit, bool fitted, bool complete, double noise) {
  try {
    validate(fit.model);  // finite, positive inertias and stiffnesses, non-negative dampings
  } catch (const frf::InputError& e) {
    return e.field() + ": " + e.reason() + ": not physical";
  }
  const auto params = named_parameters(fit.model);
  for (const auto& sd : fit.std) {
    const auto p = std::find_if(params.begin(), params.end(),
                                [&sd](const auto& entry) { return entry.first == sd.first; });
    if (p != params.end() && !(sd.second <= kMaxRelativeStd * p->second)) {
      return "the std of " + sd.first + " (" + frf::num(sd.second) + ") exceeds its value " +
             frf::num(p->second) + ": the data do not determine it";
    }
  }
  if (fitted && fit.std.empty()) {
    return "no standard deviations: the Jacobian is rank deficient at the solution";
  }
  const double excess =
      std::sqrt(std::max(0.0, fit.rms_log_error * fit.rms_log_error - noise * noise));
  if (complete && !(excess <= kMaxRmsLogError)) {
    return "rms log error " + frf::num(fit.rms_log_error) + " (" + frf::num(fit.rms_db) + " dB, " +
           frf::num(fit.rms_deg) + " deg) in " + frf::band_text(fit.band_lo_hz, fit.band_hi_hz) +
           ", " + frf::num(excess) + " beyond the estimate's noise (" + frf::num(noise) +
           "), above ln 2 (6 dB or 40 deg): the model does not describe the FRF";
  }
  return {};
}

}  // namespace

void MatchOptions::validate() const {
  if ((delay || friction) && !is_fit()) {
    throw frf::InputError("", 0, "--extras", "needs --method ceres or nlopt");
  }
  if (!(min_coherence >= 0.0 && min_coherence <= 1.0)) {
    throw frf::InputError("", 0, "--min-coherence",
                          "must be between 0 and 1, got " + frf::format_double(min_coherence));
  }
  frf::check_band_option(band_lo_hz, band_hi_hz);
}

std::string_view to_string(MatchOptions::Method m) { return kMethods.name(m); }

std::optional<MatchOptions::Method> match_method_from_string(std::string_view name) {
  return kMethods.value(name);
}

frf::Features match_features(const frf::Frf& frf, const MatchOptions& options) {
  options.validate();
  static_cast<void>(options_for(frf));  // the FRF's hold and rate are read before any work
  if (const auto output = frf::find_meta(frf.metadata, "output"); output && *output != "acc_m") {
    throw frf::InputError("", 0, "frf",
                          "the FRF is of " + *output +
                              ", not acc_m: a two_mass or three_mass "
                              "inverse model is matched to the motor-side FRF tau_m -> acc_m "
                              "(docs/MATH.md §2, §3); estimate it from a motor-side output");
  }
  frf::FeatureOptions fo;
  fo.band_lo_hz = options.band_lo_hz;
  fo.band_hi_hz = options.band_hi_hz;
  fo.min_coherence = options.min_coherence;
  fo.max_pairs = options.max_pairs;
  fo.evidence = false;  // a model reports none
  return frf::extract_features(frf, fo);
}

MatchOutcome match_frf(const frf::Frf& frf, const MatchOptions& options) {
  return match_frf(frf, match_features(frf, options), options);
}

MatchOutcome match_frf(const frf::Frf& frf, const frf::Features& features,
                       const MatchOptions& options) {
  options.validate();
  MatchOutcome out;
  out.features = features;
  const frf::Features& feat = out.features;
  out.fit.start = "features";
  out.fit.band_lo_hz = feat.band_lo_hz;
  out.fit.band_hi_hz = feat.band_hi_hz;
  if (feat.status != frf::Features::Status::ok) {
    out.status = MatchStatus::no_pair_in_band;
    out.message = feat.message;
  } else {
    closed_form(feat, options, out);
  }
  out.fit.status = out.status;
  out.fit.message = out.message;
  out.fit.converged = out.status == MatchStatus::ok;
  if (out.status != MatchStatus::ok) return out;
  if (options.is_fit()) {
    fit_from_closed_form(frf, options, out);
  } else {
    closed_form_result(frf, out);
  }
  if (out.status != MatchStatus::ok) return out;
  // A model is complete for its band unless the band holds more pairs than the model (the
  // lowest_pair fit's band holds only its pair).
  const std::size_t model_pairs = options.model == ModelType::two_mass ? 1 : 2;
  const bool reduced = feat.resonances.size() > model_pairs &&
                       !(out.strategy_fit && options.strategy == Strategy::lowest_pair);
  const double noise = noise_log_rms(frf, out.fit.band_lo_hz, out.fit.band_hi_hz);
  if (const std::string why = poor_fit_reason(out.fit, options.is_fit(), !reduced, noise);
      !why.empty()) {
    out.status = out.fit.status = MatchStatus::poor_fit;
    out.message = "poor fit: " + why;
  }
  return out;
}

frf::ModelFile model_file(const MatchOutcome& outcome, const MatchOptions& options) {
  const FitResult& r = outcome.fit;
  frf::ModelFile file;
  file.model = std::string(to_string(model_type(r.model)));
  file.parameters = named_parameters(r.model);
  file.strategy = outcome.strategy;
  file.anti_resonances_rad_s = outcome.zeros_rad_s;
  file.resonances_rad_s = outcome.poles_rad_s;
  file.dc_gain = outcome.dc_gain;
  file.method = to_string(options.method);
  file.std = r.std;
  file.covariance = r.covariance;
  file.start = r.start;
  file.rms_log_error = r.rms_log_error;
  file.rms_db = r.rms_db;
  file.rms_deg = r.rms_deg;
  file.iterations = r.iterations;
  file.band_lo_hz = r.band_lo_hz;
  file.band_hi_hz = r.band_hi_hz;
  file.band_reason = outcome.features.band_reason;
  if (options.is_fit()) {
    file.has_delay = options.delay;
    file.delay_s = r.delay_s;
    file.has_friction = options.friction;
    file.friction = r.friction;
  }
  return file;
}

}  // namespace match
