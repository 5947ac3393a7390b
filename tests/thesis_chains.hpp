// SPDX-License-Identifier: GPL-3.0-or-later
// The thesis's lumped plants as chain parameters (docs/MATH.md §2–§3; datasets/plants/).
#pragma once

#include "frf/chain.hpp"

namespace frfkit::test {

/// Thesis Fig 2.7, two-mass.
inline constexpr frf::TwoMassChainParams kFig2_7{
    .J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3};

/// Thesis Fig 2.10, three-mass.
inline constexpr frf::ThreeMassChainParams kFig2_10{
    .J_m = 6e-3, .J_g = 30e-3, .J_l = 60e-3, .k_g = 5.0, .k_l = 5.0, .d_g = 30e-3, .d_l = 30e-3};

}  // namespace frfkit::test
