// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/model_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/json_lines.hpp"
#include "frf/error.hpp"
#include "frf/plant_model.hpp"

namespace match {
namespace {

using nlohmann::ordered_json;

ordered_json array_of(const std::vector<double>& values) {
  ordered_json a = ordered_json::array();
  for (const double v : values) a.push_back(v);
  return a;
}

}  // namespace

InverseModel parse_inverse_model(const std::string& text, const std::string& name) {
  // A plant-only model is refused before the plant reader sees it: it would accept multi_mass,
  // and beam_fem deserves the same reason.
  if (const auto doc = nlohmann::json::parse(text, nullptr, false);
      doc.is_object() && doc.value("format", "") == "frfkit.model/1") {
    if (const auto it = doc.find("model"); it != doc.end() && it->is_string()) {
      const std::string m = it->get<std::string>();
      if (m == "multi_mass" || m == "beam_fem") {
        throw frf::InputError(name, frf::line_of_key(text, "model"), "model",
                              m + " is a plant-only model, not an inverse model (two_mass or "
                                  "three_mass)");
      }
    }
  }
  const frf::PlantModel plant = frf::parse_plant_model(text, name);
  const frf::Chain& c = plant.chain;
  if (*model_type_from_string(plant.model) == ModelType::two_mass) {
    return TwoMassParams{c.inertias[0], c.inertias[1], c.stiffnesses[0], c.dampings[0]};
  }
  ThreeMassParams p;
  p.J_m = c.inertias[0];
  p.J_g = c.inertias[1];
  p.J_l = c.inertias[2];
  p.k_g = c.stiffnesses[0];
  p.k_l = c.stiffnesses[1];
  p.d_g = c.dampings[0];
  p.d_l = c.dampings[1];
  return p;
}

InverseModel read_inverse_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw frf::InputError(path, 0, "file", std::string("cannot open: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_inverse_model(text.str(), path);
}

void write_model_file(const std::string& path, const ModelFile& m) {
  try {
    validate(m.model);
  } catch (const frf::InputError& e) {
    throw frf::InputError(path, 0, "parameters." + e.field(), e.reason());
  }
  ordered_json j;
  j["format"] = "frfkit.model/1";
  j["model"] = std::string(to_string(model_type(m.model)));
  ordered_json params = ordered_json::object();
  for (const auto& [key, value] : named_parameters(m.model)) params[key] = value;
  j["parameters"] = params;
  j["matched"] = {{"strategy", m.strategy},
                  {"anti_resonances_rad_s", array_of(m.anti_resonances_rad_s)},
                  {"resonances_rad_s", array_of(m.resonances_rad_s)},
                  {"dc_gain", m.dc_gain}};
  if (!m.std.empty()) {
    ordered_json s = ordered_json::object();
    for (const auto& [key, value] : m.std) s[key] = value;
    j["std"] = s;
  }
  ordered_json fit = {{"method", m.method},
                      {"start", m.start},
                      {"band_hz", {m.band_lo_hz, m.band_hi_hz}},
                      {"rms_log_error", m.rms_log_error},
                      {"rms_db", m.rms_db},
                      {"rms_deg", m.rms_deg},
                      {"iterations", m.iterations},
                      {"status", "ok"}};
  if (m.has_delay) fit["delay_s"] = m.delay_s;
  if (m.has_friction) fit["d_m"] = m.friction;
  j["fit"] = fit;
  j["source"] = {{"file", m.source_file}, {"sha256", m.source_sha256}};
  j["generator"] = m.generator;
  const std::string text = j.dump(2);
  frf::write_file_atomically(path, [&](std::ostream& os) { os << text << '\n'; });
}

}  // namespace match
