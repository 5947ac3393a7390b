// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace frf {

/// Root mean square √(Σ x_k² / N) of a record; 0 for an empty one.
double rms(std::span<const double> x);

/// Adds white Gaussian noise to the record `x` at `snr_db` [dB] (the `--noise-snr-db` and
/// `--input-noise-snr-db` flags, docs/FORMATS.md §5), in place.
///
/// The SNR is docs/MATH.md §6's: after the call the noise n actually added satisfies
/// rms(x) / rms(n) = 10^(snr_db/20) over the whole record, to rounding (the generated noise is
/// rescaled by its own rms, so this holds exactly, not only on average). The noise comes from
/// std::mt19937_64 seeded with `seed` and the Marsaglia polar method, so the same seed gives the
/// same noise on every platform and different seeds give different noise. An all-zero or empty
/// record is left unchanged (there is no signal level to scale to). `x` must be finite.
/// Throws InputError (field "snr_db") when snr_db is not finite. Cost O(N).
void add_noise(std::span<double> x, double snr_db, std::uint64_t seed);

/// What an incremental encoder reports (the `--encoder-counts` flag, docs/FORMATS.md §5), motor
/// side.
struct EncoderSignals {
  std::vector<double> pos;  ///< quantised angle [rad], a whole number of counts
  std::vector<double> vel;  ///< velocity from pos by differences [rad/s]
  std::vector<double> acc;  ///< acceleration from pos by differences [rad/s²]
};

/// Quantises the angle record `pos` [rad], sampled at `sample_rate_hz` [Hz], as an encoder with
/// `counts` counts per revolution does: c_k = round(pos_k / q) (to the nearest count, halves away
/// from zero), q = 2π/counts, pos_k' = c_k q, so |pos_k' − pos_k| ≤ q/2.
///
/// With h = 1/fs, velocity and acceleration follow from the quantised angle by central
/// differences, v_k = (pos'_{k+1} − pos'_{k−1}) / 2h and a_k = (pos'_{k+1} − 2 pos'_k +
/// pos'_{k−1}) / h², and one-sided ones at the two ends: v_0 = (pos'_1 − pos'_0)/h,
/// v_{N−1} = (pos'_{N−1} − pos'_{N−2})/h, a_0 = (pos'_2 − 2 pos'_1 + pos'_0)/h² and its mirror.
/// The differences are taken in whole counts, so they are exact. A derivative that needs more
/// samples than the record has (v with N < 2, a with N < 3) is 0.
/// Throws InputError naming "--encoder-counts" when counts ≤ 0 and "--fs" when the sample rate is
/// not finite and positive. Cost O(N).
EncoderSignals encoder(std::span<const double> pos, long counts, double sample_rate_hz);

/// The first-order low-pass 1/(1 + s/ω_c), ω_c = 2π cutoff_hz, discretised by the bilinear
/// transform prewarped at the cutoff (the `--velocity-filter-hz` flag, docs/MATH.md §6.4): with
/// γ = tan(π cutoff_hz / fs), y_k = p y_k−1 + b (x_k + x_k−1), b = γ/(1 + γ), p = (1 − γ)/(1 + γ),
/// at rest before x_0, so H(e^{jωT}) = 1/(1 + j tan(ωT/2)/γ): 1 at DC, exactly 1/√2 at the
/// cutoff, 0 at fs/2. Throws InputError naming "--velocity-filter-hz" unless 0 < cutoff_hz < fs/2
/// and "--fs" when the sample rate is not finite and positive. Cost O(N).
std::vector<double> low_pass(std::span<const double> x, double cutoff_hz, double sample_rate_hz);

}  // namespace frf
