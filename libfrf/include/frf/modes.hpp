// SPDX-License-Identifier: GPL-3.0-or-later
// The resonances and anti-resonances of a plant as the eigenvalues of its state space: the
// truth that measured pairs (frf::Features) are compared with (docs/MATH.md §7).
#pragma once

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "frf/state_space.hpp"

namespace frf {

/// A lightly damped complex pair s, s̄ as natural frequency and damping ratio.
struct Mode {
  double omega_rad_s = 0.0;  ///< |s| [rad/s]
  double zeta = 0.0;         ///< −Re s / |s|

  /// The pole itself, s = −ζω + jω√(1 − ζ²) (the one with Im s ≥ 0; 0 ≤ ζ ≤ 1).
  std::complex<double> s() const {
    return {-zeta * omega_rad_s, omega_rad_s * std::sqrt(1.0 - zeta * zeta)};
  }
};

/// The oscillatory poles of `sys`: the eigenvalues of A with Im s > 0, sorted by |s|. Real
/// and rigid-body eigenvalues are not modes and are left out.
std::vector<Mode> poles(const StateSpace& sys);

/// The oscillatory zeros of output row `row` over the input: the eigenvalues of
/// A − B C_row / D_row with Im s > 0, sorted by |s|. For a motor-side (collocated) output such
/// as acc_m these are the anti-resonances. Throws std::invalid_argument when the row has no
/// direct feed-through (D_row = 0) or does not exist.
std::vector<Mode> zeros(const StateSpace& sys, Eigen::Index row);

}  // namespace frf
