// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit validate`: closed-loop tracking of a plant with an inverse-model feed-forward
// (docs/FORMATS.md §5–§7; docs/MATH.md §9–§12).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/model_file.hpp"
#include "match/parameter_covariance.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/validate.hpp"
#include "match/validation_file.hpp"

namespace frfkit::cli {
namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct ValidateFlags {
  std::string plant, inverse, trajectory;
  std::string feedforward = "exact";
  bool feedforward_given = false;
  std::string compensation = "none";
  double k_p = kUnset, k_v = kUnset, T_i = kUnset;
  double fs = 1000.0;
  std::size_t uncertainty = 0;  ///< models drawn from the covariance
  bool uncertainty_given = false;
  std::uint64_t seed = 1;
  std::string series, out_file;
};

// The library's option names as the flags that set them.
std::string flag_of(const std::string& field) {
  static const std::map<std::string, std::string> flags{{"k_p", "--kp"},
                                                        {"k_v", "--kv"},
                                                        {"T_i", "--ti"},
                                                        {"sample_rate_hz", "--fs"},
                                                        {"compensation", "--compensation"},
                                                        {"draws", "--uncertainty"}};
  const auto it = flags.find(field);
  return it == flags.end() ? field : it->second;
}

std::string errors_line(const char* what, const match::ffw::TrackingErrors& e) {
  return std::string("  ") + what + ": angle " + frf::format_double(e.angle_rad) + " rad, speed " +
         frf::format_double(e.speed_rad_s) + " rad/s, acceleration " +
         frf::format_double(e.acceleration_rad_s2) + " rad/s²\n";
}

/// The flags as validation options for a plant of model type `plant_model` (the thesis's gains
/// unless given). Throws InputError naming the flag.
match::ffw::ValidationOptions validation_options(const ValidateFlags& f,
                                                 const std::string& plant_model, bool has_inverse) {
  using frf::InputError;
  match::ffw::ValidationOptions options;
  if (!has_inverse) {
    if (f.feedforward_given) {
      throw InputError("", 0, "--feedforward",
                       "needs an inverse model (--inverse none is PID only)");
    }
    options.feedforward = match::ffw::FeedforwardKind::none;
  } else {
    options.feedforward = *match::ffw::feedforward_kind_from_string(f.feedforward);
  }
  options.compensation = *match::ffw::compensation_mode_from_string(f.compensation);
  match::ffw::ServoGains& g = options.servo.gains;
  g = match::ffw::thesis_gains(plant_model);
  if (!std::isnan(f.k_p)) g.k_p = f.k_p;
  if (!std::isnan(f.k_v)) g.k_v = f.k_v;
  if (!std::isnan(f.T_i)) g.T_i = f.T_i;
  options.servo.sample_rate_hz = f.fs;
  if (!f.trajectory.empty()) options.trajectory = match::ffw::read_trajectory_file(f.trajectory);
  options.record = !f.series.empty();
  try {
    options.validate();
  } catch (const InputError& e) {
    throw InputError("", 0, flag_of(e.field()), e.reason());
  }
  return options;
}

std::string spread_line(const match::ffw::ValidationReport& report) {
  const match::ffw::TrackingSpread& s = report.spread;
  const double nominal = report.result.max_error.angle_rad;
  return "  uncertainty: max angle error p5 " + error_text(s.p5) + ", p50 " + error_text(s.p50) +
         ", p95 " + error_text(s.p95) + " rad over " + std::to_string(s.draws) +
         " inverses drawn from the covariance (seed " + std::to_string(report.draw->seed) + ", " +
         std::to_string(s.unstable) + " unstable); the nominal run is " +
         (s.holds(nominal) ? "inside" : "outside") + " p5-p95\n";
}

/// The draws of --uncertainty: the inverse model file's covariance, or an InputError naming the
/// flag or the file.
match::ParameterCovariance uncertainty_covariance(const ValidateFlags& f, bool has_inverse) {
  if (!has_inverse) {
    throw frf::InputError("", 0, "--uncertainty", "needs an inverse model (--inverse none)");
  }
  auto cov = match::read_parameter_covariance(f.inverse);
  if (!cov) {
    throw frf::InputError(f.inverse, 0, "covariance",
                          "missing: --uncertainty draws from it (a closed-form model has none; "
                          "match with --method ceres or nlopt)");
  }
  return *std::move(cov);
}

/// The summary and the human text of a run that `report` records.
Outcome summarise(const ValidateFlags& f, const match::ffw::ValidationReport& report,
                  bool has_inverse) {
  const match::ffw::ValidationResult& r = report.result;
  const match::ffw::ValidationOptions& options = report.options;
  const match::ffw::ServoGains& g = options.servo.gains;
  Outcome out;
  out.summary = nlohmann::json::parse(match::ffw::validation_result_json(report));
  out.summary["command"] = "validate";
  out.summary["samples"] = r.samples;
  out.summary["output"] = f.out_file;
  if (!f.series.empty()) out.summary["series"] = f.series;
  std::ostringstream human;
  human << "frfkit validate: " << report.plant << " plant, "
        << (has_inverse
                ? report.inverse + " inverse (" + std::string(to_string(options.feedforward)) +
                      " feed-forward, compensation " +
                      std::string(to_string(options.compensation)) + ")"
                : std::string("PID only"))
        << ", gains k_p " << frf::format_double(g.k_p) << " k_v " << frf::format_double(g.k_v)
        << " T_i " << frf::format_double(g.T_i) << ", " << frf::format_double(r.sample_rate_hz)
        << " Hz, " << frf::format_double(r.duration_s) << " s\n";
  if (r.status == match::ffw::ValidationStatus::ok) {
    human << errors_line("max error", r.max_error) << errors_line("rms error", r.rms_error);
    if (report.draw) human << spread_line(report);
  } else {
    human << "  unstable: " << r.reason << " (stopped after " << r.samples << " samples)\n";
    out.exit_code = kExitNumerical;
  }
  human << "  result -> " << (f.out_file == "-" ? "stdout" : f.out_file) << "\n";
  if (!f.series.empty()) human << "  series -> " << f.series << "\n";
  out.human = human.str();
  return out;
}

Outcome validate(const ValidateFlags& f, bool json) {
  check_output(f.out_file, json);
  if (f.series == "-") {
    throw frf::InputError("", 0, "--series", "needs a file (stdout is the summary)");
  }
  const frf::PlantModel plant = frf::read_plant_model(f.plant);
  const std::optional<match::InverseModel> inverse = match::ffw::read_validation_inverse(f.inverse);
  const match::ffw::ValidationOptions options =
      validation_options(f, plant.model, inverse.has_value());
  match::ffw::ValidationReport report{
      plant.model, match::ffw::inverse_name(inverse), options, {}, {}, {}};
  if (f.uncertainty_given) {
    const match::ParameterCovariance cov = uncertainty_covariance(f, inverse.has_value());
    report.draw = match::ffw::DrawOptions{.draws = f.uncertainty, .seed = f.seed};
    try {
      report.draw->validate();
    } catch (const frf::InputError& e) {
      throw frf::InputError("", 0, flag_of(e.field()), e.reason());
    }
    report.spread = match::ffw::tracking_spread(plant.system, *inverse, cov, options, *report.draw);
  }
  report.result = match::ffw::validate_tracking(plant.system, inverse, options);
  match::ffw::write_validation_result(f.out_file, report);
  if (!f.series.empty()) match::ffw::write_validation_series(f.series, report.result);
  return summarise(f, report, inverse.has_value());
}

}  // namespace

Command add_validate(CLI::App& root) {
  auto flags = std::make_shared<ValidateFlags>();
  CLI::App* app = root.add_subcommand(
      "validate", "Closed-loop tracking of a plant with an inverse-model feed-forward");
  app->add_option("--plant", flags->plant, "Plant model file (docs/FORMATS.md §4)")->required();
  app->add_option(
         "--inverse", flags->inverse,
         "Inverse model file (two_mass or three_mass, docs/FORMATS.md §4), or none (PID only)")
      ->required();
  app->add_option("--trajectory", flags->trajectory,
                  "Trajectory file (docs/FORMATS.md §7); default the thesis's move, 6 s");
  const CLI::Option* feedforward =
      app->add_option("--feedforward", flags->feedforward,
                      "exact (docs/MATH.md §9) or thesis (smoothed derivatives, §11)")
          ->check(CLI::IsMember({"exact", "thesis"}))
          ->capture_default_str();
  app->add_option("--compensation", flags->compensation,
                  "none, angle or angle_speed (docs/MATH.md §12)")
      ->check(CLI::IsMember({"none", "angle", "angle_speed"}))
      ->capture_default_str();
  app->add_option("--kp", flags->k_p,
                  "Position gain [1/s]; default 0.75 (two/three-mass plants), 0.3 (others)");
  app->add_option("--kv", flags->k_v,
                  "Velocity gain [N·m·s/rad]; default 1.5 (two/three-mass plants), 0.3 (others)");
  app->add_option("--ti", flags->T_i,
                  "Integrator reset time [s]; default 0.25 (two/three-mass plants), 3 (others)");
  app->add_option("--fs", flags->fs, "Servo rate [Hz]")->capture_default_str();
  app->add_option("--series", flags->series,
                  "Also write the run's time series (CSV: t, link/motor references and "
                  "measurements, torques)");
  CLI::Option* uncertainty = app->add_option(
      "--uncertainty", flags->uncertainty,
      "Also run N inverse models drawn from the model file's covariance (N >= 20) and report the "
      "p5, p50 and p95 of their max angle error (docs/MATH.md §14)");
  app->add_option("--seed", flags->seed, "Seed of the --uncertainty draws")
      ->needs(uncertainty)
      ->capture_default_str();
  add_output_option(*app, flags->out_file, "Output result (docs/FORMATS.md §6), - for stdout");
  auto json = add_json_flag(*app);
  return {app,
          [flags, json, feedforward, uncertainty] {
            flags->feedforward_given = feedforward->count() > 0;
            flags->uncertainty_given = uncertainty->count() > 0;
            return validate(*flags, *json);
          },
          json};
}

}  // namespace frfkit::cli
