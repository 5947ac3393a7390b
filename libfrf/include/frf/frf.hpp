// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "frf/metadata.hpp"

namespace frf {

/// A frequency response, output over input, on strictly increasing lines (FORMATS.md §2).
struct Frf {
  Metadata metadata;  ///< "# key: value" lines, file order
  std::vector<double> freq_hz;
  std::vector<std::complex<double>> G;
  std::vector<double> coherence;  ///< 0…1 per line, or empty when not known
  std::vector<double> std_re;     ///< standard deviation of Re G per line, or empty
  std::vector<double> std_im;     ///< standard deviation of Im G per line, or empty

  void set_meta(std::string key, std::string value);
};

/// Writes FORMATS.md §2: `# format: frfkit.frf/1`, the metadata, then freq_hz, re, im,
/// mag_db, phase_deg, coherence (1 when unknown) and std_re, std_im when present, with
/// round-trip digits; atomically, "-" for stdout. Throws InputError when it cannot write.
void write_frf(const std::string& path, const Frf& frf);

}  // namespace frf
