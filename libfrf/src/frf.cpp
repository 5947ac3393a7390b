// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/frf.hpp"

#include <cmath>
#include <numbers>
#include <ostream>

#include "frf/atomic_file.hpp"
#include "frf/error.hpp"

namespace frf {

void Frf::set_meta(std::string key, std::string value) {
  frf::set_meta(metadata, std::move(key), std::move(value));
}

void write_frf(const std::string& path, const Frf& frf) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# format: frfkit.frf/1\n";
    for (const auto& [k, v] : frf.metadata) {
      if (k != "format") out << "# " << k << ": " << v << '\n';
    }
    const bool with_std = !frf.std_re.empty() && !frf.std_im.empty();
    out << "freq_hz,re,im,mag_db,phase_deg,coherence" << (with_std ? ",std_re,std_im" : "") << '\n';
    for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
      const std::complex<double> g = frf.G[i];
      out << format_double(frf.freq_hz[i]) << ',' << format_double(g.real()) << ','
          << format_double(g.imag()) << ',' << format_double(20.0 * std::log10(std::abs(g))) << ','
          << format_double(std::arg(g) * 180.0 / std::numbers::pi) << ','
          << format_double(frf.coherence.empty() ? 1.0 : frf.coherence[i]);
      if (with_std)
        out << ',' << format_double(frf.std_re[i]) << ',' << format_double(frf.std_im[i]);
      out << '\n';
    }
  });
}

}  // namespace frf
