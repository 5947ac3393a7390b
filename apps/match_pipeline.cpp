// SPDX-License-Identifier: GPL-3.0-or-later
#include "match_pipeline.hpp"

#include <cmath>
#include <cstddef>
#include <sstream>
#include <tuple>

#include "common/finite_or_null.hpp"
#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/metadata.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match/model_choice.hpp"
#include "match/pipeline.hpp"
#include "match/sha256.hpp"

namespace frfkit::cli {
namespace {

void parse_extras(const std::string& text, match::MatchOptions& o) {
  if (text.empty()) return;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = text.find(',', from);
    const std::string item =
        text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    if (item == "delay") {
      o.delay = true;
    } else if (item == "friction") {
      o.friction = true;
    } else {
      throw frf::InputError("", 0, "--extras",
                            "unknown extra '" + item + "' (expected delay, friction or both)");
    }
    if (comma == std::string::npos) return;
    from = comma + 1;
  }
}

/// The flags as library options (the band left to match_and_write, which needs the FRF).
match::MatchOptions choose(const MatchFlags& f) {
  match::MatchOptions c;
  const auto model = match::model_type_from_string(f.model);
  if (!model && f.model != "auto") {
    throw frf::InputError(
        "", 0, "--model",
        "unknown inverse model '" + f.model + "' (expected two_mass, three_mass or auto)");
  }
  c.model = model.value_or(match::ModelType::two_mass);
  if (!f.strategy.empty()) {
    const auto s = match::strategy_from_string(f.strategy);
    if (!s) {
      throw frf::InputError("", 0, "--strategy",
                            "unknown strategy '" + f.strategy +
                                "' (expected lowest_pair, terminal_pair or highest_pair)");
    }
    if (f.model == "three_mass") {
      throw frf::InputError("", 0, "--strategy",
                            "applies to --model two_mass or auto only (three_mass uses the two "
                            "lowest pairs)");
    }
    c.strategy = *s;
  }
  const auto method = match::match_method_from_string(f.method);
  if (!method) {
    throw frf::InputError(
        "", 0, "--method",
        "unknown method '" + f.method + "' (expected closed_form, appendix_e, ceres or nlopt)");
  }
  c.method = *method;
  parse_extras(f.extras, c);
  c.min_coherence = f.min_coherence;
  c.validate();
  if (!(f.target_error >= 0.0 && std::isfinite(f.target_error))) {
    throw frf::InputError("", 0, "--target-error",
                          "must be a positive angle [rad], got " + frf::num(f.target_error));
  }
  return c;
}

/// The human lines of the prediction, the selection and the target.
std::string tracking_text(const match::ModelChoice& mc, const frf::ModelFile& file) {
  std::ostringstream h;
  const frf::PredictedTracking& t = file.tracking;
  if (t.model.empty()) return "  " + mc.message + "\n";
  h << "  predicted tracking on the default move (k_p " << frf::num(file.k_p) << ", k_v "
    << frf::num(file.k_v) << ", T_i " << frf::num(file.T_i) << "; " << mc.message
    << "): max angle error p50 " << error_text(t.p50) << ", p95 " << error_text(t.p95) << " rad ("
    << error_text(t.nominal) << " on the reference itself)\n";
  if (!file.selection.empty()) {
    h << "  chosen by the smallest predicted p95:";
    for (const frf::PredictedTracking& c : file.selection) {
      h << " " << c.model << " " << c.method << " "
        << (c.status == "ok" ? error_text(c.p95) : c.status) << (c.chosen ? " (chosen)" : "")
        << ";";
    }
    h << "\n";
  }
  if (file.target_error_rad > 0.0) {
    h << "  target p95 " << frf::num(file.target_error_rad) << " rad: ";
    if (std::isnan(file.record_factor)) {
      h << "not reachable by more data (the inverse's own error on the reference is above it)\n";
    } else {
      h << "a record " << frf::num(file.record_factor) << "x as long\n";
    }
  }
  return h.str();
}

nlohmann::json tracking_json(const frf::ModelFile& file) {
  const frf::PredictedTracking& t = file.tracking;
  const auto value = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  nlohmann::json j = {{"reference", file.reference_model + " " + file.reference_method},
                      {"nominal", value(t.nominal)},
                      {"p5", value(t.p5)},
                      {"p50", value(t.p50)},
                      {"p95", value(t.p95)}};
  if (file.target_error_rad > 0.0) {
    j["target_error_rad"] = file.target_error_rad;
    j["record_factor"] = value(file.record_factor);
  }
  return j;
}

Outcome failure(const MatchSource& source, const match::MatchOptions& c, match::MatchStatus status,
                const std::string& message) {
  Outcome out;
  out.exit_code = kExitNumerical;
  out.summary = {{"command", source.command},
                 {"status", std::string(match::to_string(status))},
                 {"message", message},
                 {"model", std::string(match::to_string(c.model))},
                 {"method", std::string(match::to_string(c.method))}};
  out.human = "frfkit " + source.command + ": " + std::string(match::to_string(status)) + ": " +
              message + "; nothing written\n";
  return out;
}

/// The summary and the human text of an ok match `r` written as `file` to `out_file`.
Outcome success(const MatchSource& source, const match::ModelChoice& mc, const frf::ModelFile& file,
                const std::string& out_file) {
  const match::Candidate& chosen = mc.candidates[mc.chosen];
  const match::MatchOptions& c = chosen.options;
  const match::MatchOutcome& r = chosen.outcome;
  const std::string method(match::to_string(c.method));
  const frf::Features& feat = r.features;
  const std::string& fit_message = r.fit_message;
  Outcome out;
  nlohmann::json params = nlohmann::json::object();
  std::ostringstream lines;
  for (const auto& [name, value] : file.parameters) {
    params[name] = value;
    lines << "  " << name << " " << frf::num(value);
    for (const auto& [sname, sd] : file.std) {
      if (sname == name) lines << " ± " << frf::num(sd);
    }
    lines << "\n";
  }
  out.summary = {{"command", source.command},
                 {"status", "ok"},
                 {"message", r.message},
                 {"model", std::string(match::to_string(c.model))},
                 {"method", method},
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
  if (!file.tracking.model.empty()) out.summary["tracking"] = tracking_json(file);
  std::ostringstream human;
  human << "frfkit " << source.command << ": " << match::to_string(c.model) << " by " << method
        << (file.iterations > 0 ? " (" + std::to_string(file.iterations) + " iterations)" : "")
        << ", rms " << frf::num(file.rms_db) << " dB / " << frf::num(file.rms_deg) << " deg in "
        << frf::num(file.band_lo_hz) << "-" << frf::num(file.band_hi_hz) << " Hz -> "
        << (out_file == "-" ? "stdout" : out_file) << "\n"
        << "  matched: " << r.message << "\n";
  if (!fit_message.empty()) human << "  fit: " << fit_message << "\n";
  human << lines.str() << tracking_text(mc, file);
  for (const auto& w : feat.warnings) human << "  warning: " << w << "\n";
  out.human = human.str();
  return out;
}

}  // namespace

void add_match_options(CLI::App& app, MatchFlags& flags) {
  app.add_option("--model", flags.model,
                 "Inverse model: two_mass, three_mass, or auto (the closed form or the fit of "
                 "either, whichever predicts the smallest p95 tracking error, docs/MATH.md §14)")
      ->capture_default_str();
  app.add_option("--strategy", flags.strategy,
                 "Pair a two_mass model is matched to: lowest_pair (default), terminal_pair, "
                 "highest_pair");
  app.add_option("--method", flags.method,
                 "closed_form, appendix_e (the thesis's), ceres or nlopt (full-FRF fit from the "
                 "closed form)")
      ->capture_default_str();
  app.add_option("--band", flags.band,
                 "Band LO:HI [Hz] of features and fit (default: where the estimate's relative std "
                 "is at most 0.1, docs/MATH.md §7.1)");
  app.add_option("--extras", flags.extras, "Also fit delay, friction or both (delay,friction)");
  app.add_flag("--keep-poor", flags.keep_poor,
               "Write a poor_fit model anyway, marked fit.status poor_fit, for inspection (exit "
               "1 still)");
  app.add_option("--target-error", flags.target_error,
                 "Also say how much longer a record would bring the predicted p95 max angle "
                 "error to RAD (docs/MATH.md §14)");
  app.add_option("--min-coherence", flags.min_coherence,
                 "Lines below it are not used for the features")
      ->capture_default_str();
}

void validate(const MatchFlags& flags) { static_cast<void>(choose(flags)); }

MatchedModel match_model(const frf::Frf& frf, const MatchFlags& flags, const MatchSource& source) {
  match::MatchOptions options = choose(flags);
  std::tie(options.band_lo_hz, options.band_hi_hz) = frf::parse_band_option(flags.band, frf);
  match::ChoiceOptions choice;
  choice.automatic = flags.model == "auto";
  choice.target_error_rad = flags.target_error;
  MatchedModel m{match::choose_model(frf, options, choice), std::nullopt};
  const match::MatchOutcome& r = m.choice.candidates[m.choice.chosen].outcome;
  const bool keep = r.status == match::MatchStatus::poor_fit && flags.keep_poor;
  if (r.status != match::MatchStatus::ok && !keep) return m;
  frf::ModelFile file = match::model_file(m.choice, choice);
  file.source_file = source.file;
  if (!source.file.empty()) file.source_sha256 = match::sha256_file(source.file);
  file.frf_unit = frf::find_meta(frf.metadata, "frf_unit").value_or("");
  file.generator = "frfkit " FRFKIT_VERSION;
  if (keep) file.status = "poor_fit";
  m.file = std::move(file);
  return m;
}

Outcome match_and_write(const frf::Frf& frf, const MatchFlags& flags, const MatchSource& source,
                        const std::string& out_file) {
  const MatchedModel m = match_model(frf, flags, source);
  const match::Candidate& chosen = m.choice.candidates[m.choice.chosen];
  const match::MatchOutcome& r = chosen.outcome;
  if (!m.file) return failure(source, chosen.options, r.status, r.message);
  frf::write_model_file(out_file, *m.file);
  if (r.status == match::MatchStatus::ok) return success(source, m.choice, *m.file, out_file);
  Outcome out = failure(source, chosen.options, r.status, r.message);
  out.summary["output"] = out_file;
  out.human = "frfkit " + source.command + ": poor_fit: " + r.message +
              "; written for inspection only (fit.status poor_fit) to " + out_file + "\n";
  return out;
}

}  // namespace frfkit::cli
