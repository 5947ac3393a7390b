// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/frf.hpp"

#include <cmath>
#include <complex>
#include <fstream>
#include <numbers>
#include <ostream>
#include <string>

#include "common/atomic_file.hpp"
#include "common/text.hpp"
#include "csv_table.hpp"
#include "frf/error.hpp"

namespace frf {
namespace {

// log_weight(): no line's log error is taken as smaller than 0.3 % (the estimator's and the model's
// own error floor, docs/MATH.md §8).
constexpr double kLogErrorFloor = 0.003;

constexpr std::string_view kFormat = "frfkit.frf/1";

std::string frequency_rule(double f, const double* previous) {
  if (previous == nullptr) {
    if (f > 0.0) return {};
    return "frequency " + format_double(f) + " is not positive";
  }
  if (f > *previous) return {};
  return "frequencies do not increase (" + format_double(f) + " after " + format_double(*previous) +
         ")";
}

std::string coherence_rule(double c, const double* /*previous*/) {
  if (c >= 0.0 && c <= 1.0) return {};
  return "coherence " + format_double(c) + " is outside [0, 1]";
}

std::string std_rule(double s, const double* /*previous*/) {
  if (s >= 0.0) return {};
  return "standard deviation " + format_double(s) + " is negative";
}

const detail::CsvTableOptions& frf_table_options() {
  static const detail::CsvTableOptions options{.format = kFormat,
                                               .required = {"freq_hz", "re", "im"},
                                               .checks = {{"freq_hz", &frequency_rule},
                                                          {"coherence", &coherence_rule},
                                                          {"std_re", &std_rule},
                                                          {"std_im", &std_rule}}};
  return options;
}

/// The column of that name moved out of the table, or empty when there is none.
std::vector<double> take(detail::CsvTable& table, std::string_view name) {
  const std::size_t i = table.find(name);
  return i == detail::CsvTable::npos ? std::vector<double>{} : std::move(table.columns[i]);
}

/// The frequency response of a table read from `file`.
Frf frf_from_table(detail::CsvTable table, const std::string& file) {
  Frf frf;
  frf.metadata = std::move(table.metadata);
  frf.metadata.file = file;
  frf.metadata.lines = std::move(table.meta_lines);
  frf.freq_hz = take(table, "freq_hz");
  const std::vector<double> re = take(table, "re");
  const std::vector<double> im = take(table, "im");
  frf.G.resize(re.size());
  for (std::size_t i = 0; i < re.size(); ++i) frf.G[i] = {re[i], im[i]};
  frf.coherence = take(table, "coherence");
  frf.std_re = take(table, "std_re");
  frf.std_im = take(table, "std_im");
  return frf;
}

}  // namespace

double log_weight(const Frf& frf, std::size_t i) {
  if (!frf.std_re.empty() && !frf.std_im.empty()) {
    const double variance = frf.std_re[i] * frf.std_re[i] + frf.std_im[i] * frf.std_im[i];
    if (variance > 0.0) {
      return 1.0 / (variance / (2.0 * std::norm(frf.G[i])) + kLogErrorFloor * kLogErrorFloor);
    }
  }
  return frf.coherence.empty() ? 1.0 : coherence_weight(frf.coherence[i]);
}

void check_frf(const Frf& frf, std::size_t min_lines) {
  const auto fail = [](const std::string& reason) { throw InputError("", 0, "frf", reason); };
  const std::size_t n = frf.freq_hz.size();
  if (frf.G.size() != n) {
    fail("has " + std::to_string(n) + " frequencies but " + std::to_string(frf.G.size()) +
         " values");
  }
  if (!frf.coherence.empty() && frf.coherence.size() != n) {
    fail("has " + std::to_string(n) + " frequencies but " + std::to_string(frf.coherence.size()) +
         " coherence values");
  }
  if (n < min_lines) {
    fail("needs at least " + std::to_string(min_lines) + " lines, got " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double f = frf.freq_hz[i];
    // Built only on failure: formatting it for every line would cost more than a fit.
    const auto where = [&] {
      return "line " + std::to_string(i + 1) + " (" + format_double(f) + " Hz)";
    };
    if (!(std::isfinite(f) && f > 0.0)) fail(where() + ": the frequency must be positive");
    if (i > 0 && !(f > frf.freq_hz[i - 1])) fail(where() + ": frequencies must increase strictly");
    const std::complex<double> g = frf.G[i];
    if (!(std::isfinite(g.real()) && std::isfinite(g.imag()) && g != 0.0)) {
      fail(where() + ": the response must be finite and non-zero");
    }
    if (!frf.coherence.empty() && !(frf.coherence[i] >= 0.0 && frf.coherence[i] <= 1.0)) {
      fail(where() + ": the coherence must be in 0…1, got " + format_double(frf.coherence[i]));
    }
  }
}

void check_band_option(double lo_hz, double hi_hz) {
  const auto fail = [&](const std::string& reason) {
    throw InputError("", 0, "--band",
                     reason + ", got " + format_double(lo_hz) + ":" + format_double(hi_hz));
  };
  if (!(std::isfinite(lo_hz) && std::isfinite(hi_hz) && lo_hz >= 0.0 && hi_hz >= 0.0)) {
    fail("the limits must be finite and non-negative");
  }
  if (!(lo_hz == 0.0 && hi_hz == 0.0) && !(lo_hz < hi_hz)) fail("LO must be below HI");
}

std::pair<double, double> parse_band_option(std::string_view text, const Frf& frf) {
  if (text.empty()) return {0.0, 0.0};
  const std::size_t colon = text.find(':');
  const auto lo = parse_number(text.substr(0, colon));
  const auto hi =
      colon == std::string_view::npos ? std::nullopt : parse_number(text.substr(colon + 1));
  if (!lo || !hi) {
    throw InputError("", 0, "--band", "expected LO:HI in Hz, got '" + std::string(text) + "'");
  }
  check_band_option(*lo, *hi);
  if (const auto rate = meta_number(frf.metadata, "sample_rate_hz"); rate && *hi >= *rate / 2) {
    throw InputError("", 0, "--band",
                     std::string(text) + " Hz reaches the Nyquist frequency " +
                         format_double(*rate / 2) + " Hz");
  }
  return {*lo, *hi};
}

std::pair<double, double> resolve_band(const Frf& frf, double lo_hz, double hi_hz) {
  constexpr double kTolerance = 1e-9;  // relative slack at the first and last line
  const double first = frf.freq_hz.front();
  const double last = frf.freq_hz.back();
  if (hi_hz == 0.0) return {first, last};
  if (lo_hz < first * (1.0 - kTolerance) || hi_hz > last * (1.0 + kTolerance)) {
    throw InputError("", 0, "--band",
                     format_double(lo_hz) + ":" + format_double(hi_hz) +
                         " Hz is outside the FRF's " + format_double(first) + "–" +
                         format_double(last) + " Hz");
  }
  return {lo_hz, hi_hz};
}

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

Frf read_frf(std::istream& in, const std::string& name_for_errors) {
  return frf_from_table(detail::read_csv_table(in, name_for_errors, frf_table_options()),
                        name_for_errors);
}

Frf read_frf(const std::string& path) {
  return frf_from_table(detail::read_csv_table_file(path, frf_table_options()), path);
}

}  // namespace frf
