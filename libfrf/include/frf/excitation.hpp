// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"

namespace frf {

/// How a chirp's instantaneous frequency moves from f0 to f1 (the `--sweep` flag, docs/FORMATS.md
/// §5).
enum class Sweep {
  linear,  ///< f(t) = f0 + (f1 − f0) t/T
  log,     ///< f(t) = f0 (f1/f0)^(t/T), equal time per octave
};

/// "linear" or "log".
std::string_view to_string(Sweep s);
/// The sweep named `name`, or nothing for any other text.
std::optional<Sweep> sweep_from_string(std::string_view name);

/// A swept sine with raised-cosine fades, the thesis's chirp experiment (docs/FORMATS.md §1, §5).
///
/// Sample k (t_k = k/fs, k = 0 … N−1, N = round(duration_s · fs)) is
///
///     u_k = amplitude · sin(φ(t_k)) · w(t_k)
///
/// with the phase integrated in closed form from φ(0) = 0:
///
///     linear: φ(t) = 2π (f0 t + (f1 − f0) t² / (2T))
///     log:    φ(t) = 2π f0 T (r^(t/T) − 1) / ln r,   r = f1/f0
///
/// (T = duration_s) and the fade
///
///     w(t) = ½ (1 − cos(π t / fade))          for t < fade       (fade in)
///     w(t) = ½ (1 − cos(π (T − t) / fade))    for t > T − fade   (fade out)
///     w(t) = 1                                otherwise; fade = 0 means no fade.
struct ChirpOptions {
  Sweep sweep = Sweep::linear;  ///< frequency law (`--sweep`)
  double f0_hz = 0.1;        ///< start frequency [Hz] (`--f0`); > 0 for a log sweep, ≥ 0 linear
  double f1_hz = 20.0;       ///< end frequency [Hz] (`--f1`); f0 < f1 < fs/2
  double duration_s = 60.0;  ///< sweep time T [s] (`--duration`); ≥ 4 samples at fs
  double amplitude = 0.5;    ///< peak [N·m], or [rad] when injected at a reference (`--amplitude`)
  double fade_s = 1.0;       ///< raised-cosine fade in and out [s] (`--fade`); 0 ≤ fade ≤ T/2

  /// Checks every field at sample rate `sample_rate_hz` [Hz]; all must be finite.
  /// Throws InputError("", 0, FLAG, REASON) naming the CLI flag, the rule and the value, e.g.
  /// "--f1: must be below the Nyquist frequency 500 Hz, got 600".
  void validate(double sample_rate_hz) const;
};

/// One period of a Schroeder-phased multisine (the `--excitation multisine` flag, docs/FORMATS.md
/// §5).
///
/// With N = round(duration_s · fs) samples the lines are the DFT bins m with
/// f0 ≤ m fs/N ≤ f1 and 0 < m < N/2 (a bin within 1e-9 of a bin spacing of a band edge counts as
/// inside), only the odd ones with `odd_lines`. For the K lines m_1 < … < m_K
///
///     u_n = c · Σ_{i=1..K} cos(2π m_i n / N + φ_i),   φ_i = −π i (i − 1) / K   (Schroeder)
///
/// with c chosen so that max_n |u_n| = amplitude exactly. Every line has the same magnitude, the
/// record is exactly N-periodic (no leakage in an N-point DFT), and the crest factor is low.
struct MultisineOptions {
  double f0_hz = 0.1;        ///< lowest line [Hz] (`--f0`); ≥ 0, the DC bin is never used
  double f1_hz = 20.0;       ///< highest line [Hz] (`--f1`); f0 < f1 < fs/2
  double duration_s = 60.0;  ///< period T [s] (`--duration`); the line spacing is fs/N ≈ 1/T
  double amplitude = 0.5;    ///< peak [N·m], or [rad] at a reference (`--amplitude`)
  /// Only the odd bins m (`--odd-lines`): the even lines in the band carry no excitation, as in
  /// an odd multisine, whose empty lines show the noise and nonlinear distortion.
  bool odd_lines = false;

  /// Checks every field at sample rate `sample_rate_hz` [Hz], as ChirpOptions::validate does,
  /// and that at least one line lies in [f0, f1]. Throws InputError naming the flag.
  void validate(double sample_rate_hz) const;
};

/// The chirp's N samples (ChirpOptions). Validates first; throws InputError.
std::vector<double> chirp(const ChirpOptions& o, double sample_rate_hz);

/// The DFT bins m_1 < … < m_K of the multisine's lines (MultisineOptions); line i is at
/// m_i · fs/N [Hz]. Validates first; throws InputError.
std::vector<std::size_t> multisine_lines(const MultisineOptions& o, double sample_rate_hz);

/// One period, N samples, of the multisine (MultisineOptions). Cost O(N·K) multiply-adds and
/// no trigonometry per sample. Validates first; throws InputError.
std::vector<double> multisine(const MultisineOptions& o, double sample_rate_hz);

/// The log's `excitation` metadata (docs/FORMATS.md §1), numbers in shortest round-trip form:
/// "chirp linear f0_hz=0.1 f1_hz=20 duration_s=60 amplitude_Nm=0.5 fade_s=1".
std::string describe(const ChirpOptions& o);

/// The log's `excitation` metadata for a multisine at `sample_rate_hz` (the line count K depends
/// on it): "multisine schroeder f0_hz=0.1 f1_hz=20 duration_s=60 amplitude_Nm=0.5 lines=1195",
/// with " odd_lines" appended for an odd multisine. Validates first; throws InputError.
std::string describe(const MultisineOptions& o, double sample_rate_hz);

/// `signal` played `periods` times in a row (`--periods`, docs/FORMATS.md §5): a repeated sweep
/// or multisine. Throws InputError("", 0, "--periods", …) unless 1 ≤ periods ≤ 10000.
std::vector<double> repeat_periods(const std::vector<double>& signal, int periods);

/// The period [samples] a log's `excitation` metadata states: round(duration_s · fs) when it
/// says `periods=P` with P ≥ 2 and gives duration_s (the text repeat_periods' callers append),
/// else nothing. Throws InputError as swept_band does for a value that is not a number.
std::optional<std::size_t> stated_period(const Metadata& metadata, double sample_rate_hz);

/// The swept band {f0_hz, f1_hz} [Hz] a log's `excitation` metadata states (describe(), also
/// inside a playback's "file NAME (…)"), or nothing when it does not state both. Throws
/// InputError(file, line, "excitation", "f0_hz must be a number, got 'x'") (parse_number).
std::optional<std::pair<double, double>> swept_band(const Metadata& metadata);

}  // namespace frf
