// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include "frf/frf.hpp"

namespace frf {

/// A periodic excitation found in a record (docs/MATH.md §6.3).
struct Period {
  std::size_t samples = 0;   ///< the period L [samples]
  std::size_t count = 0;     ///< whole periods in the record, ⌊N/L⌋ ≥ 2
  double correlation = 0.0;  ///< normalised correlation of the record with itself shifted by L
};

/// The period of `x` when it repeats itself, read from the record alone (docs/MATH.md §6.3):
/// ρ(L) = Σ x_k x_{k+L} / √(Σ x_k² · Σ x_{k+L}²) over the overlap of the mean-free record with
/// itself shifted by L. Past the first lag where ρ falls below ½ (a smooth record is close to
/// itself one sample later), the period is the smallest lag L ≤ N/2 with ρ(L) ≥ 0.9 and within
/// 0.01 of the largest ρ there (so that 2L does not beat L). nullopt for a record of fewer than
/// 16 samples, a constant one, or one without such a lag (a single chirp, white noise). Throws
/// InputError("", 0, "u", …) for a non-finite sample. Cost: two real FFTs of length 2N.
std::optional<Period> detect_period(std::span<const double> x);

/// Options of periodic_frf().
struct PeriodicOptions {
  std::size_t period_samples = 0;  ///< L ≥ 8; the record holds ⌊N/L⌋ ≥ 2 whole periods
  /// Leading periods left out as the transient from rest (`--skip-periods`); empty takes 1 when
  /// the record holds at least 3 periods and 0 otherwise.
  std::optional<std::size_t> skip_periods;
  /// Output band [Hz]; f0 = f1 = 0 means every line in (0, fs/2). Only excited lines in it are
  /// written (periodic_frf()).
  double f0_hz = 0.0;
  double f1_hz = 0.0;
};

/// The FRF y/u of a record under periodic excitation, estimated per period (docs/MATH.md §6.3;
/// Pintelon & Schoukens, System Identification, 2nd ed., §2.5 and §7.2).
///
/// The periods are taken from the record's start; samples after the last whole period are not
/// used. Both records are made mean-free, and y loses the linear drift its period means show
/// (a position drifting with the initial speed: the drift is the same in every period and would
/// bias Ȳ without showing in the spread). With P periods used (after the skipped ones) and
/// U_p(k), Y_p(k) the DFT of period p on the lines k fs / L, 0 < k < L/2:
///
///     Ū = (1/P) Σ U_p,   Ȳ = (1/P) Σ Y_p,   Ĝ = Ȳ / Ū,
///     var Ĝ = Σ_p |Y_p − Ĝ U_p|² / (P (P − 1) |Ū|²),
///
/// the noise variance from the spread between periods, for input and output noise alike and
/// in closed loop (the excitation is periodic, the noise is not). std_re = std_im = √(var Ĝ/2)
/// and coherence = |Ĝ|² / (|Ĝ|² + var Ĝ), so that γ²/(1 − γ²) is the inverse relative variance
/// as for every other estimator. Only the excited lines are written: the lines in the band with
/// |Ū(k)|² within 40 dB of the ⌈K/1000⌉-th largest (excitation_level()) and at least 10 times
/// its own variance between periods, var Ū = Σ_p |U_p − Ū|² / (P (P − 1)); a multisine's
/// unexcited lines are left out, a periodic noise's weak lines kept. Metadata: estimator periodic,
/// period_samples, periods (used), periods_skipped, sample_rate_hz.
///
/// Throws InputError for sizes that differ ("y"), a non-finite sample ("u", "y"), a period
/// under 8 samples or fewer than 2 periods left ("period"), a band outside (0, fs/2) ("--f1")
/// and a band holding no excited line ("u"). Cost: one real FFT per period and record.
Frf periodic_frf(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
                 const PeriodicOptions& options);

}  // namespace frf
