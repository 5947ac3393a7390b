// SPDX-License-Identifier: GPL-3.0-or-later
// Periodic excitation: the period read from the record, and the FRF estimated per period
// (docs/MATH.md §6.3).
#include "frf/periodic.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <string>
#include <vector>

#include "fftw_r2c.hpp"
#include "frf/error.hpp"
#include "frf/excited_band.hpp"

namespace frf {
namespace {

using cd = std::complex<double>;

/// ρ(L) of detect_period must reach this to count as a repetition…
constexpr double kPeriodicCorrelation = 0.9;
/// …and the first lag of the period lies within this of the largest ρ (2L ties with L).
constexpr double kPeakTie = 0.01;
/// Lags before ρ first falls below this are the record's own smoothness, not a period.
constexpr double kDecorrelated = 0.5;
/// A line carries excitation when |Ū|² is within this many dB of the strong lines
/// (excitation_level)…
constexpr double kLineLevelDb = 40.0;
/// …and stands this far above its own spread between periods, |Ū|² ≥ 10 var Ū.
constexpr double kLineSnr = 10.0;
/// The shortest period [samples] either function accepts.
constexpr std::size_t kMinPeriod = 8;

std::vector<double> mean_free(std::span<const double> x, const char* field) {
  std::vector<double> out(x.begin(), x.end());
  for (const double v : out) {
    if (!std::isfinite(v)) throw InputError("", 0, field, "must be finite");
  }
  const double mean = std::accumulate(out.begin(), out.end(), 0.0) / static_cast<double>(x.size());
  for (double& v : out) v -= mean;
  return out;
}

/// r(L) = Σ_k x_k x_{k+L} for L = 0 … N−1: the inverse DFT of |X|² with X the DFT of x padded
/// to M ≥ 2N (no wrap-around; M the fast FFT length). |X|² is real and even, so its inverse DFT
/// is the real part of its forward one, divided by M.
std::vector<double> autocorrelation(const std::vector<double>& x) {
  // One plan and one pair of buffers for both transforms: at 60 000 samples each fresh
  // megabyte costs more in page faults than the FFT itself.
  const std::size_t M = detail::fast_fft_length(2 * x.size());
  const detail::RealBuffer in = detail::real_buffer(M);
  const detail::ComplexBuffer out = detail::complex_buffer(M / 2 + 1);
  const detail::R2cPlan plan(M, in.get(), out.get(), FFTW_ESTIMATE);
  std::fill(std::copy(x.begin(), x.end(), in.get()), in.get() + M, 0.0);
  plan.execute(in.get(), out.get());
  for (std::size_t m = 0; m < M; ++m) in[m] = std::norm(out[std::min(m, M - m)]);
  plan.execute(in.get(), out.get());
  std::vector<double> r(x.size());
  for (std::size_t L = 0; L < r.size(); ++L) r[L] = out[L].real() / static_cast<double>(M);
  return r;
}

/// ρ(L) for L = 0 … N/2: r(L) over the energies of the two overlapping stretches.
std::vector<double> normalised_correlation(const std::vector<double>& x) {
  const std::vector<double> r = autocorrelation(x);
  std::vector<double> energy(x.size() + 1, 0.0);  // energy[k] = Σ_{i<k} x_i²
  for (std::size_t k = 0; k < x.size(); ++k) energy[k + 1] = energy[k] + x[k] * x[k];
  const std::size_t n = x.size();
  std::vector<double> rho(n / 2 + 1, 0.0);
  for (std::size_t L = 0; L < rho.size(); ++L) {
    const double head = energy[n - L];
    const double tail = energy[n] - energy[L];
    if (head > 0.0 && tail > 0.0) rho[L] = r[L] / std::sqrt(head * tail);
  }
  return rho;
}

[[noreturn]] void fail(const char* field, const std::string& reason) {
  throw InputError("", 0, field, reason);
}

/// Per line, the running means and centred sums of the periods' DFTs (Welford's update,
/// which keeps the spread exact when it is tiny next to the mean).
struct PeriodSums {
  std::vector<cd> mean_u, mean_y, s_yu;
  std::vector<double> s_uu, s_yy;
  std::size_t periods = 0;

  explicit PeriodSums(std::size_t lines)
      : mean_u(lines), mean_y(lines), s_yu(lines), s_uu(lines), s_yy(lines) {}

  // NOLINTBEGIN(bugprone-easily-swappable-parameters): input, then output, as everywhere
  void add(const cd* U, const cd* Y) {
    // NOLINTEND(bugprone-easily-swappable-parameters)
    ++periods;
    const auto n = static_cast<double>(periods);
    for (std::size_t k = 0; k < mean_u.size(); ++k) {
      const cd du = U[k] - mean_u[k];
      const cd dy = Y[k] - mean_y[k];
      mean_u[k] += du / n;
      mean_y[k] += dy / n;
      const cd eu = U[k] - mean_u[k];
      const cd ey = Y[k] - mean_y[k];
      s_uu[k] += (du * std::conj(eu)).real();
      s_yy[k] += (dy * std::conj(ey)).real();
      s_yu[k] += dy * std::conj(eu);
    }
  }
};

/// The periods used: `count` of `length` samples from sample `first` on.
struct Periods {
  std::size_t first = 0;
  std::size_t length = 0;
  std::size_t count = 0;
};

/// The samples of `y` in the periods used, less the drift b·k that the means of its periods
/// show (a position under a zero-mean torque drifts with the initial speed; the drift is the
/// same in every period's DFT and would not show in their spread, docs/MATH.md §6.3).
std::vector<double> without_drift(std::span<const double> y, const Periods& used) {
  const std::size_t first = used.first;
  const std::size_t L = used.length;
  const std::size_t periods = used.count;
  std::vector<double> means(periods);
  for (std::size_t p = 0; p < periods; ++p) {
    const auto begin = y.begin() + static_cast<std::ptrdiff_t>(first + p * L);
    means[p] = std::accumulate(begin, begin + static_cast<std::ptrdiff_t>(L), 0.0) /
               static_cast<double>(L);
  }
  // Least-squares slope of the period means over the period index, per sample.
  const double pm = 0.5 * static_cast<double>(periods - 1);
  double num = 0.0;
  double den = 0.0;
  for (std::size_t p = 0; p < periods; ++p) {
    num += (static_cast<double>(p) - pm) * means[p];
    den += (static_cast<double>(p) - pm) * (static_cast<double>(p) - pm);
  }
  const double slope = num / den / static_cast<double>(L);
  std::vector<double> out(y.begin() + static_cast<std::ptrdiff_t>(first),
                          y.begin() + static_cast<std::ptrdiff_t>(first + periods * L));
  for (std::size_t k = 0; k < out.size(); ++k) out[k] -= slope * static_cast<double>(k);
  return out;
}

/// The sums over the periods used of u (the whole record) and y (already cut to them).
PeriodSums sum_periods(std::span<const double> u, const std::vector<double>& y,
                       const Periods& used) {
  const std::size_t L = used.length;
  const std::size_t periods = used.count;
  const std::size_t lines = (L - 1) / 2;  // 0 < k < L/2
  const detail::RealBuffer in = detail::real_buffer(L);
  const detail::ComplexBuffer U = detail::complex_buffer(L / 2 + 1);
  const detail::ComplexBuffer Y = detail::complex_buffer(L / 2 + 1);
  const detail::R2cPlan plan(L, in.get(), U.get(), FFTW_ESTIMATE);
  PeriodSums sums(lines);
  for (std::size_t p = 0; p < periods; ++p) {
    std::copy_n(u.begin() + static_cast<std::ptrdiff_t>(used.first + p * L), L, in.get());
    plan.execute(in.get(), U.get());
    std::copy_n(y.begin() + static_cast<std::ptrdiff_t>(p * L), L, in.get());
    plan.execute(in.get(), Y.get());
    sums.add(U.get() + 1, Y.get() + 1);
  }
  return sums;
}

}  // namespace

std::optional<Period> detect_period(std::span<const double> x) {
  if (x.size() < 2 * kMinPeriod) return std::nullopt;
  const std::vector<double> rho = normalised_correlation(mean_free(x, "u"));
  const auto decorrelated =
      std::find_if(rho.begin() + 1, rho.end(), [](double v) { return v < kDecorrelated; });
  if (decorrelated == rho.end()) return std::nullopt;
  const auto first = std::max<std::ptrdiff_t>(decorrelated - rho.begin(), kMinPeriod);
  if (first >= static_cast<std::ptrdiff_t>(rho.size())) return std::nullopt;
  const double best = *std::max_element(rho.begin() + first, rho.end());
  if (best < kPeriodicCorrelation) return std::nullopt;
  auto L = static_cast<std::size_t>(
      std::find_if(rho.begin() + first, rho.end(),
                   [&](double v) { return v >= std::max(best - kPeakTie, kPeriodicCorrelation); }) -
      rho.begin());
  while (L + 1 < rho.size() && rho[L + 1] > rho[L]) ++L;  // to the top of that peak
  return Period{.samples = L, .count = x.size() / L, .correlation = rho[L]};
}

Frf periodic_frf(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
                 const PeriodicOptions& options) {
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    fail("--fs", "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  if (y.size() != u.size()) fail("y", "must have as many samples as the input");
  const std::size_t L = options.period_samples;
  if (L < kMinPeriod) fail("period", "must be at least 8 samples, got " + std::to_string(L));
  const std::size_t count = u.size() / L;
  const std::size_t skip = options.skip_periods.value_or(count >= 3 ? 1 : 0);
  if (count < skip + 2) {
    fail("period", "needs at least 2 periods of " + std::to_string(L) + " samples after " +
                       std::to_string(skip) + " skipped; the record holds " +
                       std::to_string(count));
  }
  const double nyquist = sample_rate_hz / 2.0;
  if (options.f1_hz >= nyquist) {
    fail("--f1", "must be below the Nyquist frequency " + format_double(nyquist) + " Hz, got " +
                     format_double(options.f1_hz));
  }
  const std::size_t periods = count - skip;
  const Periods used{.first = skip * L, .length = L, .count = periods};
  const PeriodSums sums =
      sum_periods(mean_free(u, "u"), without_drift(mean_free(y, "y"), used), used);

  std::vector<double> power(sums.mean_u.size());
  for (std::size_t k = 0; k < power.size(); ++k) power[k] = std::norm(sums.mean_u[k]);
  const double level = excitation_level(power, kLineLevelDb);
  const double df = sample_rate_hz / static_cast<double>(L);
  const bool whole = options.f0_hz == 0.0 && options.f1_hz == 0.0;
  const auto P = static_cast<double>(periods);
  Frf out;
  for (std::size_t k = 0; k < power.size(); ++k) {
    const double f = static_cast<double>(k + 1) * df;
    const bool in_band = whole || (f >= options.f0_hz && f <= options.f1_hz);
    // The spread of Ū itself: var Ū = s_uu / (P (P − 1)).
    const double var_u = sums.s_uu[k] / (P * (P - 1.0));
    const bool excited = power[k] >= level && power[k] > 0.0 && power[k] >= kLineSnr * var_u;
    if (!in_band || !excited) continue;
    const cd G = sums.mean_y[k] / sums.mean_u[k];
    // Σ_p |Y_p − Ĝ U_p|² = Σ_p |(Y_p − Ȳ) − Ĝ (U_p − Ū)|², since Ȳ = Ĝ Ū.
    const double spread = std::max(0.0, sums.s_yy[k] - 2.0 * (std::conj(G) * sums.s_yu[k]).real() +
                                            std::norm(G) * sums.s_uu[k]);
    const double var = spread / (P * (P - 1.0) * power[k]);
    out.freq_hz.push_back(f);
    out.G.push_back(G);
    out.std_re.push_back(std::sqrt(var / 2.0));
    out.std_im.push_back(std::sqrt(var / 2.0));
    const double total = std::norm(G) + var;
    out.coherence.push_back(total > 0.0 ? std::norm(G) / total : 0.0);
  }
  if (out.freq_hz.empty()) fail("u", "excites no line in the band");
  out.set_meta("estimator", "periodic");
  out.set_meta("period_samples", std::to_string(L));
  out.set_meta("periods", std::to_string(periods));
  out.set_meta("periods_skipped", std::to_string(skip));
  out.set_meta("sample_rate_hz", format_double(sample_rate_hz));
  return out;
}

}  // namespace frf
