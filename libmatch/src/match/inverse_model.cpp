// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/inverse_model.hpp"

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

void validate(const InverseModel& m) {
  std::visit([](const auto& p) { p.validate(); }, m);
}

std::complex<double> motor_frf(const InverseModel& m, std::complex<double> s) {
  return std::visit([s](const auto& p) { return p.motor_frf(s); }, m);
}

}  // namespace match
