// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frf/frf.hpp"

namespace frf {

/// What `extract_features` looks at (the `features` subcommand's flags, docs/FORMATS.md §5).
struct FeatureOptions {
  /// Band [Hz] (`--band LO:HI`); 0, 0 takes analysis_band() (docs/MATH.md §7.1). Otherwise 0 ≤ LO <
  /// HI, and the band must lie within the FRF's first and last line (else extract_features throws
  /// InputError).
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  /// Lines with coherence below this (0…1) are not used for picking or fitting (`--min-coherence`).
  double min_coherence = 0.5;
  /// The largest number of zero/pole pairs tried, 1…10. Set by library callers only: no frfkit
  /// command has a flag for it (every command uses 6), though validate() names it `--max-pairs`
  /// in its message.
  int max_pairs = 6;
  /// Whether each reported section gets its evidence (Section::evidence, a refit without it,
  /// docs/MATH.md §7.3). The model commands, which report no evidence, leave it out: a third of
  /// the features' time on a three-mass log.
  bool evidence = true;

  /// Throws InputError("", 0, FLAG, REASON) naming the flag and the rule, e.g.
  /// "--min-coherence: must be between 0 and 1, got 2" or, for max_pairs,
  /// "--max-pairs: must be between 1 and 10, got 0".
  void validate() const;
};

/// One second-order section s²/ω_n² + 2ζ s/ω_n + 1 of the fitted product (docs/MATH.md §7).
struct Section {
  double omega_rad_s;  ///< natural frequency |s| of the zero or pole [rad/s]
  double freq_hz;      ///< the same in Hz
  double zeta;         ///< damping ratio ζ = −Re s / |s|
  double peak_freq_hz;  ///< the section's |G| extremum ω_n √(1 − 2ζ²)/(2π); NaN when ζ² ≥ ½
  /// How much the fit needs the section: the rise of RSS/(ĉ L), the BIC's data term, when it is
  /// removed and the rest refitted (docs/MATH.md §7.3). Compare with ln(n/L) per parameter.
  double evidence = 0.0;
  /// 1 for the largest evidence among all reported sections, 2, …; 0 when not computed
  /// (FeatureOptions::evidence false).
  int evidence_rank = 0;
};

/// Resonances and anti-resonances of an FRF: of a collocated one (motor acceleration over
/// torque) in interlacing pairs, or of a non-collocated one (a link-side output) as found.
struct Features {
  enum class Status {
    ok,               ///< at least one pair fitted; the fields below are the result
    no_pair_in_band,  ///< the band holds no anti-resonance/resonance pair; see message
  };
  Status status = Status::no_pair_in_band;
  std::string message;                        ///< one line: what was found, or why nothing was
  double band_lo_hz = 0.0, band_hi_hz = 0.0;  ///< the band used [Hz]
  /// Why this band: "--band", or analysis_band()'s reason when no band was given.
  std::string band_reason;
  double dc_gain = 0.0;  ///< 1/J_tot from the fit [(rad/s²)/(N·m)]
  double hf_gain = 0.0;  ///< 1/J_m = Π(ω_p²/ω_z²)/J_tot [(rad/s²)/(N·m)]; 0 when n_z < n_p
  std::vector<Section> anti_resonances;  ///< zeros, sorted by frequency
  std::vector<Section> resonances;       ///< poles, sorted by frequency
  /// As many anti-resonances as resonances, interlacing ω_z1 < ω_p1 < ω_z2 < … (docs/MATH.md
  /// §7.2). The inverse models of libmatch need it. True in a Features made by hand.
  bool collocated = true;
  /// Not interlacing, low coherence around a pair, a close pair, a rejected (cancelling) fit,
  /// the pair count chosen by the criterion, picks dropped at the band's edges.
  std::vector<std::string> warnings;
  /// Why this number of pairs: BIC and rms log error per candidate count, and rejections.
  std::string model_selection;
  double rms_log_error = 0.0;  ///< rms of the weighted complex log residual of the chosen fit
};

/// "ok" or "no_pair_in_band".
std::string_view to_string(Features::Status s);
/// The status named `name`, or nothing.
std::optional<Features::Status> features_status_from_string(std::string_view name);

/// Resonances and anti-resonances of `frf` in the band (docs/MATH.md §7, §8).
///
/// For motor acceleration over torque of a collocated chain,
///
///     G(s) = (1/J_tot) Π_i (s²/ω_zi² + 2ζ_zi s/ω_zi + 1) / (s²/ω_pi² + 2ζ_pi s/ω_pi + 1);
///
/// any other output (a link side) is fitted with n_z < n_p sections and n_p − n_z real zeros
/// and reported with collocated = false (docs/MATH.md §7.2).
///
/// 1. Local minima and maxima of log|G| on the coherence-gated lines in the band, ranked by
///    persistence (the adjacent min/max couple with the smallest level difference goes first;
///    wiggles at the band edges against the edge value), paired as z1 < p1 < z2 < p2 ….
/// 2. For m = 1 … max_pairs (the m most persistent pairs), Levenberg–Marquardt on
///    Σ w_k |log G_θ(jω_k) − log Ĝ_k|², θ = (log J_tot, log ω_zi, ζ_zi, log ω_pi, ζ_pi),
///    w_k = γ_k²/(1 − min(γ_k², 0.999)) (1 without coherence), started from the picks with ζ
///    from the half-power width (0.05 when there is none); for m ≥ 2 also from the fit with
///    m − 1 pairs plus one pair where it misses most (a pick can be a noise wiggle while a
///    true extremum was gated out), keeping the better fit.
/// 3. m by a quasi-likelihood BIC = RSS/(c L) + p ln(n/L) over the n = 2K real residuals,
///    p = 1 + 4m parameters, L the correlation length of the most flexible fit's residuals
///    along the lines (estimates on neighbouring lines share data: LPM windows, leakage) and
///    c its residual variance (at least 1 with coherence weights, which are inverse
///    variances). A fit with a pair whose zero and pole cancel (|ω_z − ω_p|/ω_p < 1e-3, ζ
///    within half of each other) or that leaves the band is rejected as spurious, and an
///    interlacing fit is preferred to any fit that does not interlace.
/// 4. The non-collocated fits (n_p = 1 … max_pairs poles at the maxima of the least simplified
///    sequence with n_p of them, zeros at its minima whose phase rises, n_p − n_z real zeros)
///    replace that choice when their BIC on the scale of every fit is lower.
/// 5. A resonance with no gated line within max(ζ ω_n, 2 line spacings), an anti-resonance
///    with none within 10 times that, is not reported (a warning says so); each reported
///    section gets its evidence (Section::evidence, docs/MATH.md §7.3–§7.4).
///
/// Returns status no_pair_in_band (with a message) when the band holds no min/max pair or no
/// fit survives; never an empty success. Throws InputError ("--band", "frf") when the band is
/// outside the FRF's lines or the FRF is malformed (sizes, non-finite or zero values), and as
/// FeatureOptions::validate. Cost: O(max_pairs · iterations · K · m²) for K lines.
Features extract_features(const Frf& frf, const FeatureOptions& options);

/// Writes docs/FORMATS.md §3 atomically ("-" for stdout): format, band_hz, dc_gain, hf_gain,
/// collocated, anti_resonances and resonances (omega_rad_s, freq_hz, zeta, peak_freq_hz where
/// defined, evidence, evidence_rank), warnings, plus "hold" (from `source`'s metadata, omitted when
/// absent), "model_selection" and "status". Writes nothing when f.status is not ok (the caller
/// reports). Throws InputError when it cannot write.
void write_features(const std::string& path, const Features& f, const Frf& source);

}  // namespace frf
