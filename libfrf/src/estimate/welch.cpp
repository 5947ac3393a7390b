// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/welch.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/enum_names.hpp"
#include "fftw_r2c.hpp"
#include "frf/error.hpp"
#include "frf/excited_band.hpp"

namespace frf {

namespace detail {
namespace {

std::string count_text(std::size_t n) { return std::to_string(n); }

/// One pass over a channel with eight partial accumulators (a single running one would be
/// bound by the latency of the add): whether every sample is finite (x · 0 is 0 then, nan
/// otherwise), and the smallest and largest sample.
struct Scan {
  bool finite = true;
  double lo = 0.0;
  double hi = 0.0;
  bool varies() const { return lo != hi; }
};
Scan scan(std::span<const double> x, bool with_range) {
  constexpr std::size_t kLanes = 8;
  const double x0 = x.empty() ? 0.0 : x[0];
  double nonfinite[kLanes] = {};
  double lo[kLanes];
  double hi[kLanes];
  std::fill(lo, lo + kLanes, x0);
  std::fill(hi, hi + kLanes, x0);
  const std::size_t whole = x.size() / kLanes * kLanes;
  const double* p = x.data();
  if (with_range) {
    for (std::size_t i = 0; i < whole; i += kLanes) {
      for (std::size_t j = 0; j < kLanes; ++j) {
        nonfinite[j] += p[i + j] * 0.0;
        lo[j] = std::min(lo[j], p[i + j]);
        hi[j] = std::max(hi[j], p[i + j]);
      }
    }
  } else {
    for (std::size_t i = 0; i < whole; i += kLanes) {
      for (std::size_t j = 0; j < kLanes; ++j) nonfinite[j] += p[i + j] * 0.0;
    }
  }
  for (std::size_t i = whole; i < x.size(); ++i) {
    nonfinite[0] += p[i] * 0.0;
    lo[0] = std::min(lo[0], p[i]);
    hi[0] = std::max(hi[0], p[i]);
  }
  Scan out;
  double sum = 0.0;
  for (std::size_t j = 0; j < kLanes; ++j) {
    sum += nonfinite[j];
    out.lo = j == 0 ? lo[0] : std::min(out.lo, lo[j]);
    out.hi = j == 0 ? hi[0] : std::max(out.hi, hi[j]);
  }
  out.finite = sum == 0.0;
  return out;
}

/// Throws InputError naming `field` for the first sample that is not finite.
void require_finite(std::span<const double> x, const Scan& s, const char* field) {
  if (s.finite) return;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("", 0, field,
                       "sample " + count_text(i) + " (counting from 0) is " +
                           (std::isnan(x[i]) ? "nan" : (x[i] > 0 ? "inf" : "-inf")));
    }
  }
}

/// Throws InputError (field "input") when every sample equals the first.
void require_excitation(std::span<const double> u, const Scan& s) {
  if (s.varies()) return;
  if (u[0] == 0.0) throw InputError("", 0, "input", "is zero (no excitation)");
  throw InputError("", 0, "input", "is constant at " + format_double(u[0]) + " (no excitation)");
}

/// Σ x_j and (with kLinear) Σ t_j x_j over n samples, eight partial sums each.
template <bool kLinear>
std::pair<double, double> segment_sums(const double* x, const double* t, std::size_t n) {
  constexpr std::size_t kLanes = 8;
  double s[kLanes] = {};
  double st[kLanes] = {};
  const std::size_t whole = n / kLanes * kLanes;
  for (std::size_t i = 0; i < whole; i += kLanes) {
    for (std::size_t j = 0; j < kLanes; ++j) {
      s[j] += x[i + j];
      if constexpr (kLinear) st[j] += t[i + j] * x[i + j];
    }
  }
  for (std::size_t i = whole; i < n; ++i) {
    s[0] += x[i];
    if constexpr (kLinear) st[0] += t[i] * x[i];
  }
  double sum = 0.0;
  double sum_t = 0.0;
  for (std::size_t j = 0; j < kLanes; ++j) {
    sum += s[j];
    sum_t += st[j];
  }
  return {sum, sum_t};
}

void require_same_length(std::span<const double> u, std::span<const double> x, const char* field) {
  if (x.size() != u.size()) {
    throw InputError("", 0, field,
                     "has " + count_text(x.size()) + " samples, the input " + count_text(u.size()));
  }
}

void require_sample_rate(double fs) {
  if (!(std::isfinite(fs) && fs > 0.0)) {
    throw InputError("", 0, "--fs", "must be positive and finite (got " + format_double(fs) + ")");
  }
}

}  // namespace
}  // namespace detail

constexpr frfkit::EnumNames<Window, 4> kWindowNames{{{{Window::hann, "hann"},
                                                      {Window::hamming, "hamming"},
                                                      {Window::flattop, "flattop"},
                                                      {Window::rectangular, "rectangular"}}}};

std::string_view to_string(Window w) { return kWindowNames.name(w); }

std::optional<Window> window_from_string(std::string_view name) { return kWindowNames.value(name); }

std::vector<double> window_values(Window w, std::size_t n) {
  std::vector<double> out(n, 1.0);
  if (w == Window::rectangular || n <= 1) return out;
  // scipy.signal.windows.general_cosine on M = n + 1 points, fac = linspace(-π, π, M), the
  // last point dropped (sym=False): w_j = Σ_k a_k cos(k fac_j).
  std::vector<double> a;
  switch (w) {
    case Window::hann:
      a = {0.5, 0.5};
      break;
    case Window::hamming:
      a = {0.54, 0.46};
      break;
    case Window::flattop:
      a = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
      break;
    case Window::rectangular:
      break;
  }
  const double step = 2.0 * std::numbers::pi / static_cast<double>(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double fac = -std::numbers::pi + static_cast<double>(j) * step;
    double v = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) v += a[k] * std::cos(static_cast<double>(k) * fac);
    out[j] = v;
  }
  return out;
}

constexpr frfkit::EnumNames<Detrend, 3> kDetrendNames{
    {{{Detrend::none, "none"}, {Detrend::mean, "mean"}, {Detrend::linear, "linear"}}}};

std::string_view to_string(Detrend d) { return kDetrendNames.name(d); }

std::optional<Detrend> detrend_from_string(std::string_view name) {
  return kDetrendNames.value(name);
}

constexpr frfkit::EnumNames<Estimator, 4> kEstimatorNames{
    {{{Estimator::h1, "h1"},
      {Estimator::h2, "h2"},
      {Estimator::hv, "hv"},
      {Estimator::closed_loop, "closed_loop"}}}};

std::string_view to_string(Estimator e) { return kEstimatorNames.name(e); }

std::optional<Estimator> estimator_from_string(std::string_view name) {
  return kEstimatorNames.value(name);
}

// ---------------------------------------------------------------------------------------------

namespace {
constexpr std::size_t kMinSegment = 4;
constexpr std::size_t kMinDefaultRecord = 4 * kMinSegment;
// Detrended input power below this fraction of the raw power: no excitation.
constexpr double kNoExcitation = 1e-24;
}  // namespace

std::size_t WelchOptions::resolved_segment_samples(std::size_t record_samples) const {
  if (segment_samples != 0) return segment_samples;
  std::size_t p = 1;
  while (2 * p <= record_samples / 4) p *= 2;
  return p;
}

void WelchOptions::validate(std::size_t record_samples) const {
  if (!(overlap >= 0.0 && overlap < 1.0)) {
    throw InputError("", 0, "--overlap", format_double(overlap) + " is outside [0, 1)");
  }
  if (segment_samples == 0) {
    if (record_samples < kMinDefaultRecord) {
      throw InputError("", 0, "record",
                       detail::count_text(record_samples) +
                           " samples is too short for the default segment (at least " +
                           detail::count_text(kMinDefaultRecord) + " samples)");
    }
    return;
  }
  if (segment_samples < kMinSegment) {
    throw InputError("", 0, "--segment-samples",
                     detail::count_text(segment_samples) + " is too short (at least " +
                         detail::count_text(kMinSegment) + ")");
  }
  if (segment_samples > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw InputError("", 0, "--segment-samples",
                     detail::count_text(segment_samples) + " is too long for the FFT");
  }
  if (segment_samples > record_samples) {
    throw InputError("", 0, "--segment-samples",
                     detail::count_text(segment_samples) + " is longer than the record (" +
                         detail::count_text(record_samples) + " samples)");
  }
}

struct WelchSpectra::Impl {
  std::size_t n;      // segment length
  std::size_t lines;  // n / 2 + 1
  std::size_t step;   // between segment starts
  Detrend detrend;
  std::vector<double> window;
  std::vector<double> t;  // j − (n − 1) / 2, for the linear detrend
  double sum_t2 = 0.0;
  double sum_w2 = 0.0;
  detail::RealBuffer segment;
  detail::ComplexBuffer X_u, X_y, X_r;
  std::unique_ptr<detail::R2cPlan> plan;
  // Sums over segments of the raw DFT products, for all records and for the current one.
  std::vector<double> suu, syy, srr, rec_suu, rec_syy, rec_srr;
  std::vector<std::complex<double>> suy, sru, sry, rec_suy, rec_sru, rec_sry;
  std::size_t records = 0;

  Impl(std::size_t nperseg, const WelchOptions& o)
      : n(nperseg),
        lines(nperseg / 2 + 1),
        step(nperseg -
             static_cast<std::size_t>(std::floor(o.overlap * static_cast<double>(nperseg)))),
        detrend(o.detrend),
        window(window_values(o.window, nperseg)),
        t(nperseg),
        segment(detail::real_buffer(nperseg)),
        X_u(detail::complex_buffer(lines)),
        X_y(detail::complex_buffer(lines)),
        X_r(detail::complex_buffer(lines)),
        plan(std::make_unique<detail::R2cPlan>(nperseg, segment.get(), X_u.get(), FFTW_ESTIMATE)),
        suu(lines),
        syy(lines),
        srr(lines),
        rec_suu(lines),
        rec_syy(lines),
        rec_srr(lines),
        suy(lines),
        sru(lines),
        sry(lines),
        rec_suy(lines),
        rec_sru(lines),
        rec_sry(lines) {
    const double mid = 0.5 * static_cast<double>(n - 1);
    for (std::size_t j = 0; j < n; ++j) {
      t[j] = static_cast<double>(j) - mid;
      sum_t2 += t[j] * t[j];
      sum_w2 += window[j] * window[j];
    }
  }

  /// Detrends and windows x[0 … n) into the segment buffer and transforms it into X. Returns
  /// the energy of the trend removed, Σ_j (mean + slope t_j)², or nan when a sample of the
  /// segment is not finite (its sum is then not finite); 0 without detrending.
  double transform(const double* x, std::complex<double>* X) {
    double* s = segment.get();
    const double* w = window.data();
    double trend = 0.0;
    if (detrend == Detrend::none) {
      for (std::size_t j = 0; j < n; ++j) s[j] = x[j] * w[j];
    } else {
      const auto [sum, sum_tx] = detrend == Detrend::mean
                                     ? detail::segment_sums<false>(x, t.data(), n)
                                     : detail::segment_sums<true>(x, t.data(), n);
      if (!std::isfinite(sum) || !std::isfinite(sum_tx)) {
        return std::numeric_limits<double>::quiet_NaN();
      }
      const double mean = sum / static_cast<double>(n);
      if (detrend == Detrend::mean) {
        for (std::size_t j = 0; j < n; ++j) s[j] = (x[j] - mean) * w[j];
        trend = static_cast<double>(n) * mean * mean;
      } else {
        const double slope = sum_tx / sum_t2;
        for (std::size_t j = 0; j < n; ++j) s[j] = (x[j] - mean - slope * t[j]) * w[j];
        trend = static_cast<double>(n) * mean * mean + slope * slope * sum_t2;
      }
    }
    plan->execute(s, X);
    return trend;
  }

  /// rec_a += |A|² (real arithmetic throughout: std::complex products would call __muldc3).
  static void add_auto(const std::complex<double>* A, std::vector<double>& acc) {
    for (std::size_t k = 0; k < acc.size(); ++k) {
      const double re = A[k].real();
      const double im = A[k].imag();
      acc[k] += re * re + im * im;
    }
  }
  /// acc += conj(A) B.
  // NOLINTBEGIN(bugprone-easily-swappable-parameters): conj(A) B: the formula's order
  static void add_cross(const std::complex<double>* A, const std::complex<double>* B,
                        std::vector<std::complex<double>>& acc) {
    // NOLINTEND(bugprone-easily-swappable-parameters)
    for (std::size_t k = 0; k < acc.size(); ++k) {
      const double ar = A[k].real();
      const double ai = A[k].imag();
      const double br = B[k].real();
      const double bi = B[k].imag();
      acc[k] += std::complex<double>(ar * br + ai * bi, ar * bi - ai * br);
    }
  }
  /// acc(u, y) in one pass: suu += |U|², syy += |Y|², suy += conj(U) Y.
  void add_uy() {
    const std::complex<double>* U = X_u.get();
    const std::complex<double>* Y = X_y.get();
    double* pu = rec_suu.data();
    double* py = rec_syy.data();
    std::complex<double>* puy = rec_suy.data();
    for (std::size_t k = 0; k < lines; ++k) {
      const double ur = U[k].real();
      const double ui = U[k].imag();
      const double yr = Y[k].real();
      const double yi = Y[k].imag();
      pu[k] += ur * ur + ui * ui;
      py[k] += yr * yr + yi * yi;
      puy[k] = std::complex<double>(puy[k].real() + (ur * yr + ui * yi),
                                    puy[k].imag() + (ur * yi - ui * yr));
    }
  }

  /// Zeroes the current record's sums (those of r only `with_r`).
  void clear_record(bool with_r) {
    std::fill(rec_suu.begin(), rec_suu.end(), 0.0);
    std::fill(rec_syy.begin(), rec_syy.end(), 0.0);
    std::fill(rec_suy.begin(), rec_suy.end(), 0.0);
    if (with_r) {
      std::fill(rec_srr.begin(), rec_srr.end(), 0.0);
      std::fill(rec_sru.begin(), rec_sru.end(), 0.0);
      std::fill(rec_sry.begin(), rec_sry.end(), 0.0);
    }
  }

  /// Transforms the record's `segments` segments of u, y (and r, when not empty) and adds
  /// their products to the record's sums. Returns the energy of the trends removed from u.
  /// Throws InputError for a segment whose sums are not finite, naming the first non-finite
  /// sample or the overflow.
  double add_segments(std::span<const double> u, std::span<const double> y,
                      std::span<const double> r, std::size_t segments) {
    const auto reject = [](std::span<const double> x, const char* field) {
      detail::require_finite(x, detail::Scan{.finite = false}, field);
      throw InputError("", 0, field, "has samples too large to detrend (a segment sum overflows)");
    };
    const bool with_r = !r.empty();
    double trend_u = 0.0;
    for (std::size_t i = 0, start = 0; i < segments; ++i, start += step) {
      const double tu = transform(u.data() + start, X_u.get());
      if (std::isnan(tu)) reject(u, "input");
      trend_u += tu;
      if (std::isnan(transform(y.data() + start, X_y.get()))) reject(y, "output");
      add_uy();
      if (with_r) {
        if (std::isnan(transform(r.data() + start, X_r.get()))) reject(r, "ref");
        add_auto(X_r.get(), rec_srr);
        add_cross(X_r.get(), X_u.get(), rec_sru);
        add_cross(X_r.get(), X_y.get(), rec_sry);
      }
    }
    return trend_u;
  }

  /// Σ_k |U_k|² of the current record over the one-sided lines off DC.
  double record_power_off_dc() const {
    double power = 0.0;
    for (std::size_t k = 1; k < lines; ++k) power += rec_suu[k];
    return power;
  }

  /// Adds the current record's sums to those of all records.
  void commit_record(bool with_r) {
    for (std::size_t k = 0; k < lines; ++k) {
      suu[k] += rec_suu[k];
      syy[k] += rec_syy[k];
      suy[k] += rec_suy[k];
    }
    if (with_r) {
      for (std::size_t k = 0; k < lines; ++k) {
        srr[k] += rec_srr[k];
        sru[k] += rec_sru[k];
        sry[k] += rec_sry[k];
      }
    }
  }

  /// The averaged one-sided density of a sum (scipy's scaling: 1 / (fs Σw²), ×2 off DC and
  /// Nyquist).
  template <class T>
  std::vector<T> density(const std::vector<T>& sum, double fs, std::size_t averages) const {
    std::vector<T> out(sum.size());
    if (averages == 0) return out;
    const double scale = 1.0 / (fs * sum_w2 * static_cast<double>(averages));
    for (std::size_t k = 0; k < sum.size(); ++k) {
      const bool single = k == 0 || (n % 2 == 0 && k == n / 2);
      out[k] = sum[k] * (single ? scale : 2.0 * scale);
    }
    return out;
  }
};

WelchSpectra::WelchSpectra(double sample_rate_hz, const WelchOptions& options,
                           std::size_t record_samples)
    : sample_rate_hz_(sample_rate_hz), options_(options) {
  detail::require_sample_rate(sample_rate_hz);
  options.validate(record_samples);
  nperseg_ = options.resolved_segment_samples(record_samples);
  impl_ = std::make_unique<Impl>(nperseg_, options);
}

WelchSpectra::~WelchSpectra() = default;
WelchSpectra::WelchSpectra(WelchSpectra&&) noexcept = default;
WelchSpectra& WelchSpectra::operator=(WelchSpectra&&) noexcept = default;

void WelchSpectra::add_record(std::span<const double> u, std::span<const double> y,
                              std::span<const double> r) {
  Impl& m = *impl_;
  const bool with_r = !r.empty();
  detail::require_same_length(u, y, "output");
  if (with_r) detail::require_same_length(u, r, "ref");
  if (m.records > 0 && with_r != has_reference_) {
    throw InputError("", 0, "ref", "given for some records and not for others");
  }
  if (u.size() < m.n) {
    throw InputError("", 0, "record",
                     detail::count_text(u.size()) + " samples is shorter than one segment (" +
                         detail::count_text(m.n) + ")");
  }
  // Non-finite samples: found by the segment sums of a detrend (the sum of a segment holding
  // one is not finite), by a scan of the samples no segment covers and, without a detrend, by
  // a scan of everything.
  const std::size_t segments = (u.size() - m.n) / m.step + 1;
  const std::size_t covered = m.detrend == Detrend::none ? 0 : (segments - 1) * m.step + m.n;
  const auto check_finite = [&](std::span<const double> x, const char* field) {
    detail::require_finite(x, detail::scan(x.subspan(covered), false), field);
  };
  check_finite(u, "input");
  check_finite(y, "output");
  if (with_r) check_finite(r, "ref");
  if (m.detrend == Detrend::none) detail::require_excitation(u, detail::scan(u, true));

  m.clear_record(with_r);
  const double trend_u = m.add_segments(u, y, r, segments);
  // No excitation left after detrending: the input's power off DC (Parseval: Σ_k |U_k|² over
  // the one-sided lines ≈ Σw²/2 · Σ_j d_j² for the detrended d) not above kNoExcitation of the
  // raw power, the trend removed included (a ramp under the linear detrend leaves only
  // rounding, ~1e-32 of it).
  const double power = m.record_power_off_dc();
  if (!(power > kNoExcitation * (power + 0.5 * m.sum_w2 * trend_u))) {
    detail::require_excitation(u, detail::scan(u, true));
    throw InputError("", 0, "input",
                     "has nothing left after " + std::string(to_string(options_.detrend)) +
                         " detrending (no excitation)");
  }
  m.commit_record(with_r);
  has_reference_ = with_r;
  ++m.records;
  averages_ += segments;
}

std::vector<double> WelchSpectra::freq_hz() const {
  std::vector<double> f(impl_->lines);
  for (std::size_t k = 0; k < f.size(); ++k) {
    f[k] = static_cast<double>(k) * sample_rate_hz_ / static_cast<double>(nperseg_);
  }
  return f;
}

std::vector<double> WelchSpectra::Suu() const {
  return impl_->density(impl_->suu, sample_rate_hz_, averages_);
}
std::vector<double> WelchSpectra::Syy() const {
  return impl_->density(impl_->syy, sample_rate_hz_, averages_);
}
std::vector<std::complex<double>> WelchSpectra::Suy() const {
  return impl_->density(impl_->suy, sample_rate_hz_, averages_);
}
std::vector<double> WelchSpectra::Srr() const {
  if (!has_reference_) return {};
  return impl_->density(impl_->srr, sample_rate_hz_, averages_);
}
std::vector<std::complex<double>> WelchSpectra::Sru() const {
  if (!has_reference_) return {};
  return impl_->density(impl_->sru, sample_rate_hz_, averages_);
}
std::vector<std::complex<double>> WelchSpectra::Sry() const {
  if (!has_reference_) return {};
  return impl_->density(impl_->sry, sample_rate_hz_, averages_);
}

// ---------------------------------------------------------------------------------------------

namespace {

/// Hv of docs/MATH.md §6, (Syy − Suu + √((Suu − Syy)² + 4|Suy|²)) / (2 Syu), with the numerator
/// rationalised when Syy − Suu < 0 so that it does not cancel.
std::complex<double> total_least_squares(double suu, double syy, std::complex<double> suy) {
  const double a = syy - suu;
  const double b = 4.0 * std::norm(suy);
  const double root = std::sqrt(a * a + b);
  const double numerator = a >= 0.0 ? a + root : b / (root - a);
  return numerator / (2.0 * std::conj(suy));
}

double ratio_or_zero(double num, double den) { return den > 0.0 ? num / den : 0.0; }

}  // namespace

Frf estimate_frf(const WelchSpectra& s, Estimator e) {
  if (s.averages() == 0) throw std::logic_error("estimate_frf: no record was added");
  if (e == Estimator::closed_loop && !s.has_reference()) {
    throw InputError("", 0, "ref",
                     "the closed_loop estimator needs the reference column (none was given)");
  }
  const std::vector<double> f = s.freq_hz();
  const std::vector<double> suu = s.Suu();
  const std::vector<double> syy = s.Syy();
  const std::vector<std::complex<double>> suy = s.Suy();
  const std::vector<double> srr = s.Srr();
  const std::vector<std::complex<double>> sru = s.Sru();
  const std::vector<std::complex<double>> sry = s.Sry();
  const auto n_avg = static_cast<double>(s.averages());
  const double nyquist = 0.5 * s.sample_rate_hz();

  Frf out;
  out.set_meta("estimator", std::string(to_string(e)));
  out.set_meta("window", std::string(to_string(s.options().window)));
  out.set_meta("segment_samples", std::to_string(s.segment_samples()));
  out.set_meta("overlap", format_double(s.options().overlap));
  out.set_meta("averages", std::to_string(s.averages()));
  out.set_meta("sample_rate_hz", format_double(s.sample_rate_hz()));

  for (std::size_t k = 1; k < f.size() && f[k] < nyquist; ++k) {
    std::complex<double> h;
    switch (e) {
      case Estimator::h1:
        h = suy[k] / suu[k];
        break;
      case Estimator::h2:
        h = syy[k] / std::conj(suy[k]);
        break;
      case Estimator::hv:
        h = total_least_squares(suu[k], syy[k], suy[k]);
        break;
      case Estimator::closed_loop:
        h = sry[k] / sru[k];
        break;
    }
    double gamma2 = 0.0;
    double variance = 0.0;
    if (e == Estimator::closed_loop) {
      gamma2 = ratio_or_zero(std::norm(sry[k]), srr[k] * syy[k]);
      const double svv =
          std::max(0.0, syy[k] - 2.0 * std::real(std::conj(h) * suy[k]) + std::norm(h) * suu[k]);
      variance = srr[k] * svv / (2.0 * n_avg * std::norm(sru[k]));
    } else {
      gamma2 = ratio_or_zero(std::norm(suy[k]), suu[k] * syy[k]);
      variance = gamma2 > 0.0 ? (1.0 - gamma2) / (2.0 * n_avg * gamma2) * std::norm(h)
                              : std::numeric_limits<double>::infinity();
    }
    gamma2 = std::clamp(gamma2, 0.0, 1.0);
    const double sd = std::sqrt(std::max(0.0, variance));
    out.freq_hz.push_back(f[k]);
    out.G.push_back(h);
    out.coherence.push_back(gamma2);
    out.std_re.push_back(sd);
    out.std_im.push_back(sd);
  }
  return out;
}

Frf dft_frf(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
            double f0_hz, double f1_hz) {
  detail::require_sample_rate(sample_rate_hz);
  detail::require_same_length(u, y, "output");
  if (!(std::isfinite(f0_hz) && std::isfinite(f1_hz) && f0_hz >= 0.0 && f0_hz < f1_hz)) {
    throw InputError("", 0, "band",
                     "[" + format_double(f0_hz) + ", " + format_double(f1_hz) +
                         "] Hz is not a band with 0 <= f0 < f1");
  }
  if (u.size() < 2) {
    throw InputError("", 0, "record", detail::count_text(u.size()) + " samples is too short");
  }
  if (u.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw InputError("", 0, "record", detail::count_text(u.size()) + " samples is too long");
  }
  const detail::Scan scan_u = detail::scan(u, true);
  detail::require_finite(u, scan_u, "input");
  detail::require_finite(y, detail::scan(y, false), "output");
  detail::require_excitation(u, scan_u);

  const std::size_t n = u.size();
  const double df = sample_rate_hz / static_cast<double>(n);
  const std::size_t k_lo =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(f0_hz / df)));
  std::size_t k_hi = std::min((n - 1) / 2, static_cast<std::size_t>(std::floor(f1_hz / df)));
  while (k_hi >= k_lo && static_cast<double>(k_hi) * df > f1_hz) --k_hi;
  if (k_hi < k_lo) {
    throw InputError("", 0, "band",
                     "no DFT line within [" + format_double(f0_hz) + ", " + format_double(f1_hz) +
                         "] Hz (line spacing " + format_double(df) + " Hz)");
  }

  const std::size_t lines = n / 2 + 1;
  detail::RealBuffer in = detail::real_buffer(n);
  detail::ComplexBuffer U = detail::complex_buffer(lines);
  detail::ComplexBuffer Y = detail::complex_buffer(lines);
  const detail::R2cPlan plan(n, in.get(), U.get(), FFTW_ESTIMATE);
  std::copy(u.begin(), u.end(), in.get());
  plan.execute(in.get(), U.get());
  std::copy(y.begin(), y.end(), in.get());
  plan.execute(in.get(), Y.get());

  Frf out;
  out.set_meta("estimator", "dft");
  out.set_meta("window", std::string(to_string(Window::rectangular)));
  out.set_meta("segment_samples", std::to_string(n));
  out.set_meta("overlap", "0");
  out.set_meta("averages", "1");
  out.set_meta("sample_rate_hz", format_double(sample_rate_hz));
  // Only lines that carry excitation (docs/MATH.md §6.1's rule at 40 dB): a multisine's empty
  // lines hold noise over noise.
  std::vector<double> power((n - 1) / 2);
  for (std::size_t k = 0; k < power.size(); ++k) power[k] = std::norm(U[k + 1]);
  const double level = excitation_level(power, 40.0);
  for (std::size_t k = k_lo; k <= k_hi; ++k) {
    const double f = static_cast<double>(k) * df;
    if (f < f0_hz || !(power[k - 1] >= level)) continue;
    out.freq_hz.push_back(f);
    out.G.push_back(Y[k] / U[k]);
  }
  if (out.freq_hz.empty()) {
    throw InputError("", 0, "band", "the input excites no line in the band");
  }
  return out;
}

}  // namespace frf
