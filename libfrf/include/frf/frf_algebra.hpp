// SPDX-License-Identifier: GPL-3.0-or-later
// Arithmetic on estimated FRFs: averaging the records of one experiment, and differentiation
// by jω, and the lines of a band (docs/MATH.md §6).
#pragma once

#include <vector>

#include "frf/frf.hpp"

namespace frf {

/// The average of FRFs of several records of one experiment on the same lines: inverse-variance
/// weights w = 1/(std_re² + std_im²) where the estimates carry a standard deviation (std 1/√(2Σw)
/// per part), equal weights otherwise; metadata and coherence of the first, plus `records` when
/// there is more than one. Throws InputError("", 0, "LOG", "the logs of one experiment must have
/// equal length") for parts with different line counts. `parts` must not be empty.
Frf average_records(const std::vector<Frf>& parts);

/// Multiplies G by (jω)^times, ω = 2π freq_hz, and std_re, std_im by |jω|^times: a velocity
/// (times 1) or position (times 2) FRF becomes the acceleration FRF, exactly (docs/MATH.md §6).
void differentiate(Frf& frf, int times);

/// Multiplies G by e^{jω·seconds}: removes a delay of `seconds` from the response (a sensor's
/// half sample under a zoh torque, docs/MATH.md §6.5). std_re and std_im are those of a
/// circular error and stay as they are. O(lines).
void advance(Frf& frf, double seconds);

/// Keeps the lines with lo_hz ≤ freq_hz ≤ hi_hz (G, coherence and std with them); metadata
/// unchanged. O(lines).
void keep_band(Frf& frf, double lo_hz, double hi_hz);

}  // namespace frf
