// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "fit_model.hpp"
#include "fit_solve.hpp"
#include "frf/error.hpp"
#include "frf/metadata.hpp"

namespace match {
namespace {

using Complex = std::complex<double>;
using detail::Api;
using detail::FitLines;

using frf::band_text;
using frf::fail;
using frf::kBandTolerance;
using frf::num;

constexpr double kZetaStart = 0.02;  // damping ratio of a damping that starts at 0

constexpr frfkit::EnumNames<FitMethod, 2> kMethodNames{
    {{{FitMethod::ceres, "ceres"}, {FitMethod::nlopt, "nlopt"}}}};

/// The weighted lines of the band (docs/MATH.md §8), after checking the FRF and the band.
FitLines select_lines(const frf::Frf& frf, const FitOptions& options, int parameters,
                      FitResult& result) {
  frf::check_frf(frf, 1);
  const std::size_t n = frf.freq_hz.size();
  std::tie(result.band_lo_hz, result.band_hi_hz) =
      frf::resolve_band(frf, options.band_lo_hz, options.band_hi_hz);
  const double lo = result.band_lo_hz * (1.0 - kBandTolerance);
  const double hi = result.band_hi_hz * (1.0 + kBandTolerance);
  FitLines lines;
  lines.form = {.period_s = options.sampled_period_s(),
                .hold = options.hold,
                .sensor_order = options.sensor_order};
  const bool sampled = lines.form.period_s > 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = frf.freq_hz[i];
    if (f < lo || f > hi) continue;
    const double w = frf::log_weight(frf, i);
    if (!(w > 0.0)) continue;  // coherence 0: the line carries nothing
    const double omega = detail::kTwoPi * f;
    lines.omega.push_back(omega);
    const double norm = std::norm(frf.G[i]);
    lines.log_mag.push_back(0.5 * std::log(norm));
    lines.mag2.push_back(norm);
    const double inv_abs = 1.0 / std::sqrt(norm);  // e^{−j arg Ĝ} = conj(Ĝ)/|Ĝ|, no trig
    lines.unwind_re.push_back(frf.G[i].real() * inv_abs);
    lines.unwind_im.push_back(-frf.G[i].imag() * inv_abs);
    if (sampled) lines.phase.push_back(std::arg(frf.G[i]));  // only SampledResiduals uses it
    lines.sqrt_w.push_back(std::sqrt(w));
  }
  if (lines.size() < static_cast<std::size_t>(parameters)) {
    fail("frf", "the band " + band_text(result.band_lo_hz, result.band_hi_hz) + " holds " +
                    std::to_string(lines.size()) +
                    " lines with non-zero coherence, fewer than the " + std::to_string(parameters) +
                    " parameters fitted");
  }
  return lines;
}

template <ModelType M>
FitResult fit(const frf::Frf& frf, const typename Api<M>::Params& start,
              const FitOptions& options) {
  options.validate();
  start.validate();
  using Model = detail::Model<M>;
  const int n_free =
      (options.fit_all ? Model::kParams : static_cast<int>(Model::kDampings.size())) +
      (options.delay ? 1 : 0) + (options.friction ? 1 : 0);
  FitResult result;
  result.model = typename Api<M>::Params{};
  const FitLines lines = select_lines(frf, options, n_free, result);
  detail::Theta<M> theta = Api<M>::values(start);
  for (std::size_t j = 0; j < Model::kDampings.size(); ++j) {
    double& d = theta[static_cast<std::size_t>(Model::kDampings[j])];
    const auto [inertia, stiffness] = Api<M>::kDampingScale[j];
    // ζ = d / (2√(J k)) (docs/MATH.md §2): a damping of 0 starts at ζ = 0.02.
    if (!(d > 0.0)) {
      d = 2.0 * kZetaStart *
          std::sqrt(theta[static_cast<std::size_t>(inertia)] *
                    theta[static_cast<std::size_t>(stiffness)]);
    }
  }
  if (options.delay || options.friction) {
    detail::solve<M, true>(lines, theta, start.total_inertia(), options, result);
  } else {
    detail::solve<M, false>(lines, theta, start.total_inertia(), options, result);
  }
  return result;
}

template <class Params>
std::vector<Complex> sampled_frf_of(const Params& p, std::span<const double> omega,
                                    const detail::SampledForm& form) {
  constexpr ModelType m =
      std::is_same_v<Params, TwoMassParams> ? ModelType::two_mass : ModelType::three_mass;
  using Model = detail::Model<m>;
  const auto theta = Api<m>::values(p);
  std::array<double, Model::kDegree + 1> n{};
  std::array<double, Model::kDegree + 1> d{};
  Model::polynomials(theta.data(), n.data(), d.data());
  std::vector<Complex> out(omega.size());
  if (!detail::sampled_frf(n, d, 0.0, form, omega, out)) {
    for (Complex& v : out) {
      if (!(std::isfinite(v.real()) && std::isfinite(v.imag()))) {
        v = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      }
    }
  }
  return out;
}

}  // namespace

namespace detail {

double cost_at(const ceres::CostFunction& cost, const double* x, std::vector<double>& r) {
  r.resize(static_cast<std::size_t>(cost.num_residuals()));
  const double* blocks[] = {x};
  if (!cost.Evaluate(blocks, r.data(), nullptr)) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const double v : r) sum += v * v;
  return std::isfinite(sum) ? 0.5 * sum : std::numeric_limits<double>::infinity();
}

}  // namespace detail

std::string_view to_string(FitMethod m) { return kMethodNames.name(m); }

std::optional<FitMethod> fit_method_from_string(std::string_view name) {
  return kMethodNames.value(name);
}

void FitOptions::validate() const {
  frf::check_band_option(band_lo_hz, band_hi_hz);
  if (hold == frf::Hold::zoh && !(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    fail("--fs", "a zoh hold needs a positive sample rate, got " + num(sample_rate_hz));
  }
  if (sensor_order < 0 || sensor_order > 2) {
    fail("sensor_order", "must be 0, 1 or 2, got " + std::to_string(sensor_order));
  }
  if (max_iterations < 1) {
    fail("--max-iterations", "must be at least 1, got " + std::to_string(max_iterations));
  }
}

double FitOptions::sampled_period_s() const {
  // A sensor's model with friction loses its digits where the pole −d_m/J_tot meets those at 0
  // (small d_m, the fit's start): such an FRF is fitted as continuous, as before the sensor model.
  const bool sampled = !continuous && !(friction && sensor_order > 0);
  return sampled && sample_rate_hz > 0.0 ? 1.0 / sample_rate_hz : 0.0;
}

FitOptions options_for(const frf::Frf& frf, FitOptions base) {
  const frf::Metadata& meta = frf.metadata;
  if (const auto hold = frf::find_meta(meta, "hold")) {
    const auto h = frf::hold_from_string(*hold);
    if (!h) {
      throw frf::InputError(meta.file, meta.line("hold"), "hold",
                            "unknown hold '" + *hold + "' (zoh or foh)");
    }
    base.hold = *h;
  }
  // A converted speed or position (docs/MATH.md §6.5): its sampled-data model. An FRF that says
  // its half-sample delay was removed but not from which quantity (before measured_quantity was
  // written) is fitted as continuous, to O((ωT)²).
  if (const auto q = frf::find_meta(meta, "measured_quantity")) {
    if (*q != "velocity" && *q != "position") {
      throw frf::InputError(meta.file, meta.line("measured_quantity"), "measured_quantity",
                            "unknown quantity '" + *q + "' (velocity or position)");
    }
    base.sensor_order = *q == "velocity" ? 1 : 2;
  } else if (frf::find_meta(meta, "half_sample_removed_s")) {
    base.continuous = true;
  }
  if (const auto rate = frf::meta_number(meta, "sample_rate_hz")) {
    if (!(*rate > 0.0)) {
      throw frf::InputError(meta.file, meta.line("sample_rate_hz"), "sample_rate_hz",
                            "must be positive, got " + num(*rate));
    }
    base.sample_rate_hz = *rate;
  }
  return base;
}

std::vector<Complex> sampled_motor_frf(const TwoMassParams& p, std::span<const double> omega_rad_s,
                                       double period_s, frf::Hold hold, int sensor_order) {
  return sampled_frf_of(p, omega_rad_s, {period_s, hold, sensor_order});
}

std::vector<Complex> sampled_motor_frf(const ThreeMassParams& p,
                                       std::span<const double> omega_rad_s, double period_s,
                                       frf::Hold hold, int sensor_order) {
  return sampled_frf_of(p, omega_rad_s, {period_s, hold, sensor_order});
}

FitResult fit_two_mass(const frf::Frf& frf, const TwoMassParams& start, const FitOptions& options) {
  return fit<ModelType::two_mass>(frf, start, options);
}

FitResult fit_three_mass(const frf::Frf& frf, const ThreeMassParams& start,
                         const FitOptions& options) {
  return fit<ModelType::three_mass>(frf, start, options);
}

}  // namespace match
