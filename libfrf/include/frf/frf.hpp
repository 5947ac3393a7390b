// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <iosfwd>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"

namespace frf {

/// A frequency response, output over input, on strictly increasing lines (docs/FORMATS.md §2).
struct Frf {
  Metadata metadata;  ///< "# key: value" lines, file order
  std::vector<double> freq_hz;
  std::vector<std::complex<double>> G;
  std::vector<double> coherence;  ///< 0…1 per line, or empty when not known
  std::vector<double> std_re;     ///< standard deviation of Re G per line, or empty
  std::vector<double> std_im;     ///< standard deviation of Im G per line, or empty

  void set_meta(std::string key, std::string value);
};

/// Writes docs/FORMATS.md §2: `# format: frfkit.frf/1`, the metadata, then freq_hz, re, im,
/// mag_db, phase_deg, coherence (1 when unknown) and std_re, std_im when present, with
/// round-trip digits; atomically, "-" for stdout. Throws InputError when it cannot write.
void write_frf(const std::string& path, const Frf& frf);

/// Checks that `frf` can be fitted: G, coherence (when given) and the frequencies have one
/// value per line, at least `min_lines` lines, frequencies positive and strictly increasing,
/// every G finite and non-zero, coherence in 0…1. Throws InputError("", 0, "frf", REASON),
/// e.g. "frf: line 7 (2.5 Hz): the response must be finite and non-zero". O(lines).
void check_frf(const Frf& frf, std::size_t min_lines);

/// The weight of line i in a fit of log Ĝ (docs/MATH.md §8): the inverse variance of the real
/// and of the imaginary part of ln Ĝ_i, 1/((σ_re² + σ_im²)/(2|Ĝ_i|²) + 0.003²), when the FRF gives
/// a positive std there (no line is believed better than 0.3 %); otherwise the coherence weight
/// γ²/(1 − min(γ², 0.999)), or 1 without a coherence.
double log_weight(const Frf& frf, std::size_t i);

/// Checks a `--band LO:HI` option [Hz] on its own (0:0 takes the whole FRF): throws
/// InputError("", 0, "--band", …) for a limit that is not finite or negative ("the limits must
/// be finite and non-negative, got -1:5") or LO ≥ HI ("LO must be below HI, got 5:2").
void check_band_option(double lo_hz, double hi_hz);

/// `--band LO:HI` [Hz] as text, with the one rule of check_band_option: "" (or 0:0) is the
/// whole FRF, {0, 0}. Throws InputError("", 0, "--band", …) for text that is not two numbers
/// (parse_number) joined by ':' ("expected LO:HI in Hz, got 'x'"), what check_band_option
/// refuses, and HI at or above the Nyquist frequency of the FRF's `sample_rate_hz` when it has
/// one ("1:600 Hz reaches the Nyquist frequency 500 Hz"; meta_number reads it).
std::pair<double, double> parse_band_option(std::string_view text, const Frf& frf);

/// A fit band [lo, hi] in Hz: the FRF's first to last line when hi is 0, else lo:hi, which
/// must lie within them (up to 1e-9 relative); otherwise throws InputError("", 0, "--band",
/// "0.1:30 Hz is outside the FRF's 0.2–20 Hz"). Expects a checked, non-empty FRF.
std::pair<double, double> resolve_band(const Frf& frf, double lo_hz, double hi_hz);

/// Reads docs/FORMATS.md §2 strictly, with the CSV rules of a time log (docs/FORMATS.md §1:
/// comments and
/// "# key: value" metadata, any column order, CRLF, one finite number per column per row).
///
/// Columns `freq_hz`, `re`, `im` are required and give freq_hz and G = re + i·im; optional
/// `coherence`, `std_re`, `std_im` fill the members of those names (left empty when absent);
/// `mag_db`, `phase_deg` (derived from G) and unknown columns are read as numbers and dropped.
/// All metadata is kept, `format` included.
///
/// Throws frf::InputError(file, line, field, reason), lines counted from 1 with comments and
/// header included, for everything read_log rejects as malformed (file, header, row and number
/// errors) and for: a `format` other than "frfkit.frf/1"; a missing required column
/// ("frf.csv:5: header: missing column 're'"); a frequency that is not positive or does not
/// increase strictly ("frf.csv:9: freq_hz: frequencies do not increase (2.5 after 2.5)"); a
/// coherence outside [0, 1]; a negative std_re or std_im; no data rows.
Frf read_frf(const std::string& path);
/// As above, from a stream; `name_for_errors` is the file named in errors.
Frf read_frf(std::istream& in, const std::string& name_for_errors);

}  // namespace frf
