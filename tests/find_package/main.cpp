// SPDX-License-Identifier: GPL-3.0-or-later
// Prints the two-mass plant's DC gain 1/J_tot from the installed library (docs/MATH.md §1).
#include <cstdio>
#include <vector>

#include "frf/chain.hpp"
#include "frf/state_space.hpp"

int main() {
  const frf::Chain chain =
      frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3});
  const std::vector<double> omega = {1e-3};
  const auto G = frf::frequency_response(frf::physical_state_space(chain), omega);
  std::printf("%.6f\n", G(2, 0).real() * chain.total_inertia());
  return 0;
}
