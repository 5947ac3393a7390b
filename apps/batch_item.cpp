// SPDX-License-Identifier: GPL-3.0-or-later
#include "batch_item.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <numbers>
#include <string>

#include <CLI/CLI.hpp>

#include "estimate.hpp"
#include "frf/error.hpp"
#include "frf/model_file.hpp"
#include "frf/modes.hpp"
#include "frf/signal.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match_pipeline.hpp"

namespace frfkit::cli {
namespace {

/// identify's flags for one item: its options, then the model, method and strategy columns.
struct ItemFlags {
  EstimateFlags estimate;
  MatchFlags match;
};

ItemFlags item_flags(const Manifest& manifest, const ManifestItem& item) {
  ItemFlags f;
  CLI::App app("batch item");
  add_estimate_options(app, f.estimate);
  add_match_options(app, f.match);
  try {
    app.parse(item.options, false);
  } catch (const CLI::ParseError& e) {
    throw frf::InputError(manifest.path, item.line, "options", e.what());
  }
  for (const char* own : {"--model", "--method", "--strategy"}) {
    if (app.count(own) > 0) {
      throw frf::InputError(manifest.path, item.line, "options",
                            std::string(own) + " belongs in its own column");
    }
  }
  if (!match::model_type_from_string(item.model)) {
    throw frf::InputError(manifest.path, item.line, "model",
                          "'" + item.model + "': expected two_mass or three_mass");
  }
  f.match.model = item.model;
  f.match.strategy = item.strategy;
  f.match.method = item.method == "all" ? "ceres" : item.method;
  try {
    validate(f.match);
  } catch (const frf::InputError& e) {
    // A manifest column or an option: named as the manifest has it.
    const std::string field = e.field().rfind("--", 0) == 0 ? e.field().substr(2) : e.field();
    const bool column = field == "model" || field == "method" || field == "strategy";
    throw frf::InputError(manifest.path, item.line, column ? field : "options", e.reason());
  }
  return f;
}

/// The true plant's pairs below `top_hz` (what the FRF could show) as features.
frf::Features true_features(const frf::PlantModel& plant, double top_hz) {
  const auto acc_m = static_cast<Eigen::Index>(frf::Signal::acc_m);  // row of frf::kChainOutputs
  frf::Features f;
  f.status = frf::Features::Status::ok;
  f.dc_gain = 1.0 / plant.total_inertia;
  const auto sections = [&](const std::vector<frf::Mode>& modes) {
    std::vector<frf::Section> s;
    for (const frf::Mode& m : modes) {
      const double hz = m.omega_rad_s / (2.0 * std::numbers::pi);
      if (hz <= top_hz) s.push_back({m.omega_rad_s, hz, m.zeta, hz, 0.0, 0});
    }
    return s;
  };
  f.anti_resonances = sections(frf::zeros(plant.system, acc_m));
  f.resonances = sections(frf::poles(plant.system));
  return f;
}

/// What a row is scored against: the true plant's `model`, and the parameters that have a
/// true value.
struct Truth {
  std::string plant_model;
  std::map<std::string, double> values;
};

/// The plant's own parameters when it is of `type`, else the closed form of its true pairs
/// below `top_hz` without dampings (they have no true value).
Truth batch_truth(const std::string& path, match::ModelType type, match::Strategy strategy,
                  double top_hz) {
  const frf::PlantModel plant = frf::read_plant_model(path);
  Truth truth{plant.model, {}};
  if (plant.model == match::to_string(type)) {
    for (const auto& [name, v] : match::named_parameters(match::read_inverse_model(path))) {
      truth.values[name] = v;
    }
    return truth;
  }
  const frf::Features f = true_features(plant, top_hz);
  match::InverseModel m;
  if (type == match::ModelType::two_mass) {
    const match::TwoMassMatch c = match::match_two_mass(f, strategy);
    if (c.status != match::MatchStatus::ok) return truth;
    m = c.params;
  } else {
    const match::ThreeMassMatch c = match::match_three_mass(f);
    if (c.status != match::MatchStatus::ok) return truth;
    m = c.params;
  }
  for (const auto& [name, v] : match::named_parameters(m)) {
    if (name.rfind("d_", 0) != 0) truth.values[name] = v;
  }
  return truth;
}

void score(ResultRow& row, const frf::ModelFile& file, const std::map<std::string, double>& truth) {
  row.status = "ok";
  row.rms_log_error = file.rms_log_error;
  double worst = -1.0;
  for (const auto& [name, v] : file.parameters) {
    row.parameters[name] = v;
    const auto t = truth.find(name);
    if (t != truth.end()) worst = std::max(worst, std::abs(v / t->second - 1.0));
  }
  if (worst >= 0.0) row.max_param_rel_err = worst;
}

void fail(ResultRow& row, const std::string& reason) {
  row.status = "failed";
  row.reason = reason;
}

/// Fails the rows that have no outcome yet.
void fail_rest(std::vector<ResultRow>& rows, const std::string& reason) {
  for (ResultRow& r : rows) {
    if (r.status.empty()) fail(r, reason);
  }
}

std::vector<ResultRow> expanded_rows(const ManifestItem& item) {
  std::vector<ResultRow> rows;
  const std::vector<std::string> methods =
      item.method == "all" ? std::vector<std::string>{"closed_form", "appendix_e", "ceres", "nlopt"}
                           : std::vector<std::string>{item.method};
  for (const std::string& m : methods) {
    ResultRow r;
    r.item = item;
    r.item.method = m;
    rows.push_back(std::move(r));
  }
  return rows;
}

/// Matches each row's method on the item's FRF and scores it.
void match_rows(std::vector<ResultRow>& rows, const frf::Frf& frf, ItemFlags& flags,
                const Truth& truth, double estimate_seconds) {
  for (ResultRow& r : rows) {
    const auto t0 = std::chrono::steady_clock::now();
    flags.match.method = r.item.method;
    try {
      const MatchedModel m = match_model(frf, flags.match, {"batch", ""});  // no file: no hash
      const match::MatchOutcome& o = m.choice.candidates[m.choice.chosen].outcome;
      if (m.file && o.status == match::MatchStatus::ok) {
        score(r, *m.file, truth.values);
      } else {
        fail(r, std::string(match::to_string(o.status)) + ": " + o.message);
      }
    } catch (const frf::InputError& e) {
      fail(r, std::string("input: ") + e.what());
    }
    r.seconds = estimate_seconds +
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

}  // namespace

std::vector<ResultRow> run_batch_item(const Manifest& manifest, const ManifestItem& item) {
  std::vector<ResultRow> rows = expanded_rows(item);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    ItemFlags flags = item_flags(manifest, item);
    const std::string log = manifest.resolve(item.log);
    const EstimatedFrf est = estimate_frf({log}, flags.estimate);
    Truth truth;
    if (!item.true_plant.empty()) {
      // item_flags has checked both names.
      const auto type = match::model_type_from_string(item.model);
      const auto strategy =
          match::strategy_from_string(item.strategy.empty() ? "lowest_pair" : item.strategy);
      truth = batch_truth(manifest.resolve(item.true_plant), type.value(), strategy.value(),
                          est.frf.freq_hz.back());
    }
    for (ResultRow& r : rows) r.true_plant_model = truth.plant_model;
    match_rows(rows, est.frf, flags, truth,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const frf::InputError& e) {
    fail_rest(rows, std::string("input: ") + e.what());
  } catch (const std::exception& e) {
    fail_rest(rows, std::string("internal_error: ") + e.what());
  }
  for (ResultRow& r : rows) {
    if (r.seconds == 0.0) {
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  return rows;
}

}  // namespace frfkit::cli
