// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/lpm.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "common/text.hpp"
#include "fftw_r2c.hpp"
#include "frf/error.hpp"
#include "frf/sensor.hpp"

namespace frf {
namespace {

using cd = std::complex<double>;

constexpr int kMaxOrder = 4;
constexpr int kMaxHalfWidth = 40;
/// Residual degrees of freedom the transient fit must keep (LpmOptions::half_width).
constexpr int kMinDof = 4;
/// A first sample at most this fraction of the record's rms counts as "at rest".
constexpr double kRestFraction = 0.05;
/// Zeros put in front of a record at rest, as a fraction of its length.
constexpr std::size_t kPadDivisor = 4;
/// A record must hold at least this many windows of 2n + 1 lines in (0, fs/2).
constexpr std::size_t kMinWindowsPerRecord = 4;
/// A band edge within this fraction of a line spacing of a line takes the line in.
constexpr double kLineSlack = 1e-9;

constexpr int kMaxRows = 2 * kMaxHalfWidth + 1;
constexpr int kMaxCols = 2 * (kMaxOrder + 1);

// Fixed maximum sizes: the per-line fits live on the stack and never allocate.
using Regressor =
    Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, kMaxCols>;
using Column = Eigen::Matrix<cd, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1>;
using Params = Eigen::Matrix<cd, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxCols, 1>;

void check_record(const char* field, std::span<const double> x) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      fail(field, "sample " + std::to_string(i) + " is not finite (" + format_double(x[i]) + ")");
    }
  }
}

/// One local fit's outcome: Ĝ = g_0, its variance and the noise variance σ²_V.
struct LocalFit {
  cd g;
  double var_g = 0.0;
  double noise_var = 0.0;
};

/// Least squares of one window: scaled regressor K (rows × cols) and data y.
class LocalSolver {
 public:
  explicit LocalSolver(int rows) : qr_(rows, kMaxCols), c_(rows), z_(kMaxCols) {}

  /// Fits the first `cols` columns of K to y; Ĝ = θ_0 / u_scale.
  LocalFit fit(const Regressor& K, int cols, const Column& y, double u_scale) {
    const Eigen::Index rows = K.rows();
    qr_.compute(K.leftCols(cols));
    c_ = y;
    c_.applyOnTheLeft(qr_.householderQ().adjoint());
    const auto R = qr_.matrixQR().topLeftCorner(cols, cols).triangularView<Eigen::Upper>();
    Params theta = c_.head(cols);
    R.solveInPlace(theta);
    const auto dof = static_cast<double>(rows - cols);
    const double noise_var = c_.tail(rows - cols).squaredNorm() / dof;
    // (Kᴴ K)⁻¹₀₀ = ‖R⁻ᴴ e_0‖².
    z_.setZero(cols);
    z_(0) = 1.0;
    qr_.matrixQR()
        .topLeftCorner(cols, cols)
        .adjoint()
        .triangularView<Eigen::Lower>()
        .solveInPlace(z_);
    LocalFit out;
    out.g = theta(0) / u_scale;
    out.noise_var = noise_var;
    out.var_g = noise_var * z_.squaredNorm() / (u_scale * u_scale);
    return out;
  }

 private:
  Eigen::HouseholderQR<Regressor> qr_;
  Column c_;
  Params z_;
};

/// Throws InputError unless the record and the sample rate suit `options` (already valid).
void check_inputs(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
                  const LpmOptions& options) {
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    fail("--fs", "must be finite and positive, got " + format_double(sample_rate_hz));
  }
  const bool whole = options.f0_hz == 0.0 && options.f1_hz == 0.0;
  if (!whole && !(options.f1_hz < sample_rate_hz / 2.0)) {
    fail("--f1", "must be below the Nyquist frequency " + format_double(sample_rate_hz / 2.0) +
                     " Hz, got " + format_double(options.f1_hz));
  }
  if (y.size() != u.size()) {
    fail("y", "has " + std::to_string(y.size()) + " samples but u has " + std::to_string(u.size()) +
                  "; the record needs one output sample per input");
  }
  check_record("u", u);
  check_record("y", y);
  const int n = options.effective_half_width();
  const std::size_t N = u.size();
  const std::size_t min_lines = kMinWindowsPerRecord * static_cast<std::size_t>(2 * n + 1);
  const std::size_t record_lines = N == 0 ? 0 : (N - 1) / 2;
  if (record_lines < min_lines) {
    fail("u", "the record has " + std::to_string(record_lines) +
                  " DFT lines in (0, fs/2), fewer than 4 (2n + 1) = " + std::to_string(min_lines) +
                  " at --lpm-half-width " + std::to_string(n) + "; use a longer record");
  }
  if (std::all_of(u.begin(), u.end(), [&](double v) { return v == u[0]; })) {
    fail("input", "is constant at " + format_double(u[0]) + " (no excitation)");
  }
}

/// The DFTs of u and y, each with `pad` zeros in front (M = N + pad samples).
struct Spectra {
  std::vector<cd> U;
  std::vector<cd> Y;
  std::size_t M = 0;
};

// NOLINTNEXTLINE(bugprone-easily-swappable-parameters): input then output, as every estimator
Spectra padded_spectra(std::span<const double> u, std::span<const double> y, std::size_t pad) {
  Spectra out;
  out.M = u.size() + pad;
  const std::size_t lines = out.M / 2 + 1;
  // One plan and one pair of buffers for both transforms (planning an FFT of a length with large
  // prime factors costs as much as running it).
  const detail::RealBuffer in = detail::real_buffer(out.M);
  const detail::ComplexBuffer spectrum = detail::complex_buffer(lines);
  const detail::R2cPlan plan(out.M, in.get(), spectrum.get(), FFTW_ESTIMATE);
  std::fill(in.get(), in.get() + pad, 0.0);
  const auto dft = [&](std::span<const double> x) {
    std::copy(x.begin(), x.end(), in.get() + pad);
    plan.execute(in.get(), spectrum.get());
    return std::vector<cd>(spectrum.get(), spectrum.get() + lines);
  };
  out.U = dft(u);
  out.Y = dft(y);
  return out;
}

/// The lines k_lo … k_hi of [f0, f1] (all of 1 … k_max for 0, 0) at line spacing df [Hz].
std::pair<int, int> line_range(const LpmOptions& options, double df, int k_max) {
  if (options.f0_hz == 0.0 && options.f1_hz == 0.0) return {1, k_max};
  const int k_lo = std::max(1, static_cast<int>(std::ceil(options.f0_hz / df - kLineSlack)));
  const int k_hi = std::min(k_max, static_cast<int>(std::floor(options.f1_hz / df + kLineSlack)));
  if (k_lo > k_hi) {
    fail("--f1", "no DFT line lies in [--f0, --f1] = [" + format_double(options.f0_hz) + ", " +
                     format_double(options.f1_hz) + "] Hz (line spacing " + format_double(df) +
                     " Hz); widen the band");
  }
  return {k_lo, k_hi};
}

/// The local polynomial fit at each line (docs/MATH.md §6): the window of 2n + 1 lines around
/// it, Y = G(x) U + T(x) with G and T polynomials of order R in the scaled offset x; the
/// regressor and the solvers are allocated once and reused for every line.
class LocalModel {
 public:
  /// `den`: A(z) at lines 0 … k_max (LpmOptions::poles), or empty.
  LocalModel(const LpmOptions& options, const Spectra& s, int k_max, std::vector<cd> den)
      : s_(s),
        n_(options.effective_half_width()),
        window_(2 * n_ + 1),
        p_(options.order + 1),
        k_max_(k_max),
        choose_transient_(options.choose_transient),
        den_(std::move(den)),
        K_(window_, 2 * p_),
        Yw_(window_),
        with_transient_(window_),
        without_transient_(window_) {}

  /// Ĝ, its standard deviations and the coherence at line k, into entry j of `out`.
  void estimate(int k, std::size_t j, Frf& out) {
    const int start = std::clamp(k - n_, 1, k_max_ - 2 * n_);
    const auto first = static_cast<std::size_t>(start);
    double u_power = 0.0;
    for (int i = 0; i < window_; ++i) {
      u_power += std::norm(s_.U[first + static_cast<std::size_t>(i)]);
    }
    const double u_scale = std::sqrt(u_power / window_);
    if (!(u_scale > 0.0)) {
      out.G[j] = 0.0;
      out.std_re[j] = out.std_im[j] = std::numeric_limits<double>::infinity();
      out.coherence[j] = 0.0;
      return;
    }
    for (int i = 0; i < window_; ++i) {
      const std::size_t line = first + static_cast<std::size_t>(i);
      const double x = static_cast<double>(start + i - k) / n_;
      // a_k(r) = A(z_k)/A(z_{k+r}): 1 at the line itself, so Ĝ(k) = g_0 either way.
      const cd a = den_.empty() ? cd(1.0) : den_[static_cast<std::size_t>(k)] / den_[line];
      const cd u_i = s_.U[line] / u_scale;
      cd power = a;  // a_k(r) x^c
      for (int c = 0; c < p_; ++c) {
        K_(i, c) = u_i * power;
        K_(i, p_ + c) = power;
        power *= x;
      }
      Yw_(i) = s_.Y[line];
    }
    const LocalFit a = with_transient_.fit(K_, 2 * p_, Yw_, u_scale);
    LocalFit best = a;
    if (choose_transient_) {
      const LocalFit b = without_transient_.fit(K_, p_, Yw_, u_scale);
      if (b.var_g < a.var_g) best = b;
    }
    out.G[j] = best.g;
    out.std_re[j] = out.std_im[j] = std::sqrt(best.var_g / 2.0);
    const double signal = std::norm(best.g) * std::norm(s_.U[static_cast<std::size_t>(k)]);
    out.coherence[j] = signal + best.noise_var > 0.0 ? signal / (signal + best.noise_var) : 1.0;
  }

 private:
  const Spectra& s_;
  int n_;       // half width
  int window_;  // 2n + 1 lines
  int p_;       // R + 1 coefficients per polynomial
  int k_max_;
  bool choose_transient_;
  std::vector<cd> den_;
  Regressor K_;
  Column Yw_;
  LocalSolver with_transient_;
  LocalSolver without_transient_;
};

/// A(z) = Π (z − e^{sT})(z − e^{s̄T}) over the poles at z = e^{j 2π k/M}, k = 0 … k_max
/// (docs/MATH.md §6.6); empty without poles.
std::vector<cd> pole_factor(std::span<const Mode> poles, std::size_t M, int k_max,
                            double sample_rate_hz) {
  if (poles.empty()) return {};
  const double T = 1.0 / sample_rate_hz;
  std::vector<cd> z_p;
  for (const Mode& p : poles) z_p.push_back(std::exp(p.s() * T));
  std::vector<cd> den(static_cast<std::size_t>(k_max) + 1);
  for (std::size_t k = 0; k < den.size(); ++k) {
    const cd z =
        std::polar(1.0, 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(M));
    cd a = 1.0;
    for (const cd& q : z_p) a *= (z - q) * (z - std::conj(q));
    den[k] = a;
  }
  return den;
}

std::string poles_text(std::span<const Mode> poles) {
  std::string out;
  for (const Mode& p : poles) {
    out += (out.empty() ? "" : " ") + format_double(p.omega_rad_s / (2.0 * std::numbers::pi)) +
           ":" + format_double(p.zeta);
  }
  return out;
}

}  // namespace

int LpmOptions::effective_half_width() const { return half_width == 0 ? order + 3 : half_width; }

void LpmOptions::validate() const {
  if (order < 0 || order > kMaxOrder) {
    fail("--lpm-order",
         "must be between 0 and " + std::to_string(kMaxOrder) + ", got " + std::to_string(order));
  }
  // dof = 2n + 1 − 2(R + 1) ≥ kMinDof.
  const int min_half_width = (2 * (order + 1) + kMinDof) / 2;
  if (half_width != 0 && (half_width < min_half_width || half_width > kMaxHalfWidth)) {
    fail("--lpm-half-width", "must be 0 (automatic) or between " + std::to_string(min_half_width) +
                                 " (4 residual degrees of freedom at --lpm-order " +
                                 std::to_string(order) + ") and " + std::to_string(kMaxHalfWidth) +
                                 ", got " + std::to_string(half_width));
  }
  if (!std::isfinite(f0_hz) || f0_hz < 0.0) {
    fail("--f0", "must be finite and non-negative, got " + format_double(f0_hz));
  }
  if (!std::isfinite(f1_hz)) fail("--f1", "must be finite, got " + format_double(f1_hz));
  for (const Mode& p : poles) {
    if (!(std::isfinite(p.omega_rad_s) && p.omega_rad_s > 0.0 && p.zeta > 0.0 && p.zeta < 1.0)) {
      fail("poles", "each needs a finite positive ω and 0 < ζ < 1, got ω " +
                        format_double(p.omega_rad_s) + " rad/s, ζ " + format_double(p.zeta));
    }
  }
  const bool whole = f0_hz == 0.0 && f1_hz == 0.0;
  if (!whole && !(f1_hz > f0_hz)) {
    fail("--f1", "must be above --f0 (" + format_double(f0_hz) +
                     " Hz), or both 0 for all lines, "
                     "got " +
                     format_double(f1_hz));
  }
}

Frf lpm(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
        const LpmOptions& options) {
  options.validate();
  check_inputs(u, y, sample_rate_hz, options);
  const bool at_rest =
      std::abs(u[0]) <= kRestFraction * rms(u) && std::abs(y[0]) <= kRestFraction * rms(y);
  const bool pad = options.pad_front && at_rest;
  const Spectra spectra = padded_spectra(u, y, pad ? u.size() / kPadDivisor : 0);

  // Lines strictly inside (0, fs/2): 1 … k_max.
  const auto k_max = static_cast<int>((spectra.M - 1) / 2);
  const double df = sample_rate_hz / static_cast<double>(spectra.M);
  const auto [k_lo, k_hi] = line_range(options, df, k_max);

  Frf out;
  const auto lines = static_cast<std::size_t>(k_hi) - static_cast<std::size_t>(k_lo) + 1;
  out.freq_hz.resize(lines);
  out.G.resize(lines);
  out.coherence.resize(lines);
  out.std_re.resize(lines);
  out.std_im.resize(lines);
  LocalModel model(options, spectra, k_max,
                   pole_factor(options.poles, spectra.M, k_max, sample_rate_hz));
  for (int k = k_lo; k <= k_hi; ++k) {
    const std::size_t j = static_cast<std::size_t>(k) - static_cast<std::size_t>(k_lo);
    out.freq_hz[j] = k * df;
    model.estimate(k, j, out);
  }

  out.set_meta("estimator", "lpm");
  out.set_meta("lpm_order", std::to_string(options.order));
  out.set_meta("lpm_half_width", std::to_string(options.effective_half_width()));
  out.set_meta("sample_rate_hz", format_double(sample_rate_hz));
  out.set_meta("lpm_pad_front", pad ? "true" : "false");
  if (!options.poles.empty()) out.set_meta("lpm_poles", poles_text(options.poles));
  return out;
}

Frf lpm_closed_loop(std::span<const double> r, std::span<const double> u, std::span<const double> y,
                    double sample_rate_hz, const LpmOptions& options) {
  if (u.size() != y.size()) {
    fail("u", "has " + std::to_string(u.size()) + " samples but y has " + std::to_string(y.size()));
  }
  Frf ry = lpm(r, y, sample_rate_hz, options);
  Frf ru = lpm(r, u, sample_rate_hz, options);
  if (ry.freq_hz != ru.freq_hz) {  // one record padded, the other not: neither
    LpmOptions unpadded = options;
    unpadded.pad_front = false;
    ry = lpm(r, y, sample_rate_hz, unpadded);
    ru = lpm(r, u, sample_rate_hz, unpadded);
  }
  Frf out = ry;
  for (std::size_t i = 0; i < out.G.size(); ++i) {
    if (ru.G[i] == 0.0) {
      fail("u", "the reference does not reach the input at " + format_double(ru.freq_hz[i]) +
                    " Hz (G_ru = 0)");
    }
    out.G[i] = ry.G[i] / ru.G[i];
    const double var_ry = 2.0 * ry.std_re[i] * ry.std_re[i];
    const double var_ru = 2.0 * ru.std_re[i] * ru.std_re[i];
    const double var = (var_ry + std::norm(out.G[i]) * var_ru) / std::norm(ru.G[i]);
    out.std_re[i] = out.std_im[i] = std::sqrt(var / 2.0);
    out.coherence[i] = ry.coherence[i] * ru.coherence[i];
  }
  out.set_meta("estimator", "lpm_closed_loop");
  return out;
}

}  // namespace frf
