// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit reproduce-thesis`: Tables 4.1–4.3 of the thesis on the bundled plants, frfkit's
// numbers beside the thesis's (docs/FORMATS.md §5; docs/MATH.md §11, §13).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "frf/error.hpp"
#include "frf/exact_frf.hpp"
#include "frf/features.hpp"
#include "frf/model_file.hpp"
#include "frf/state_space.hpp"
#include "match/closed_form.hpp"
#include "match/validate.hpp"
#include "match/validation_file.hpp"

namespace frfkit::cli {
namespace {

// How a row's inverse model is made.
enum class Inverse {
  none,          // PID only
  own,           // the plant's own parameters (a matched model)
  two_lowest,    // match_two_mass(lowest_pair) on the exact motor FRF's features
  two_terminal,  // … terminal_pair
  two_highest,   // … highest_pair
  three,         // match_three_mass on the exact motor FRF's features
};

struct RowSpec {
  const char* table;  // "4.1" or "4.3"
  const char* plant_type;
  const char* plant_file;  // in datasets/plants/
  const char* controller;
  Inverse inverse;
  match::ffw::CompensationMode compensation;
  const char* thesis;  // the thesis's max angle / speed error
  const char* note;    // why frfkit's numbers differ
};

using match::ffw::CompensationMode;
constexpr CompensationMode kNone = CompensationMode::none;
constexpr CompensationMode kAngle = CompensationMode::angle;

// docs/MATH.md §14. Multi-mass: the thesis's chains cannot be rebuilt (unstated tip inertia), the
// closest chain is Appendix D's lumped link; FEM: frfkit's beam_fem presets stand in for the
// thesis's ADAMS model.
const std::vector<RowSpec> kRows = {
    {"4.1", "2-mass", "thesis_fig_2_7", "PID only", Inverse::none, kNone, "0.020 / 0.080",
     "Fig 2.7's set (k_g 5) is softer than the thesis's PID row; its 0.020 matches App B k_g 32"},
    {"4.1", "2-mass", "thesis_appendix_b_kg32", "PID only", Inverse::none, kNone, "0.020 / 0.080",
     "angle matches (docs/MATH.md §11); the thesis's speed error reproduces on no set"},
    {"4.1", "3-mass", "thesis_fig_2_10", "PID only", Inverse::none, kNone, "0.110 / 0.360",
     "Fig 2.10's set (k_g 5, k_l 5) is softer; the thesis's row fits App C (next row)"},
    {"4.1", "3-mass", "thesis_appendix_c_kg32", "PID only", Inverse::none, kNone, "0.110 / 0.360",
     "App C k_g 32 k_l 20 is the closest stiff set (docs/MATH.md §11)"},
    {"4.1", "multi-mass", "thesis_appendix_d_n5", "PID only", Inverse::none, kNone,
     "0.090 / 0.290-0.300", "closest chain (App D lumped link, n 5): tip load not stated"},
    {"4.1", "multi-mass", "thesis_appendix_d_n15", "PID only", Inverse::none, kNone,
     "0.090 / 0.290-0.300", "closest chain (App D lumped link, n 15): tip load not stated"},
    {"4.1", "FEM", "beam_fem_one_resonance", "PID only", Inverse::none, kNone, "0.110 / 0.31-0.36",
     "frfkit's FEM preset, not the thesis's ADAMS beam (docs/MATH.md §5)"},
    {"4.1", "FEM", "beam_fem_two_resonances", "PID only", Inverse::none, kNone, "0.110 / 0.31-0.36",
     "frfkit's FEM preset, not the thesis's ADAMS beam (docs/MATH.md §5)"},
    {"4.1", "2-mass", "thesis_fig_2_7", "2-mass inverse", Inverse::own, kNone, "0.004 / 0.008",
     "model = plant: the thesis variant's error is its smoothing filter alone"},
    {"4.1", "3-mass", "thesis_fig_2_10", "2-mass inverse", Inverse::two_lowest, kNone,
     "0.006 / 0.026",
     "Fig 2.10's soft set; the thesis's row fits a stiffer one like its PID row (docs/MATH.md "
     "§11)"},
    {"4.1", "multi-mass", "thesis_appendix_d_n5", "2-mass inverse", Inverse::two_lowest, kNone,
     "0.003-0.004 / 0.007-0.012", "closest chain n 5, lowest pair of its exact FRF"},
    {"4.1", "multi-mass", "thesis_appendix_d_n15", "2-mass inverse", Inverse::two_lowest, kNone,
     "0.003-0.004 / 0.007-0.012", "closest chain n 15, lowest pair of its exact FRF"},
    {"4.1", "FEM", "beam_fem_one_resonance", "2-mass inverse", Inverse::two_lowest, kNone,
     "0.004-0.006 / 0.030-0.035", "frfkit FEM preset, lowest pair of its exact FRF"},
    {"4.1", "FEM", "beam_fem_one_resonance", "2-mass inverse, angle comp.", Inverse::two_lowest,
     kAngle, "0.003 / -", "§3.6 compensation fitted on a calibration run (docs/MATH.md §12)"},
    {"4.1", "FEM", "beam_fem_two_resonances", "2-mass inverse", Inverse::two_lowest, kNone,
     "0.004-0.006 / 0.030-0.035", "frfkit FEM preset, lowest pair of its exact FRF"},
    {"4.1", "FEM", "beam_fem_two_resonances", "2-mass inverse, angle comp.", Inverse::two_lowest,
     kAngle, "0.003 / -", "§3.6 compensation fitted on a calibration run (docs/MATH.md §12)"},
    {"4.1", "3-mass", "thesis_fig_2_10", "3-mass inverse", Inverse::own, kNone, "0.004 / 0.007",
     "model = plant: the thesis variant's error is its smoothing filter alone"},
    {"4.1", "multi-mass", "thesis_appendix_d_n5", "3-mass inverse", Inverse::three, kNone,
     "0.004 / 0.010", "closest chain n 5, two lowest pairs of its exact FRF"},
    {"4.1", "multi-mass", "thesis_appendix_d_n15", "3-mass inverse", Inverse::three, kNone,
     "0.004 / 0.010", "closest chain n 15, two lowest pairs of its exact FRF"},
    {"4.1", "FEM", "beam_fem_two_resonances", "3-mass inverse", Inverse::three, kNone,
     "0.006 / 0.034", "frfkit FEM preset, two lowest pairs of its exact FRF"},
    {"4.1", "FEM", "beam_fem_two_resonances", "3-mass inverse, angle comp.", Inverse::three, kAngle,
     "0.003 / -", "§3.6 compensation fitted on a calibration run (docs/MATH.md §12)"},
    {"4.3", "3-mass", "thesis_fig_2_10", "2-mass inverse, lowest pair", Inverse::two_lowest, kNone,
     "0.006 / 0.026", "exact FRF's lowest pair"},
    {"4.3", "3-mass", "thesis_fig_2_10", "2-mass inverse, terminal pair", Inverse::two_terminal,
     kNone, "0.007 / 0.028", "exact FRF's terminal pair"},
    {"4.3", "3-mass", "thesis_fig_2_10", "2-mass inverse, highest pair", Inverse::two_highest,
     kNone, "0.070 / 0.250", "exact FRF's highest pair"},
    {"4.3", "3-mass", "thesis_appendix_c_kg32", "2-mass inverse, lowest pair", Inverse::two_lowest,
     kNone, "0.006 / 0.026",
     "the stiffer App C set the PID rows fit (docs/MATH.md §11), lowest pair"},
    {"4.3", "3-mass", "thesis_appendix_c_kg32", "2-mass inverse, terminal pair",
     Inverse::two_terminal, kNone, "0.007 / 0.028", "App C k_g 32 k_l 20, terminal pair"},
    {"4.3", "3-mass", "thesis_appendix_c_kg32", "2-mass inverse, highest pair",
     Inverse::two_highest, kNone, "0.070 / 0.250", "App C k_g 32 k_l 20, highest pair"},
};

// The plant's exact motor FRF, acc_m / τ_m, 0.05–50 Hz on 1500 log-spaced lines, and its
// features (docs/MATH.md §7).
frf::Features exact_features(const frf::StateSpace& plant) {
  return frf::extract_features(
      frf::exact_frf(plant, {.f0_hz = 0.05, .f1_hz = 50.0, .points = 1500}), {});
}

// The row's inverse model, and what it was matched from.
std::optional<match::InverseModel> inverse_of(const RowSpec& row, const frf::PlantModel& plant,
                                              std::string& source) {
  const frf::Chain& c = plant.chain;
  switch (row.inverse) {
    case Inverse::none:
      source = "-";
      return std::nullopt;
    case Inverse::own:
      source = "plant's own parameters";
      if (plant.model == "two_mass") {
        return match::TwoMassParams{c.inertias[0], c.inertias[1], c.stiffnesses[0], c.dampings[0]};
      }
      return match::ThreeMassParams{c.inertias[0],    c.inertias[1],    c.inertias[2],
                                    c.stiffnesses[0], c.stiffnesses[1], c.dampings[0],
                                    c.dampings[1]};
    case Inverse::three: {
      source = "match_three_mass, exact FRF";
      const match::ThreeMassMatch m = match::match_three_mass(exact_features(plant.system));
      if (m.status != match::MatchStatus::ok) throw std::runtime_error(m.message);
      return m.params;
    }
    default: {
      const match::Strategy s = row.inverse == Inverse::two_lowest ? match::Strategy::lowest_pair
                                : row.inverse == Inverse::two_terminal
                                    ? match::Strategy::terminal_pair
                                    : match::Strategy::highest_pair;
      source = "match_two_mass " + std::string(match::to_string(s)) + ", exact FRF";
      const match::TwoMassMatch m = match::match_two_mass(exact_features(plant.system), s);
      if (m.status != match::MatchStatus::ok) throw std::runtime_error(m.message);
      return m.params;
    }
  }
}

struct Row {
  const RowSpec* spec;
  std::string source;
  std::string extra;                                           // what the run had to change
  match::ffw::ValidationResult thesis_variant, exact_variant;  // PID only: both the same run
};

// A run; a feed-forward that needs more continuous derivatives than the thesis's move has
// (the thesis variant's filtered compensation) is rerun on the least smoother move it runs on:
// extra_smoothing counts up from the options' own while match::ffw::Feedforward refuses the move
// ("extra_smoothing"); TrajectoryOptions::validate ends the count at its largest.
match::ffw::ValidationResult run(const frf::StateSpace& plant,
                                 const std::optional<match::InverseModel>& inverse,
                                 match::ffw::ValidationOptions o, std::string& extra) {
  std::string first_reason;
  for (;;) {
    o.trajectory.validate();
    try {
      match::ffw::ValidationResult r = match::ffw::validate_tracking(plant, inverse, o);
      if (!first_reason.empty()) {
        extra = "; " + std::string(match::ffw::to_string(o.feedforward)) +
                " ff on extra_smoothing " + std::to_string(o.trajectory.extra_smoothing) + " (" +
                first_reason + ")";
      }
      return r;
    } catch (const frf::InputError& e) {
      if (e.field() != "extra_smoothing") throw;
      if (first_reason.empty()) first_reason = e.reason();
      ++o.trajectory.extra_smoothing;
    }
  }
}

std::string cell(const match::ffw::ValidationResult& r) {
  if (r.status != match::ffw::ValidationStatus::ok) return "unstable";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f / %.4f", r.max_error.angle_rad, r.max_error.speed_rad_s);
  return buf;
}

nlohmann::json errors(const match::ffw::ValidationResult& r) {
  if (r.status != match::ffw::ValidationStatus::ok)
    return {{"status", "unstable"}, {"reason", r.reason}};
  return {{"status", "ok"},
          {"angle_rad", r.max_error.angle_rad},
          {"speed_rad_s", r.max_error.speed_rad_s}};
}

void print(std::ostringstream& out, const Row& row) {
  const RowSpec& s = *row.spec;
  char line[512];
  std::snprintf(line, sizeof line, "  %-10s %-24s %-29s %-26s %-18s %-18s\n", s.plant_type,
                s.plant_file, s.controller, s.thesis, cell(row.thesis_variant).c_str(),
                s.inverse == Inverse::none ? "(same)" : cell(row.exact_variant).c_str());
  out << line << "      note: " << s.note << "; inverse: " << row.source << row.extra << "\n";
}

void header(std::ostringstream& out) {
  char line[512];
  std::snprintf(line, sizeof line, "  %-10s %-24s %-29s %-26s %-18s %-18s\n", "plant", "file",
                "controller", "thesis (rad / rad/s)", "frfkit thesis ff", "frfkit exact ff");
  out << line;
}

Outcome reproduce(double fs) {
  if (!(fs > 0.0 && std::isfinite(fs))) {
    throw frf::InputError("", 0, "--fs",
                          "must be positive and finite, got " + frf::format_double(fs));
  }
  const std::string dir = datasets_dir() + "/plants/";
  std::vector<Row> rows;
  for (const RowSpec& spec : kRows) {
    const frf::PlantModel plant = frf::read_plant_model(dir + spec.plant_file + ".json");
    Row row{&spec, "", "", {}, {}};
    const std::optional<match::InverseModel> inverse = inverse_of(spec, plant, row.source);
    match::ffw::ValidationOptions o;
    o.servo.gains = match::ffw::thesis_gains(plant.model);
    o.servo.sample_rate_hz = fs;
    o.compensation = spec.compensation;
    o.feedforward =
        inverse ? match::ffw::FeedforwardKind::thesis : match::ffw::FeedforwardKind::none;
    row.thesis_variant = run(plant.system, inverse, o, row.extra);
    if (inverse) {
      o.feedforward = match::ffw::FeedforwardKind::exact;
      row.exact_variant = run(plant.system, inverse, o, row.extra);
    } else {
      row.exact_variant = row.thesis_variant;
    }
    rows.push_back(std::move(row));
  }

  std::ostringstream human;
  human
      << "frfkit reproduce-thesis: max link angle / speed error over the thesis's move (6 s), "
         "servo sampled at "
      << frf::format_double(fs)
      << " Hz, thesis gains by plant type; 'thesis ff' is the thesis's smoothed feed-forward "
         "(docs/MATH.md §11), 'exact ff' frfkit's (docs/MATH.md §9)\n\nTable 4.1 (by controller)\n";
  header(human);
  for (const Row& r : rows) {
    if (std::string(r.spec->table) == "4.1") print(human, r);
  }
  human << "\nTable 4.2 (Table 4.1 by plant type; thesis, frfkit thesis ff, frfkit exact ff)\n";
  for (const char* type : {"2-mass", "3-mass", "multi-mass", "FEM"}) {
    for (const Row& r : rows) {
      if (std::string(r.spec->table) == "4.1" && std::string(r.spec->plant_type) == type) {
        human << "  " << r.spec->plant_type << ": " << r.spec->controller << " ("
              << r.spec->plant_file << "): thesis " << r.spec->thesis << ", frfkit thesis ff "
              << cell(r.thesis_variant) << ", exact ff "
              << (r.spec->inverse == Inverse::none ? "(same)" : cell(r.exact_variant)) << "\n";
      }
    }
  }
  human << "\nTable 4.3 (3-mass plant, 2-mass inverse, matching strategy)\n";
  header(human);
  for (const Row& r : rows) {
    if (std::string(r.spec->table) == "4.3") print(human, r);
  }

  Outcome out;
  nlohmann::json list = nlohmann::json::array();
  for (const Row& r : rows) {
    const RowSpec& s = *r.spec;
    list.push_back({{"table", s.table},
                    {"plant_type", s.plant_type},
                    {"plant", s.plant_file},
                    {"controller", s.controller},
                    {"compensation", std::string(match::ffw::to_string(s.compensation))},
                    {"inverse_from", r.source},
                    {"thesis", s.thesis},
                    {"frfkit_thesis_ff", errors(r.thesis_variant)},
                    {"frfkit_exact_ff", errors(r.exact_variant)},
                    {"note", std::string(s.note) + r.extra}});
  }
  out.summary = {
      {"command", "reproduce-thesis"}, {"sample_rate_hz", fs}, {"rows", list}, {"status", "ok"}};
  out.human = human.str();
  return out;
}

}  // namespace

Command add_reproduce_thesis(CLI::App& root) {
  auto fs = std::make_shared<double>(1000.0);
  CLI::App* app = root.add_subcommand(
      "reproduce-thesis", "Tables 4.1-4.3 of the thesis, frfkit's numbers beside the thesis's");
  app->add_option("--fs", *fs, "Servo rate [Hz]")->capture_default_str();
  auto json = add_json_flag(*app);
  return {app, [fs] { return reproduce(*fs); }, json};
}

}  // namespace frfkit::cli
