// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/enum_names.hpp"
#include "frf/error.hpp"

namespace frf {
namespace {

/// The number after `name=` in the `excitation` metadata (describe(), also inside a playback's
/// "file NAME (…)"), up to the next blank, ',' or ')'; nothing without `name=`. Throws
/// InputError(file, line, "excitation", "NAME must be a number, got 'TEXT'").
std::optional<double> excitation_number(const Metadata& metadata, std::string_view name) {
  const auto value = find_meta(metadata, "excitation");
  if (!value) return std::nullopt;
  const std::string tag = std::string(name) + "=";
  const std::size_t at = value->find(tag);
  if (at == std::string::npos) return std::nullopt;
  const std::size_t start = at + tag.size();
  const std::size_t stop = std::min(value->find_first_of(" \t,)", start), value->size());
  const std::string text = value->substr(start, stop - start);
  if (const auto v = parse_number(text)) return v;
  throw InputError(metadata.file, metadata.line("excitation"), "excitation",
                   std::string(name) + " must be a number, got '" + text + "'");
}

/// Fewest samples a record may have: enough for a first and a second difference.
constexpr double kMinSamples = 4.0;
/// Most samples a record may have (8 GB of doubles); keeps round(T·fs) representable.
constexpr double kMaxSamples = 1e9;
/// A DFT bin this close to a band edge, in bin spacings, counts as inside the band.
constexpr double kLineTolerance = 1e-9;

[[noreturn]] void fail(const char* flag, const std::string& rule, double value) {
  throw InputError("", 0, flag, rule + ", got " + format_double(value));
}

void require_finite(const char* flag, double value) {
  if (!std::isfinite(value)) fail(flag, "must be finite", value);
}

void check_sample_rate(double fs) {
  require_finite("--fs", fs);
  if (!(fs > 0.0)) fail("--fs", "must be positive", fs);
}

void check_band(double f0, double f1, double fs, bool f0_positive) {
  require_finite("--f0", f0);
  if (f0_positive && !(f0 > 0.0)) fail("--f0", "must be positive for a log sweep", f0);
  if (!(f0 >= 0.0)) fail("--f0", "must be non-negative", f0);
  require_finite("--f1", f1);
  if (!(f1 > f0)) fail("--f1", "must be above --f0 (" + format_double(f0) + " Hz)", f1);
  const double nyquist = fs / 2.0;
  if (!(f1 < nyquist)) {
    fail("--f1", "must be below the Nyquist frequency " + format_double(nyquist) + " Hz", f1);
  }
}

void check_duration(double duration, double fs) {
  require_finite("--duration", duration);
  if (!(duration > 0.0)) fail("--duration", "must be positive", duration);
  const double samples = std::round(duration * fs);
  const std::string at = " samples at --fs " + format_double(fs) + " Hz";
  if (samples < kMinSamples) fail("--duration", "must span at least 4" + at, duration);
  if (samples > kMaxSamples) fail("--duration", "must span at most 1000000000" + at, duration);
}

void check_amplitude(double amplitude) {
  require_finite("--amplitude", amplitude);
  if (!(amplitude > 0.0)) fail("--amplitude", "must be positive", amplitude);
}

/// N = round(T·fs); only called on validated options.
std::size_t sample_count(double duration, double fs) {
  return static_cast<std::size_t>(std::llround(duration * fs));
}

/// The first and last DFT bin in [f0, f1], strictly between DC and Nyquist; empty when lo > hi.
struct BinRange {
  std::size_t lo, hi;
};

BinRange band_bins(double f0, double f1, std::size_t n, double fs) {
  const double per_hz = static_cast<double>(n) / fs;  // bins per Hz
  const std::size_t below_nyquist = (n - 1) / 2;      // the last bin m < N/2
  const double lo = std::max(1.0, std::ceil(f0 * per_hz - kLineTolerance));
  const double hi =
      std::min(static_cast<double>(below_nyquist), std::floor(f1 * per_hz + kLineTolerance));
  return {static_cast<std::size_t>(lo), static_cast<std::size_t>(hi)};  // f1 > 0, so hi ≥ 0
}

/// The raised-cosine fade w(t) of ChirpOptions.
double fade_weight(double t, double duration, double fade) {
  if (fade <= 0.0) return 1.0;
  if (t < fade) return 0.5 * (1.0 - std::cos(std::numbers::pi * t / fade));
  if (t > duration - fade) return 0.5 * (1.0 - std::cos(std::numbers::pi * (duration - t) / fade));
  return 1.0;
}

}  // namespace

constexpr frfkit::EnumNames<Sweep, 2> kSweepNames{
    {{{Sweep::linear, "linear"}, {Sweep::log, "log"}}}};

std::string_view to_string(Sweep s) { return kSweepNames.name(s); }

std::optional<Sweep> sweep_from_string(std::string_view name) { return kSweepNames.value(name); }

void ChirpOptions::validate(double sample_rate_hz) const {
  check_sample_rate(sample_rate_hz);
  check_band(f0_hz, f1_hz, sample_rate_hz, sweep == Sweep::log);
  check_duration(duration_s, sample_rate_hz);
  check_amplitude(amplitude);
  require_finite("--fade", fade_s);
  if (!(fade_s >= 0.0 && fade_s <= duration_s / 2.0)) {
    fail("--fade",
         "must be between 0 and half of --duration (" + format_double(duration_s / 2.0) + " s)",
         fade_s);
  }
}

void MultisineOptions::validate(double sample_rate_hz) const {
  check_sample_rate(sample_rate_hz);
  check_band(f0_hz, f1_hz, sample_rate_hz, false);
  check_duration(duration_s, sample_rate_hz);
  check_amplitude(amplitude);
  const std::size_t n = sample_count(duration_s, sample_rate_hz);
  const BinRange bins = band_bins(f0_hz, f1_hz, n, sample_rate_hz);
  if (bins.lo > bins.hi || (odd_lines && bins.lo == bins.hi && bins.lo % 2 == 0)) {
    throw InputError("", 0, "--f1",
                     "no DFT line lies in [--f0, --f1] = [" + format_double(f0_hz) + ", " +
                         format_double(f1_hz) + "] Hz (line spacing fs/N = " +
                         format_double(sample_rate_hz / static_cast<double>(n)) +
                         " Hz); widen the band or lengthen --duration");
  }
}

std::vector<double> chirp(const ChirpOptions& o, double sample_rate_hz) {
  o.validate(sample_rate_hz);
  const std::size_t n = sample_count(o.duration_s, sample_rate_hz);
  const double period = o.duration_s;
  const double log_ratio = o.sweep == Sweep::log ? std::log(o.f1_hz / o.f0_hz) : 0.0;
  std::vector<double> u(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    // φ(t)/2π in cycles; its fractional part keeps the sine's argument small.
    const double cycles = o.sweep == Sweep::linear
                              ? t * (o.f0_hz + (o.f1_hz - o.f0_hz) * t / (2.0 * period))
                              : o.f0_hz * period * std::expm1(log_ratio * t / period) / log_ratio;
    const double phase = 2.0 * std::numbers::pi * (cycles - std::floor(cycles));
    u[k] = o.amplitude * std::sin(phase) * fade_weight(t, period, o.fade_s);
  }
  return u;
}

std::vector<std::size_t> multisine_lines(const MultisineOptions& o, double sample_rate_hz) {
  o.validate(sample_rate_hz);
  const std::size_t n = sample_count(o.duration_s, sample_rate_hz);
  const BinRange bins = band_bins(o.f0_hz, o.f1_hz, n, sample_rate_hz);
  std::vector<std::size_t> lines;
  for (std::size_t m = bins.lo; m <= bins.hi; ++m) {
    if (!o.odd_lines || m % 2 == 1) lines.push_back(m);
  }
  return lines;
}

std::vector<double> multisine(const MultisineOptions& o, double sample_rate_hz) {
  const std::vector<std::size_t> lines = multisine_lines(o, sample_rate_hz);
  const std::size_t n = sample_count(o.duration_s, sample_rate_hz);
  const std::size_t k_lines = lines.size();

  // cos and sin of 2π j/N: line m at sample n uses entry (m·n) mod N, so the record is exactly
  // N-periodic and the inner loop needs no trigonometry.
  std::vector<double> cos_table(n);
  std::vector<double> sin_table(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(n);
    cos_table[j] = std::cos(angle);
    sin_table[j] = std::sin(angle);
  }

  std::vector<double> u(n, 0.0);
  for (std::size_t i = 1; i <= k_lines; ++i) {
    // Schroeder phase −π i(i−1)/K, with i(i−1) reduced modulo 2K (the phase modulo 2π).
    const double phase = -std::numbers::pi * static_cast<double>((i * (i - 1)) % (2 * k_lines)) /
                         static_cast<double>(k_lines);
    const double c = std::cos(phase);
    const double s = std::sin(phase);
    const std::size_t bin = lines[i - 1];
    std::size_t index = 0;  // (bin · sample) mod N
    for (double& value : u) {
      value += c * cos_table[index] - s * sin_table[index];  // cos(θ + φ)
      index += bin;
      if (index >= n) index -= n;
    }
  }

  double peak = 0.0;
  for (const double value : u) peak = std::max(peak, std::abs(value));
  // amplitude · (v/peak): the peak sample's ratio is exactly ±1, so max|u| == amplitude exactly.
  for (double& value : u) value = o.amplitude * (value / peak);
  return u;
}

std::string describe(const ChirpOptions& o) {
  return "chirp " + std::string(to_string(o.sweep)) + " f0_hz=" + format_double(o.f0_hz) +
         " f1_hz=" + format_double(o.f1_hz) + " duration_s=" + format_double(o.duration_s) +
         " amplitude_Nm=" + format_double(o.amplitude) + " fade_s=" + format_double(o.fade_s);
}

std::string describe(const MultisineOptions& o, double sample_rate_hz) {
  const std::size_t k_lines = multisine_lines(o, sample_rate_hz).size();
  return "multisine schroeder f0_hz=" + format_double(o.f0_hz) +
         " f1_hz=" + format_double(o.f1_hz) + " duration_s=" + format_double(o.duration_s) +
         " amplitude_Nm=" + format_double(o.amplitude) + " lines=" + std::to_string(k_lines) +
         (o.odd_lines ? " odd_lines" : "");
}

std::vector<double> repeat_periods(const std::vector<double>& signal, int periods) {
  if (periods < 1 || periods > 10000) {
    fail("--periods", "must be between 1 and 10000", static_cast<double>(periods));
  }
  std::vector<double> out;
  out.reserve(signal.size() * static_cast<std::size_t>(periods));
  for (int p = 0; p < periods; ++p) out.insert(out.end(), signal.begin(), signal.end());
  return out;
}

std::optional<std::size_t> stated_period(const Metadata& metadata, double sample_rate_hz) {
  const auto periods = excitation_number(metadata, "periods");
  const auto duration = excitation_number(metadata, "duration_s");
  if (!periods || !duration || *periods < 2.0 || !(*duration > 0.0)) return std::nullopt;
  return static_cast<std::size_t>(std::llround(*duration * sample_rate_hz));
}

std::optional<std::pair<double, double>> swept_band(const Metadata& metadata) {
  const auto f0 = excitation_number(metadata, "f0_hz");
  const auto f1 = excitation_number(metadata, "f1_hz");
  if (!f0 || !f1) return std::nullopt;
  return std::make_pair(*f0, *f1);
}

}  // namespace frf
