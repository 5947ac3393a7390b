// SPDX-License-Identifier: GPL-3.0-or-later
#include "inverse_variant.hpp"

#include "match/model_file.hpp"

namespace match::detail {

std::variant<TwoMassParams, ThreeMassParams> read_inverse_variant(const std::string& path) {
  const InverseModel m = read_inverse_model(path);
  if (m.model == ModelType::two_mass) return m.two_mass;
  return m.three_mass;
}

}  // namespace match::detail
