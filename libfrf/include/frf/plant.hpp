// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <span>
#include <vector>

#include "frf/signal.hpp"

namespace frf {

/// Caller-owned storage for one block of plant outputs. A span left empty is a
/// signal the caller does not want; every other span has one element per torque sample.
struct OutputBlock {
  std::span<double> pos_m{};
  std::span<double> vel_m{};
  std::span<double> acc_m{};
  std::span<double> pos_l{};

  std::span<double> get(Signal s) const;
};

/// A plant driven by motor torque and sampled at a fixed rate: the in-process
/// interface for model plants and for users' own plants.
///
/// Sample k is the row alignment of docs/FORMATS.md §1: the torque tau[k] is applied
/// from t_k on, and the outputs written for sample k are those at t_k, which include
/// the direct response to tau[k] (acc_m[k] = C x(t_k) + D tau[k]). A new or reset
/// plant is at rest at t_0 = 0.
///
/// ```cpp
/// const frf::Chain chain =
///     frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3});
/// frf::LtiPlant plant(frf::decoupled_state_space(chain), frf::kChainOutputs,
///                     {.sample_rate_hz = 1000.0});
/// const std::vector<double> tau = frf::chirp(frf::ChirpOptions{}, plant.sample_rate_hz());
/// std::vector<double> acc(tau.size());
/// plant.step(tau, {.acc_m = acc});
/// ```
class Plant {
 public:
  virtual ~Plant() = default;

  /// The signals this plant can write; asking step() for another one throws std::logic_error.
  virtual std::vector<Signal> outputs() const = 0;

  /// The rate the plant is sampled at [Hz].
  virtual double sample_rate_hz() const = 0;

  /// Back to rest at t_0 = 0.
  virtual void reset() = 0;

  /// Advances by tau.size() samples: applies tau[i] and writes the outputs of those samples.
  virtual void step(std::span<const double> tau, const OutputBlock& out) = 0;

  bool provides(Signal s) const;
};

}  // namespace frf
