// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/inverse_model.hpp"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "common/json_lines.hpp"
#include "frf/error.hpp"
#include "frf/model_file.hpp"

namespace match {

ModelType model_type(const InverseModel& m) {
  return std::holds_alternative<TwoMassParams>(m) ? ModelType::two_mass : ModelType::three_mass;
}

std::vector<std::pair<std::string, double>> named_parameters(const InverseModel& m) {
  if (const auto* p = std::get_if<TwoMassParams>(&m)) {
    return {{"J_m", p->J_m}, {"J_g", p->J_g}, {"k_g", p->k_g}, {"d_g", p->d_g}};
  }
  const auto& p = std::get<ThreeMassParams>(m);
  return {{"J_m", p.J_m}, {"J_g", p.J_g}, {"J_l", p.J_l}, {"k_g", p.k_g},
          {"k_l", p.k_l}, {"d_g", p.d_g}, {"d_l", p.d_l}};
}

InverseModel inverse_model(ModelType type, std::span<const double> v) {
  if (type == ModelType::two_mass && v.size() == 4) return TwoMassParams{v[0], v[1], v[2], v[3]};
  if (type == ModelType::three_mass && v.size() == 7) {
    return ThreeMassParams{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
  throw std::invalid_argument("inverse_model: " + std::to_string(v.size()) + " values for " +
                              std::string(to_string(type)));
}

frf::Chain chain(const InverseModel& m) {
  return std::visit([](const auto& p) { return p.chain(); }, m);
}

void validate(const InverseModel& m) {
  std::visit([](const auto& p) { p.validate(); }, m);
}

std::complex<double> motor_frf(const InverseModel& m, std::complex<double> s) {
  return std::visit([s](const auto& p) { return p.motor_frf(s); }, m);
}

InverseModel parse_inverse_model(const std::string& text, const std::string& name) {
  // A plant-only model is refused before the plant reader sees it: it would accept multi_mass,
  // and beam_fem deserves the same reason.
  if (const auto doc = nlohmann::json::parse(text, nullptr, false);
      doc.is_object() && doc.value("format", "") == "frfkit.model/1") {
    if (const auto fit = doc.find("fit"); fit != doc.end() && fit->is_object()) {
      if (const auto st = fit->find("status"); st != fit->end() && *st != "ok") {
        throw frf::InputError(name, frf::line_of_key(text, "status", "fit"), "fit.status",
                              st->dump() +
                                  ": the model was kept for inspection only "
                                  "(--keep-poor), not for a controller");
      }
    }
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
  return parse_inverse_model(frf::read_json_text(path), path);
}

}  // namespace match
