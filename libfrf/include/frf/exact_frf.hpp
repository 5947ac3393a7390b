// SPDX-License-Identifier: GPL-3.0-or-later
// The exact frequency response of a model plant on a log-spaced grid (docs/FORMATS.md §2 with
// `estimator: exact`; docs/MATH.md §6 for the sampled-data response).
#pragma once

#include <cstddef>
#include <vector>

#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "frf/signal.hpp"
#include "frf/state_space.hpp"

namespace frf {

/// `points` frequencies f0 (f1/f0)^(i/(points − 1)), i = 0 … points − 1 [Hz].
std::vector<double> log_spaced_hz(double f0_hz, double f1_hz, std::size_t points);

/// What `frfkit response` computes (docs/FORMATS.md §5).
struct ExactFrfOptions {
  double f0_hz = 0.1;    ///< lowest line [Hz], > 0
  double f1_hz = 100.0;  ///< highest line [Hz], above f0 (and below fs/2 when sampled)
  std::size_t points = 1000;
  Signal output = Signal::acc_m;  ///< the output row, of kAllSignals; the input is tau_m
  double sample_rate_hz = 0.0;    ///< 0: the continuous G(jω); else the sampled-data response
  Hold hold = Hold::zoh;          ///< the hold of the sampled-data response

  /// Throws InputError("", 0, FLAG, …) naming --f0, --f1, --points or --fs.
  void validate() const;
};

/// The FRF of `system` (rows kAllSignals, input tau_m) from tau_m to o.output on
/// log_spaced_hz(o.f0_hz, o.f1_hz, o.points): C (jωI − A)⁻¹ B + D, or with a sample rate the
/// sampled-data response of the exact discretisation with o.hold (docs/MATH.md §6). No metadata,
/// coherence or std. Validates first.
Frf exact_frf(const StateSpace& system, const ExactFrfOptions& o);

}  // namespace frf
