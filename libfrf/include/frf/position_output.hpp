// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <span>
#include <vector>

#include "frf/frf.hpp"

namespace frf {

/// The central second difference of a position record x sampled at `sample_rate_hz`:
/// a_k = (x_{k+1} − 2 x_k + x_{k−1}) fs², and at the two ends the one-sided
/// a_0 = (x_2 − 2 x_1 + x_0) fs² and its mirror (as encoder() derives an acceleration). An angle
/// that drifts by hundreds of radians under the rigid-body mode becomes a bounded acceleration,
/// whose DFT the drift no longer floods with leakage (docs/MATH.md §6.5). Records shorter than 3
/// samples give zeros. Cost O(N).
std::vector<double> second_difference(std::span<const double> x, double sample_rate_hz);

/// Turns the FRF of an input to second_difference(y) into the acceleration FRF (jω)² Y/U
/// exactly: on the sampled sequence the central difference is the real factor
/// D(ω) = −(4/T²) sin²(ωT/2), so G and its std are multiplied by −ω²/D(ω) =
/// (ωT/2)² / sin²(ωT/2), T = 1/fs (1 + (ωT)²/12 + …). O(lines).
void undo_second_difference(Frf& frf, double sample_rate_hz);

}  // namespace frf
