// SPDX-License-Identifier: GPL-3.0-or-later
#include "match_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/hold.hpp"
#include "match/closed_form.hpp"
#include "match/fit.hpp"
#include "match/model_file.hpp"
#include "match/sha256.hpp"

namespace frfkit::cli {
namespace {

/// `--method`: the closed form, the thesis's Appendix E, or a full-FRF fit started from the
/// closed form.
enum class Method { closed_form, appendix_e, ceres, nlopt };

constexpr std::array<std::pair<Method, std::string_view>, 4> kMethods{{
    {Method::closed_form, "closed_form"},
    {Method::appendix_e, "appendix_e"},
    {Method::ceres, "ceres"},
    {Method::nlopt, "nlopt"},
}};

std::optional<Method> method_from_string(std::string_view name) {
  for (const auto& [m, n] : kMethods) {
    if (n == name) return m;
  }
  return std::nullopt;
}

bool is_fit(Method m) { return m == Method::ceres || m == Method::nlopt; }

struct Extras {
  bool delay = false;
  bool friction = false;
};

Extras parse_extras(const std::string& text) {
  Extras e;
  if (text.empty()) return e;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = text.find(',', from);
    const std::string item =
        text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (item == "delay") {
      e.delay = true;
    } else if (item == "friction") {
      e.friction = true;
    } else {
      throw frf::InputError("", 0, "--extras",
                            "unknown extra '" + item + "' (expected delay, friction or both)");
    }
    if (comma == std::string::npos) return e;
    from = comma + 1;
  }
}

struct Choice {
  match::ModelType model = match::ModelType::two_mass;
  match::Strategy strategy = match::Strategy::lowest_pair;
  Method method = Method::ceres;
  Extras extras;
};

Choice choose(const MatchFlags& f) {
  Choice c;
  const auto model = match::model_type_from_string(f.model);
  if (!model) {
    throw frf::InputError(
        "", 0, "--model",
        "unknown inverse model '" + f.model + "' (expected two_mass or three_mass)");
  }
  c.model = *model;
  if (!f.strategy.empty()) {
    const auto s = match::strategy_from_string(f.strategy);
    if (!s) {
      throw frf::InputError("", 0, "--strategy",
                            "unknown strategy '" + f.strategy +
                                "' (expected lowest_pair, terminal_pair or highest_pair)");
    }
    if (c.model != match::ModelType::two_mass) {
      throw frf::InputError("", 0, "--strategy",
                            "applies to --model two_mass only (three_mass uses the two lowest "
                            "pairs)");
    }
    c.strategy = *s;
  }
  const auto method = method_from_string(f.method);
  if (!method) {
    throw frf::InputError(
        "", 0, "--method",
        "unknown method '" + f.method + "' (expected closed_form, appendix_e, ceres or nlopt)");
  }
  c.method = *method;
  c.extras = parse_extras(f.extras);
  if ((c.extras.delay || c.extras.friction) && !is_fit(c.method)) {
    throw frf::InputError("", 0, "--extras", "needs --method ceres or nlopt");
  }
  if (!(f.min_coherence >= 0.0 && f.min_coherence <= 1.0)) {
    throw frf::InputError("", 0, "--min-coherence",
                          "must be between 0 and 1, got " + frf::format_double(f.min_coherence));
  }
  return c;
}

/// The closed-form (or Appendix E) match and what it was given.
struct Matched {
  match::MatchStatus status = match::MatchStatus::no_pair_in_band;
  std::string message;
  match::InverseModel model;
  std::string strategy;
  std::vector<double> zeros, poles;  // [rad/s]
  double dc_gain = 0.0;
  int iterations = 0;
};

/// MATH.md §8's closed form, d_g from ζ_z1 and, for three masses, stiffness-proportional
/// dampings d = β k with β the mean of 2ζ/ω over the four sections: every mode of such a chain,
/// and of its motor-clamped part (the zeros), has ζ = βω/2.
Matched closed_form(const frf::Features& feat, const Choice& c) {
  Matched out;
  out.model.model = c.model;
  if (c.model == match::ModelType::two_mass) {
    match::TwoMassMatch m = match::match_two_mass(feat, c.strategy);
    out.strategy = std::string(match::to_string(c.strategy));
    if (m.status == match::MatchStatus::ok && c.method == Method::appendix_e) {
      const double d_g = m.params.d_g;  // E.1 leaves damping to be tuned: keep the closed form's
      m = match::appendix_e1(m.dc_gain, m.omega_z, m.omega_p);
      if (m.status == match::MatchStatus::ok) m.params.d_g = d_g;
    }
    out.status = m.status;
    out.message = m.message;
    out.model.two_mass = m.params;
    out.zeros = {m.omega_z};
    out.poles = {m.omega_p};
    out.dc_gain = m.dc_gain;
    out.iterations = m.iterations;
    return out;
  }
  match::ThreeMassMatch m = match::match_three_mass(feat);
  out.strategy = "lowest_pairs";
  out.status = m.status;
  out.message = m.message;
  out.zeros = {m.omega_z1, m.omega_z2};
  out.poles = {m.omega_p1, m.omega_p2};
  out.dc_gain = m.dc_gain;
  if (m.status == match::MatchStatus::ok) {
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
  out.model.three_mass = m.params;
  return out;
}

struct Errors {
  double log = 0.0, db = 0.0, deg = 0.0;
};

/// Unweighted rms errors of the model's FRF against `frf` on the lines in [lo, hi] (as the fit
/// reports them): the sampled-data FRF when the FRF's hold is zoh at a known rate (MATH.md §6),
/// continuous otherwise.
Errors model_errors(const frf::Frf& frf, const match::InverseModel& model, double lo, double hi) {
  std::vector<double> omega;
  std::vector<std::complex<double>> measured;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    if (frf.freq_hz[i] >= lo && frf.freq_hz[i] <= hi) {
      omega.push_back(2.0 * std::numbers::pi * frf.freq_hz[i]);
      measured.push_back(frf.G[i]);
    }
  }
  if (omega.empty()) return {};
  const match::FitOptions o = match::options_for(frf);
  const bool two = model.model == match::ModelType::two_mass;
  std::vector<std::complex<double>> G;
  if (o.hold == frf::Hold::zoh && o.sample_rate_hz > 0.0) {
    const double T = 1.0 / o.sample_rate_hz;
    G = two ? match::zoh_motor_frf(model.two_mass, omega, T)
            : match::zoh_motor_frf(model.three_mass, omega, T);
  } else {
    for (const double w : omega) {
      const std::complex<double> s(0.0, w);
      G.push_back(two ? model.two_mass.motor_frf(s) : model.three_mass.motor_frf(s));
    }
  }
  double sum_log = 0.0, sum_db = 0.0, sum_deg = 0.0;
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const std::complex<double> e = std::log(G[i] / measured[i]);
    sum_log += std::norm(e);
    const double db = 20.0 * e.real() / std::numbers::ln10;
    const double deg = e.imag() * 180.0 / std::numbers::pi;
    sum_db += db * db;
    sum_deg += deg * deg;
  }
  const auto n = static_cast<double>(omega.size());
  return {std::sqrt(sum_log / n), std::sqrt(sum_db / n), std::sqrt(sum_deg / n)};
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

Outcome failure(const MatchSource& source, const Choice& c, const MatchFlags& f,
                match::MatchStatus status, const std::string& message) {
  Outcome out;
  out.exit_code = kExitNumerical;
  out.summary = {{"command", source.command},
                 {"status", std::string(match::to_string(status))},
                 {"message", message},
                 {"model", std::string(match::to_string(c.model))},
                 {"method", f.method}};
  out.human = "frfkit " + source.command + ": " + std::string(match::to_string(status)) + ": " +
              message + "; nothing written\n";
  return out;
}

}  // namespace

void add_match_options(CLI::App& app, MatchFlags& flags) {
  app.add_option("--model", flags.model, "Inverse model: two_mass or three_mass")->required();
  app.add_option("--strategy", flags.strategy,
                 "Pair a two_mass model is matched to: lowest_pair (default), terminal_pair, "
                 "highest_pair");
  app.add_option("--method", flags.method,
                 "closed_form, appendix_e (the thesis's), ceres or nlopt (full-FRF fit from the "
                 "closed form)")
      ->capture_default_str();
  app.add_option("--band", flags.band, "Band LO:HI [Hz] of features and fit (default: whole FRF)");
  app.add_option("--extras", flags.extras, "Also fit delay, friction or both (delay,friction)");
  app.add_option("--min-coherence", flags.min_coherence,
                 "Lines below it are not used for the features")
      ->capture_default_str();
}

void validate(const MatchFlags& flags) { static_cast<void>(choose(flags)); }

Outcome match_and_write(const frf::Frf& frf, const MatchFlags& flags, const MatchSource& source,
                        const std::string& out_file) {
  const Choice c = choose(flags);
  frf::FeatureOptions fo;
  std::tie(fo.band_lo_hz, fo.band_hi_hz) = band_option(flags.band, frf);
  fo.min_coherence = flags.min_coherence;
  const frf::Features feat = frf::extract_features(frf, fo);
  if (feat.status != frf::Features::Status::ok) {
    return failure(source, c, flags, match::MatchStatus::no_pair_in_band, feat.message);
  }
  const Matched start = closed_form(feat, c);
  if (start.status != match::MatchStatus::ok) {
    return failure(source, c, flags, start.status, start.message);
  }

  match::ModelFile file;
  file.model = start.model;
  file.strategy = start.strategy;
  file.anti_resonances_rad_s = start.zeros;
  file.resonances_rad_s = start.poles;
  file.dc_gain = start.dc_gain;
  file.method = flags.method;
  file.band_lo_hz = feat.band_lo_hz;
  file.band_hi_hz = feat.band_hi_hz;
  std::string fit_message;
  if (is_fit(c.method)) {
    match::FitOptions base;
    base.method = c.method == Method::ceres ? match::FitMethod::ceres : match::FitMethod::nlopt;
    base.band_lo_hz = feat.band_lo_hz;
    base.band_hi_hz = feat.band_hi_hz;
    base.delay = c.extras.delay;
    base.friction = c.extras.friction;
    const match::FitOptions fo_fit = match::options_for(frf, base);
    const match::FitResult fit = c.model == match::ModelType::two_mass
                                     ? match::fit_two_mass(frf, start.model.two_mass, fo_fit)
                                     : match::fit_three_mass(frf, start.model.three_mass, fo_fit);
    if (fit.status != match::MatchStatus::ok) {
      return failure(source, c, flags, fit.status, fit.message);
    }
    file.model.two_mass = fit.two_mass;
    file.model.three_mass = fit.three_mass;
    file.std = fit.std;
    file.start = fit.start;
    file.rms_log_error = fit.rms_log_error;
    file.rms_db = fit.rms_db;
    file.rms_deg = fit.rms_deg;
    file.iterations = fit.iterations;
    file.band_lo_hz = fit.band_lo_hz;
    file.band_hi_hz = fit.band_hi_hz;
    file.has_delay = c.extras.delay;
    file.delay_s = fit.delay_s;
    file.has_friction = c.extras.friction;
    file.friction = fit.friction;
    fit_message = fit.message;
  } else {
    file.start = "features";
    const Errors e = model_errors(frf, file.model, feat.band_lo_hz, feat.band_hi_hz);
    file.rms_log_error = e.log;
    file.rms_db = e.db;
    file.rms_deg = e.deg;
    file.iterations = start.iterations;
  }
  file.source_file = source.file;
  file.source_sha256 = match::sha256_file(source.file);
  file.generator = "frfkit " FRFKIT_VERSION;
  match::write_model_file(out_file, file);

  Outcome out;
  nlohmann::json params = nlohmann::json::object();
  std::ostringstream lines;
  for (const auto& [name, value] : match::named_parameters(file.model)) {
    params[name] = value;
    lines << "  " << name << " " << num(value);
    for (const auto& [sname, sd] : file.std) {
      if (sname == name) lines << " ± " << num(sd);
    }
    lines << "\n";
  }
  out.summary = {{"command", source.command},
                 {"status", "ok"},
                 {"message", start.message},
                 {"model", std::string(match::to_string(c.model))},
                 {"method", flags.method},
                 {"strategy", file.strategy},
                 {"parameters", params},
                 {"band_hz", {file.band_lo_hz, file.band_hi_hz}},
                 {"rms_log_error", file.rms_log_error},
                 {"rms_db", file.rms_db},
                 {"rms_deg", file.rms_deg},
                 {"iterations", file.iterations},
                 {"output", out_file}};
  if (!file.std.empty()) {
    nlohmann::json sd = nlohmann::json::object();
    for (const auto& [name, value] : file.std) sd[name] = value;
    out.summary["std"] = sd;
  }
  if (!fit_message.empty()) out.summary["fit_message"] = fit_message;
  std::ostringstream human;
  human << "frfkit " << source.command << ": " << match::to_string(c.model) << " by "
        << flags.method
        << (file.iterations > 0 ? " (" + std::to_string(file.iterations) + " iterations)" : "")
        << ", rms " << num(file.rms_db) << " dB / " << num(file.rms_deg) << " deg in "
        << num(file.band_lo_hz) << "-" << num(file.band_hi_hz) << " Hz -> "
        << (out_file == "-" ? "stdout" : out_file) << "\n"
        << "  matched: " << start.message << "\n";
  if (!fit_message.empty()) human << "  fit: " << fit_message << "\n";
  human << lines.str();
  for (const auto& w : feat.warnings) human << "  warning: " << w << "\n";
  out.human = human.str();
  return out;
}

}  // namespace frfkit::cli
