// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit demo [--out DIR]`: the main job end to end on the bundled log of the thesis's
// three-mass plant (Fig 2.10): estimate → features → match two_mass (lowest pair) and
// three_mass → closed-loop tracking with each inverse on the true plant, beside PID only and
// the true plant's own inverse (docs/FORMATS.md §5; docs/MATH.md §6–§9). Each step is the
// library call the single subcommands make; here they are chained and compared with the truth.
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "cli.hpp"
#include "estimate.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/model_file.hpp"
#include "frf/modes.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match/pipeline.hpp"
#include "match/sha256.hpp"
#include "match/validate.hpp"
#include "match/validation_file.hpp"

namespace frfkit::cli {
namespace {

constexpr const char* kLog = "logs/thesis_fig_2_10_chirp_foh_40db.csv";
constexpr const char* kPlant = "plants/thesis_fig_2_10.json";
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Eigen::Index kAccMRow = 2;  // frf::kChainOutputs: pos_m, vel_m, acc_m, pos_l

/// printf-style formatting of one value.
template <typename... Args>
std::string format(const char* spec, Args... args) {
  std::array<char, 64> buffer{};
  std::snprintf(buffer.data(), buffer.size(), spec, args...);
  return buffer.data();
}

/// `text` padded with spaces to `width` characters (UTF-8 code points, so "±" counts once).
std::string pad(const std::string& text, std::size_t width) {
  const auto chars = static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
  return chars >= width ? text : text + std::string(width - chars, ' ');
}

std::string relative_error(double value, double truth) {
  return format("%+.2f %%", 100.0 * (value - truth) / truth);
}

/// One matched inverse model: what was asked, what came out, where it was written.
struct Matched {
  std::string label;
  match::MatchOptions options;
  match::MatchOutcome outcome;
  /// The true value of each parameter (named_parameters order), where the plant has one.
  std::vector<std::optional<double>> truth;
  std::string file;
};

/// One closed-loop run with the file its result went to.
struct Tracking {
  std::string label;
  std::optional<match::InverseModel> inverse;
  match::ffw::ValidationResult result;
  std::string file;
};

/// Creates `dir` (and its parents) unless it is a folder already. Throws InputError("--out").
void make_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw frf::InputError("", 0, "--out",
                          "cannot make the folder " + dir + (ec ? ": " + ec.message() : ""));
  }
}

/// The pairs found beside the plant's zeros and poles, interlaced z1 p1 z2 p2 ….
void print_pairs(std::ostringstream& out, nlohmann::json& summary, const frf::Features& feat,
                 const std::vector<frf::Mode>& zeros, const std::vector<frf::Mode>& poles) {
  out << "  pairs              found (Hz, zeta)       true (Hz, zeta)        error\n";
  nlohmann::json rows = nlohmann::json::array();
  const auto row = [&](const std::string& name, const frf::Section& s, const frf::Mode* t) {
    out << "    " << format("%-16s %9.4f  %7.4f", name.c_str(), s.freq_hz, s.zeta);
    nlohmann::json j{{"name", name}, {"freq_hz", s.freq_hz}, {"zeta", s.zeta}};
    if (t != nullptr) {
      const double f = t->omega_rad_s / kTwoPi;
      out << format("     %9.4f  %7.4f", f, t->zeta) << "      " << relative_error(s.freq_hz, f);
      j["true_freq_hz"] = f;
      j["true_zeta"] = t->zeta;
    }
    out << "\n";
    rows.push_back(j);
  };
  const std::size_t n_pairs = std::min(feat.anti_resonances.size(), feat.resonances.size());
  for (std::size_t i = 0; i < n_pairs; ++i) {
    const std::string n = std::to_string(i + 1);
    row("anti-resonance " + n, feat.anti_resonances[i], i < zeros.size() ? &zeros[i] : nullptr);
    row("resonance " + n, feat.resonances[i], i < poles.size() ? &poles[i] : nullptr);
  }
  summary["pairs"] = rows;
}

/// A matched model's parameters with their std beside the truth.
void print_model(std::ostringstream& out, nlohmann::json& summary, const Matched& m) {
  const match::MatchOutcome& r = m.outcome;
  nlohmann::json j{{"status", std::string(match::to_string(r.status))}, {"file", m.file}};
  out << "  " << m.label << ": ";
  if (r.status != match::MatchStatus::ok) {
    out << match::to_string(r.status) << ": " << r.message << "\n";
    summary["models"].push_back(j);
    return;
  }
  out << to_string(m.options.method) << " fit, rms " << format("%.3f", r.fit.rms_db) << " dB / "
      << format("%.3f", r.fit.rms_deg) << " deg in " << format("%.3g", r.fit.band_lo_hz) << "-"
      << format("%.3g", r.fit.band_hi_hz) << " Hz\n";
  const auto found = match::named_parameters(r.fit.model);
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& [name, value] = found[i];
    nlohmann::json p{{"name", name}, {"value", value}};
    std::string sd = r.strategy_fit ? "(closed form)" : "";
    for (const auto& [sname, s] : r.fit.std) {
      if (sname == name) {
        sd = format("± %.2g", s);
        p["std"] = s;
      }
    }
    out << "    " << format("%-4s %11.5g ", name.c_str(), value) << pad(sd, 14);
    if (const std::optional<double> t = m.truth[i]) {
      out << format(" true %-11.5g", *t) << relative_error(value, *t);
      p["true"] = *t;
    } else {
      out << " true -";
    }
    out << "\n";
    params.push_back(p);
  }
  j["parameters"] = params;
  j["rms_db"] = r.fit.rms_db;
  j["rms_deg"] = r.fit.rms_deg;
  summary["models"].push_back(j);
}

void print_tracking(std::ostringstream& out, nlohmann::json& summary,
                    const std::vector<Tracking>& runs) {
  out << "  tracking the thesis's move, max error   angle [rad]   speed [rad/s]\n";
  const match::ffw::TrackingErrors& pid = runs.front().result.max_error;
  nlohmann::json rows = nlohmann::json::array();
  for (const Tracking& t : runs) {
    const match::ffw::ValidationResult& v = t.result;
    out << "    " << format("%-36s", t.label.c_str());
    nlohmann::json j{{"name", t.label},
                     {"status", std::string(match::ffw::to_string(v.status))},
                     {"file", t.file}};
    if (v.status != match::ffw::ValidationStatus::ok) {
      out << "unstable: " << v.reason << "\n";
      rows.push_back(j);
      continue;
    }
    out << format("%9.2e     %9.2e", v.max_error.angle_rad, v.max_error.speed_rad_s);
    j["max_angle_rad"] = v.max_error.angle_rad;
    j["max_speed_rad_s"] = v.max_error.speed_rad_s;
    if (t.inverse) {
      const double ratio = pid.angle_rad / v.max_error.angle_rad;
      out << format("   %.0f× less than PID only", ratio);
      j["times_less_than_pid"] = ratio;
    }
    out << "\n";
    rows.push_back(j);
  }
  summary["tracking"] = rows;
}

std::string in_folder(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

/// Where the demo reads its log and writes its files.
struct DemoFiles {
  std::string log;      ///< the bundled log, the model files' source
  std::string out_dir;  ///< the folder of every file written
};

/// The two_mass (lowest pair) and three_mass matches of `frf`, each written to
/// OUT/MODEL.json when ok. `truth` holds the plant's parameters, `lowest` the closed form of
/// its lowest pair: the two-mass truth, whose damping has no true value.
std::vector<Matched> match_models(const frf::Frf& frf, const match::InverseModel& truth,
                                  const match::TwoMassParams& lowest, const DemoFiles& files) {
  const std::string& log = files.log;
  const std::string& out_dir = files.out_dir;
  std::vector<Matched> models(2);
  models[0].label = "two_mass (lowest pair)";
  models[0].options.model = match::ModelType::two_mass;
  models[0].truth = {lowest.J_m, lowest.J_g, lowest.k_g, std::nullopt};
  models[1].label = "three_mass";
  models[1].options.model = match::ModelType::three_mass;
  for (const auto& nv : match::named_parameters(truth)) models[1].truth.emplace_back(nv.second);
  for (Matched& m : models) {
    m.outcome = match::match_frf(frf, m.options);
    if (m.outcome.status != match::MatchStatus::ok) continue;
    m.file = in_folder(out_dir, std::string(match::to_string(m.options.model)) + ".json");
    frf::ModelFile file = match::model_file(m.outcome, m.options);
    file.source_file = log;
    file.source_sha256 = match::sha256_file(log);
    file.generator = "frfkit " FRFKIT_VERSION;
    frf::write_model_file(m.file, file);
  }
  return models;
}

/// Closed-loop runs on the plant: PID only, the true plant's inverse, and each matched model's,
/// each result written to OUT/validation_NAME.json.
std::vector<Tracking> track(const frf::PlantModel& plant, const match::InverseModel& truth,
                            const std::vector<Matched>& models, const std::string& out_dir) {
  std::vector<Tracking> runs{
      {"PID only", std::nullopt, {}, in_folder(out_dir, "validation_pid.json")},
      {"true plant's inverse (three_mass)", truth, {}, in_folder(out_dir, "validation_true.json")}};
  for (const Matched& m : models) {
    if (m.outcome.status != match::MatchStatus::ok) continue;
    const std::string name(match::to_string(m.options.model));
    runs.push_back({"matched " + name + " inverse",
                    m.outcome.fit.model,
                    {},
                    in_folder(out_dir, "validation_" + name + ".json")});
  }
  match::ffw::ValidationOptions options;
  options.servo.gains = match::ffw::thesis_gains(plant.model);
  for (Tracking& t : runs) {
    options.feedforward =
        t.inverse ? match::ffw::FeedforwardKind::exact : match::ffw::FeedforwardKind::none;
    t.result = match::ffw::validate_tracking(plant.system, t.inverse, options);
    match::ffw::write_validation_result(
        t.file, {plant.model, match::ffw::inverse_name(t.inverse), options, t.result, {}, {}});
  }
  return runs;
}

/// The files written, by name, in the order made.
std::vector<std::string> written_files(const frf::Features& feat,
                                       const std::vector<Matched>& models,
                                       const std::vector<Tracking>& runs) {
  std::vector<std::string> written{"frf.csv"};
  if (feat.status == frf::Features::Status::ok) written.emplace_back("features.json");
  for (const Matched& m : models) {
    if (!m.file.empty()) written.push_back(std::filesystem::path(m.file).filename().string());
  }
  for (const Tracking& t : runs) {
    written.push_back(std::filesystem::path(t.file).filename().string());
  }
  return written;
}

/// What the demo found, as a table of pairs, models and runs against the truth.
struct DemoRun {
  std::string log, out_dir, estimator;
  frf::Frf frf;
  std::vector<frf::Mode> zeros, poles;
  std::vector<Matched> models;
  std::vector<Tracking> runs;
};

Outcome summarise(const DemoRun& d) {
  const frf::Features& feat = d.models[1].outcome.features;
  Outcome out;
  out.summary = {{"command", "demo"}, {"log", d.log}, {"out", d.out_dir}};
  std::ostringstream human;
  human << "frfkit demo: the thesis's three-mass plant (Fig 2.10), a 60 s chirp at 40 dB SNR, "
           "foh\n  log  datasets/"
        << kLog << "\n  FRF  " << d.estimator << ", " << d.frf.freq_hz.size() << " lines, "
        << format("%.3g", d.frf.freq_hz.front()) << "-" << format("%.3g", d.frf.freq_hz.back())
        << " Hz\n";
  print_pairs(human, out.summary, feat, d.zeros, d.poles);
  out.summary["models"] = nlohmann::json::array();
  for (const Matched& m : d.models) print_model(human, out.summary, m);
  print_tracking(human, out.summary, d.runs);
  const std::vector<std::string> written = written_files(feat, d.models, d.runs);
  human << "  written to " << d.out_dir << "/:\n   ";
  for (std::size_t i = 0; i < written.size(); ++i) {
    human << (i == 0 ? " " : i == 4 ? ",\n    " : ", ") << written[i];
  }
  human << "\n";
  out.summary["files"] = written;
  out.human = human.str();
  for (const Matched& m : d.models) {
    if (m.outcome.status != match::MatchStatus::ok) out.exit_code = kExitNumerical;
  }
  return out;
}

Outcome run_demo(const std::string& out_dir) {
  const std::string data = datasets_dir();
  DemoRun d;
  d.log = data + "/" + kLog;
  d.out_dir = out_dir;
  const frf::PlantModel plant = frf::read_plant_model(data + "/" + kPlant);
  const match::InverseModel truth = match::read_inverse_model(data + "/" + kPlant);
  make_folder(out_dir);

  EstimateFlags estimate;
  estimate.estimator = "lpm";
  d.estimator = estimate.estimator;
  d.frf = estimate_frf({d.log}, estimate).frf;
  frf::write_frf(in_folder(out_dir, "frf.csv"), d.frf);

  d.zeros = frf::zeros(plant.system, kAccMRow);
  d.poles = frf::poles(plant.system);
  if (d.zeros.empty() || d.poles.empty()) {
    throw frf::InputError(data + "/" + kPlant, 0, "model", "has no resonance to identify");
  }
  // The two-mass truth: the closed form of the plant's lowest pair (docs/FORMATS.md §8).
  const match::TwoMassParams lowest =
      match::closed_form_two_mass(
          {1.0 / plant.total_inertia, d.zeros[0].omega_rad_s, d.poles[0].omega_rad_s})
          .params;
  d.models = match_models(d.frf, truth, lowest, {.log = d.log, .out_dir = out_dir});
  const frf::Features& feat = d.models[1].outcome.features;
  if (feat.status == frf::Features::Status::ok) {
    frf::write_features(in_folder(out_dir, "features.json"), feat, d.frf);
  }
  d.runs = track(plant, truth, d.models, out_dir);
  return summarise(d);
}

}  // namespace

Command add_demo(CLI::App& root) {
  auto out_dir = std::make_shared<std::string>("frfkit-demo");
  CLI::App* app = root.add_subcommand(
      "demo",
      "The main job on bundled data: identify the thesis's three-mass plant from a chirp log, "
      "match two_mass and three_mass inverses, and track with them in closed loop");
  app->add_option("--out", *out_dir, "Folder for the FRF, features, models and validation results")
      ->capture_default_str();
  auto json = add_json_flag(*app);
  return {app, [out_dir] { return run_demo(*out_dir); }, json};
}

}  // namespace frfkit::cli
