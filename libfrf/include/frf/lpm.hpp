// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <span>
#include <vector>

#include "frf/frf.hpp"
#include "frf/modes.hpp"

namespace frf {

/// Options of the local polynomial method (docs/MATH.md §6; Pintelon & Schoukens).
struct LpmOptions {
  /// Degree R of the local polynomials of G and of the transient T around each line
  /// (`--lpm-order`); 0 … 4.
  int order = 2;
  /// Lines n on each side of the fitted line, window 2n + 1 (`--lpm-half-width`); 0 means
  /// n = R + 3, the order plus one plus a margin of two, which leaves
  /// dof = 2n + 1 − 2(R + 1) = 5 ≥ 4 residual degrees of freedom for the noise variance.
  /// Otherwise (R + 3) … 40, so that dof ≥ 4 holds too.
  int half_width = 0;
  /// Output band [Hz] (`--f0`, `--f1`); f0 = f1 = 0 means every line in (0, fs/2).
  /// Otherwise 0 ≤ f0 < f1 < fs/2, and lines in [f0, f1] are written.
  double f0_hz = 0.0;
  double f1_hz = 0.0;
  /// Zero-pad a record that starts at rest in front (`--lpm-pad-front`). "At rest" means
  /// |u_0| ≤ 0.05 rms(u) and |y_0| ≤ 0.05 rms(y) (the first sample is at noise level); the
  /// padding then states a fact (the system was at rest before t_0), and moves the response to
  /// a linear chirp's slow start away from the record's wrap point, where the transient term
  /// would otherwise absorb it. The padded record has 5/4 the samples, so lines are 4/5 as far
  /// apart.
  bool pad_front = true;
  /// Per line, keep the fit with or without the transient term, whichever has the smaller
  /// var Ĝ (lpm()); false always fits the transient term (the textbook LPM, for comparison).
  bool choose_transient = true;
  /// Known poles of the plant (docs/MATH.md §6.6), e.g. those of a lumped model fitted to a first
  /// estimate. With them G and T share the known denominator A(z) = Π (z − e^{sT})(z − e^{s̄T})
  /// over the poles s = −ζω + jω√(1 − ζ²): the window's G(k+r) = a_k(r) Σ g_s r^s and T(k+r) =
  /// a_k(r) Σ t_s r^s, a_k(r) = A(z_k)/A(z_{k+r}), z = e^{jωT}, so that Ĝ(k) = g_0 still. A
  /// resonance narrower than the window, which the polynomials smooth (and the transient of its
  /// ringing at the record's ends), is then modelled exactly. Empty: the polynomial model. Each
  /// ω finite and positive, 0 < ζ < 1.
  std::vector<Mode> poles = {};

  /// The half width actually used: half_width, or R + 3 when it is 0.
  int effective_half_width() const;
  /// Throws InputError("", 0, FLAG, REASON) naming the flag and the rule, e.g.
  /// "--lpm-order: must be between 0 and 4, got 7". (The band's upper limit fs/2 is checked
  /// by lpm(), which knows fs.)
  void validate() const;
};

/// The FRF Y/U of one non-periodic record (single input u, single output y, both sampled at
/// `sample_rate_hz`) by the local polynomial method (docs/MATH.md §6).
///
/// With U(k), Y(k) the DFT of the (padded) record, around each line k the model
///
///     Y(k+r) = G(k+r) U(k+r) + T(k+r) + V(k+r),   r = −n … n,
///     G(k+r) = Σ_{s=0..R} g_s r^s,   T(k+r) = Σ_{s=0..R} t_s r^s,
///
/// is fitted by complex least squares (Householder QR of the regressor, with r scaled to
/// r/n and U to its rms over the window); Ĝ(k) = g_0. The window is shifted, not shrunk,
/// where it would leave (0, fs/2). The noise variance is σ²_V = |residual|² / dof with
/// dof = 2n + 1 − 2(R + 1), and var Ĝ = σ²_V (Kᴴ K)⁻¹₀₀. With options.poles both polynomials
/// are multiplied by the known poles' factor a_k(r) (LpmOptions::poles). Each line is also fitted
/// without the transient term (dof = 2n + 1 − (R + 1)), and the fit with the smaller var Ĝ is kept:
/// where the record's ends are quiet (the end of a log chirp, whose last seconds hold its highest
/// frequencies) the transient polynomial would otherwise absorb part of G U.
///
/// Result: freq_hz = k fs / N_padded for the lines in the band; std_re = std_im =
/// √(var Ĝ / 2); coherence holds the quality γ² = |Ĝ|² |U|² / (|Ĝ|² |U|² + σ²_V), which plays the
/// role of the coherence (1 noise-free, → 0 when the noise hides the response). A line whose
/// window holds no input at all gets G = 0, an infinite std and γ² = 0. Metadata: estimator
/// lpm, lpm_order, lpm_half_width, sample_rate_hz, lpm_pad_front (true or false: whether
/// padding was applied), and with poles lpm_poles (each pole as f_hz:ζ, separated by blanks).
///
/// Throws InputError for bad input: options out of range (validate()), "--fs" not finite and
/// positive, "--f1" at or above fs/2 or a band holding no line, "y" of another length than
/// "u", "u" or "y" not finite, "input" constant (zero included), or a record with fewer than
/// 4 (2n + 1) lines in (0, fs/2). Cost: one real FFT of the padded record, plus two small QR
/// factorisations per output line with no allocation per line. Thread safe: the library
/// serialises its FFTW planning (with WelchSpectra's) internally.
///
/// ```cpp
/// const frf::TimeLog log = frf::read_log("log.csv");
/// const frf::Frf g = frf::lpm(log.column("tau_m"), log.column("acc_m"), 1000.0,
///                             {.f0_hz = 0.2, .f1_hz = 20.0});
/// ```
Frf lpm(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
        const LpmOptions& options);

/// The FRF y/u of a closed-loop record with reference r (docs/MATH.md §6.2): the LPM of r → y
/// and of r → u (lpm(), the same options and lines) and their ratio Ĝ = Ĝ_ry / Ĝ_ru, unbiased by
/// the feedback that correlates u with the output noise. Its variance to first order,
/// var Ĝ = (var Ĝ_ry + |Ĝ|² var Ĝ_ru) / |Ĝ_ru|² (the two estimates' noises taken as
/// uncorrelated), gives std_re = std_im = √(var Ĝ / 2); coherence is the product of the two
/// quality figures. When the two records pad differently (one not at rest), both are estimated
/// unpadded. Metadata as lpm() with estimator lpm_closed_loop. Throws InputError as lpm() does,
/// for "r" and "u" of other lengths than "y", or a record whose r → u response is zero at a line.
Frf lpm_closed_loop(std::span<const double> r, std::span<const double> u, std::span<const double> y,
                    double sample_rate_hz, const LpmOptions& options);

}  // namespace frf
