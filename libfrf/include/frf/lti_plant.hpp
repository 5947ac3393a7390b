// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <vector>

#include "frf/hold.hpp"
#include "frf/plant.hpp"
#include "frf/state_space.hpp"

namespace frf {

/// A continuous LTI plant sampled exactly with a zero- or first-order hold (docs/MATH.md §6).
///
/// The system is split into the blocks its A matrix decouples into; a block whose
/// eigenvectors are well conditioned is realised in modal form (one complex mode per
/// conjugate pair, O(n) per sample), any other block (a defective eigenvalue, say the
/// rigid-body double integrator) densely. Give a chain as decoupled_state_space() so
/// that its rigid-body mode stands apart and the rest is modal.
///
/// ```cpp
/// const frf::Chain chain =
///     frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3});
/// frf::LtiPlant plant(frf::decoupled_state_space(chain), frf::kChainOutputs,
///                     {.sample_rate_hz = 1000.0, .hold = frf::Hold::zoh});
/// ```
class LtiPlant final : public Plant {
 public:
  struct Options {
    double sample_rate_hz = 1000.0;  ///< [Hz], > 0
    Hold hold = Hold::zoh;           ///< between-sample torque (docs/MATH.md §6)
    bool modal = true;               ///< false: one dense Φ for the whole system (O(n²))
  };

  /// `rows[i]` names the signal of output row i of `sys`; rows that are not plant signals
  /// are not allowed. Throws std::invalid_argument on bad dimensions or options.
  LtiPlant(const StateSpace& sys, std::span<const Signal> rows, const Options& options);

  std::vector<Signal> outputs() const override { return signals_; }
  double sample_rate_hz() const override { return options_.sample_rate_hz; }
  void reset() override;
  void step(std::span<const double> tau, const OutputBlock& out) override;

  /// The exact sampled-data system this plant simulates (dense, for reference).
  const DiscreteStateSpace& discrete() const { return discrete_; }
  /// Size of the realisation: complex modes (one per real eigenvalue or conjugate pair) and
  /// states simulated densely (for tests and benchmarks).
  std::size_t modal_count() const { return modes_.lr.size(); }
  std::size_t dense_states() const { return dense_.n; }

 private:
  // Per mode, z_k = λ z_{k−1} + h0 u_{k−1} + h1 u_k (h0 = Γ0 − Γ1, h1 = Γ1 of docs/MATH.md §6
  // in modal coordinates); output row j adds Re(c_j z). Structure of arrays, row-major c.
  struct Modes {
    std::vector<double> lr, li, h0r, h0i, h1r, h1i, zr, zi;
    std::vector<double> cr, ci;  // [row * modes + m]
  };
  // The blocks that are not diagonalisable, as one dense block (row-major).
  struct Dense {
    std::size_t n = 0;
    std::vector<double> Phi, h0, h1, x, x_next, C;  // C: [row * n + i]
  };

  void build_realisation(const StateSpace& sys);

  Options options_;
  std::vector<Signal> signals_;
  DiscreteStateSpace discrete_;
  Modes modes_;
  Dense dense_;
  std::vector<double> D_;
  double u_prev_ = 0.0;  // u_{k−1}
  bool started_ = false;
};

}  // namespace frf
