// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/fit.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "fit_model.hpp"
#include "frf/error.hpp"
#include "frf/metadata.hpp"

namespace match {
namespace {

using Complex = std::complex<double>;
using detail::FitLines;

constexpr double kZetaStart = 0.02;      // damping ratio of a damping that starts at 0
constexpr double kBandTolerance = 1e-9;  // relative slack at the FRF's first and last line
constexpr double kSearchFactor = 10.0;   // NLopt box: each θ within a factor 10 of the start
constexpr double kWeightCap = 0.999;     // docs/MATH.md §8: w = γ²/(1 − min(γ², 0.999))

[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw frf::InputError("", 0, field, reason);
}

std::string num(double v) { return frf::format_double(v); }

std::string band_text(double lo, double hi) { return num(lo) + "–" + num(hi) + " Hz"; }

/// The parameter structs as arrays in docs/FORMATS.md §4's order, and the (inertia, stiffness)
/// each damping's ζ = 0.02 start is scaled by: d = 2ζ √(J k) (docs/MATH.md §2).
template <ModelType M>
struct Api;

template <>
struct Api<ModelType::two_mass> {
  using Params = TwoMassParams;
  static constexpr std::array<std::array<int, 2>, 1> kDampingScale{{{1, 2}}};
  static std::array<double, 4> values(const Params& p) { return {p.J_m, p.J_g, p.k_g, p.d_g}; }
  static void store(const double* v, FitResult& r) {
    r.model = ModelType::two_mass;
    r.two_mass = {v[0], v[1], v[2], v[3]};
  }
};

template <>
struct Api<ModelType::three_mass> {
  using Params = ThreeMassParams;
  static constexpr std::array<std::array<int, 2>, 2> kDampingScale{{{1, 3}, {2, 4}}};
  static std::array<double, 7> values(const Params& p) {
    return {p.J_m, p.J_g, p.J_l, p.k_g, p.k_l, p.d_g, p.d_l};
  }
  static void store(const double* v, FitResult& r) {
    r.model = ModelType::three_mass;
    r.three_mass = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
};

constexpr std::array<std::pair<FitMethod, std::string_view>, 2> kMethodNames{{
    {FitMethod::ceres, "ceres"},
    {FitMethod::nlopt, "nlopt"},
}};

/// The weighted lines of the band (docs/MATH.md §8), after checking the FRF and the band.
FitLines select_lines(const frf::Frf& frf, const FitOptions& options, int parameters,
                      FitResult& result) {
  frf::check_frf(frf, 1);
  const std::size_t n = frf.freq_hz.size();
  std::tie(result.band_lo_hz, result.band_hi_hz) =
      frf::resolve_band(frf, options.band_lo_hz, options.band_hi_hz);
  const double lo = result.band_lo_hz * (1.0 - kBandTolerance);
  const double hi = result.band_hi_hz * (1.0 + kBandTolerance);
  const bool zoh = options.hold == frf::Hold::zoh;
  FitLines lines;
  lines.period_s = zoh ? 1.0 / options.sample_rate_hz : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = frf.freq_hz[i];
    if (f < lo || f > hi) continue;
    double w = 1.0;
    if (!frf.coherence.empty()) {
      const double c = frf.coherence[i];
      w = c / (1.0 - std::min(c, kWeightCap));
    }
    if (!(w > 0.0)) continue;  // coherence 0: the line carries nothing
    const double omega = detail::kTwoPi * f;
    lines.omega.push_back(omega);
    const double norm = std::norm(frf.G[i]);
    lines.log_mag.push_back(0.5 * std::log(norm));
    lines.mag2.push_back(norm);
    const double inv_abs = 1.0 / std::sqrt(norm);  // e^{−j arg Ĝ} = conj(Ĝ)/|Ĝ|, no trig
    lines.unwind_re.push_back(frf.G[i].real() * inv_abs);
    lines.unwind_im.push_back(-frf.G[i].imag() * inv_abs);
    if (zoh) lines.phase.push_back(std::arg(frf.G[i]));  // only ZohResiduals uses it
    lines.sqrt_w.push_back(std::sqrt(w));
    if (zoh) lines.z_inv.push_back(std::polar(1.0, -omega * lines.period_s));
  }
  if (lines.size() < static_cast<std::size_t>(parameters)) {
    fail("frf", "the band " + band_text(result.band_lo_hz, result.band_hi_hz) + " holds " +
                    std::to_string(lines.size()) +
                    " lines with non-zero coherence, fewer than the " + std::to_string(parameters) +
                    " parameters fitted");
  }
  return lines;
}

/// ½ Σ r² at x over the cost's residuals (r is scratch), or +∞ when the model cannot be
/// evaluated.
double cost_at(const ceres::CostFunction& cost, const double* x, std::vector<double>& r) {
  r.resize(static_cast<std::size_t>(cost.num_residuals()));
  const double* blocks[] = {x};
  if (!cost.Evaluate(blocks, r.data(), nullptr)) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const double v : r) sum += v * v;
  return std::isfinite(sum) ? 0.5 * sum : std::numeric_limits<double>::infinity();
}

/// The cost function Ceres and NLopt minimise, and the 2K weighted line residuals at x (real
/// parts, then imaginary parts) for the error figures.
struct Cost {
  ceres::CostFunction* function;  // owned by the ceres::Problem it is added to
  std::function<bool(const double*, double*)> line_residuals;
};

template <ModelType M, bool kExtras>
Cost make_cost(const FitLines& lines) {
  using L = detail::Layout<M, kExtras>;
  const int residuals = 2 * static_cast<int>(lines.size());
  if (lines.period_s > 0.0) {
    using F = detail::ZohResiduals<M, kExtras>;
    return {new ceres::NumericDiffCostFunction<F, ceres::CENTRAL, ceres::DYNAMIC, L::kSize>(
                new F{&lines}, ceres::TAKE_OWNERSHIP, residuals),
            F{&lines}};
  }
  auto* cost = new detail::ContinuousCost<M, kExtras>(&lines);
  return {cost, [cost](const double* x, double* r) { return cost->line_residuals(x, r); }};
}

/// (JᵀJ)⁻¹ over the free columns of the Jacobian of `cost` at x (p × p, in free_index's
/// order), by the eigen-decomposition of the column-equilibrated JᵀJ; false when it cannot be
/// evaluated or is rank deficient (reciprocal condition of the equilibrated JᵀJ below 1e-14,
/// Ceres' DENSE_SVD default).
bool inverse_normal_matrix(const ceres::CostFunction& cost, const double* x, int size,
                           const std::vector<int>& free_index, Eigen::MatrixXd& out) {
  constexpr double kMinReciprocalCondition = 1e-14;
  const auto rows = static_cast<Eigen::Index>(cost.num_residuals());
  const auto p = static_cast<Eigen::Index>(free_index.size());
  std::vector<double> r(static_cast<std::size_t>(rows));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(rows, size);
  const double* blocks[] = {x};
  double* jacobians[] = {jac.data()};
  if (!cost.Evaluate(blocks, r.data(), jacobians) || !jac.allFinite()) return false;
  Eigen::MatrixXd j(rows, p);
  Eigen::VectorXd scale(p);
  for (Eigen::Index c = 0; c < p; ++c) {
    j.col(c) = jac.col(free_index[static_cast<std::size_t>(c)]);
    const double norm = j.col(c).norm();
    if (!(norm > 0.0)) return false;
    scale(c) = 1.0 / norm;
    j.col(c) *= scale(c);
  }
  const Eigen::MatrixXd h = j.transpose() * j;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(h);
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eigen.eigenvalues();  // ascending
  if (!(lambda(0) > kMinReciprocalCondition * lambda(p - 1))) return false;
  out = scale.asDiagonal() * eigen.eigenvectors() * lambda.cwiseInverse().asDiagonal() *
        eigen.eigenvectors().transpose() * scale.asDiagonal();
  return true;
}

/// The solve on prepared lines from the start θ (dampings already positive).
template <ModelType M, bool kExtras>
void solve(const FitLines& lines, const std::array<double, detail::Model<M>::kParams>& theta,
           double total_inertia, const FitOptions& options, FitResult& result) {
  using L = detail::Layout<M, kExtras>;
  using Model = detail::Model<M>;
  std::vector<double> x(L::kSize, 0.0);
  for (int i = 0; i < L::kParams; ++i) x[i] = std::log(theta[static_cast<std::size_t>(i)]);

  // The held variables: all but the dampings for fit_all = false, and the extras not asked for.
  std::vector<bool> is_free(L::kSize, options.fit_all);
  for (const int i : Model::kDampings) is_free[static_cast<std::size_t>(i)] = true;
  if constexpr (kExtras) {
    is_free[L::kDelay] = options.delay;
    is_free[L::kFriction] = options.friction;
  }
  std::vector<int> held;
  std::vector<int> free_index;
  for (int i = 0; i < L::kSize; ++i)
    (is_free[static_cast<std::size_t>(i)] ? free_index : held).push_back(i);

  ceres::Problem problem;
  const Cost made = make_cost<M, kExtras>(lines);
  ceres::CostFunction* cost = made.function;
  problem.AddResidualBlock(cost, nullptr, x.data());
  if constexpr (kExtras) {
    problem.SetParameterLowerBound(x.data(), L::kDelay, 0.0);
    problem.SetParameterLowerBound(x.data(), L::kFriction, 0.0);
  }
  if (!held.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(L::kSize, held));

  std::vector<double> r;
  result.initial_cost = cost_at(*cost, x.data(), r);
  if (!std::isfinite(result.initial_cost)) {
    result.status = MatchStatus::not_converged;
    result.message = "the model cannot be evaluated at the start (repeated poles?)";
    return;
  }
  std::string how;
  if (options.method == FitMethod::ceres) {
    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;
    so.jacobi_scaling = false;  // log θ columns are alike; LM scales by diag(JᵀJ) anyway
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    result.converged = summary.termination_type == ceres::CONVERGENCE;
    how = "ceres Levenberg–Marquardt, " + std::to_string(result.iterations) +
          " iterations: " + summary.message;
  } else {
    // The box: each θ within a factor 10 of the start; T_d ≤ half a period of the band's top
    // line; d_m/J_tot ≤ 10 × the band's lowest ω.
    std::vector<double> lower;
    std::vector<double> upper;
    std::vector<double> z;
    for (const int i : free_index) {
      const double v = x[static_cast<std::size_t>(i)];
      z.push_back(v);
      if (i < L::kParams) {
        lower.push_back(v - std::log(kSearchFactor));
        upper.push_back(v + std::log(kSearchFactor));
      } else {
        lower.push_back(0.0);
        upper.push_back(i == L::kDelay ? std::numbers::pi / lines.omega.back()
                                       : 10.0 * total_inertia * lines.omega.front());
      }
    }
    std::vector<double> trial = x;
    const std::function<double(const double*)> objective = [&](const double* v) {
      for (std::size_t j = 0; j < free_index.size(); ++j) {
        trial[static_cast<std::size_t>(free_index[j])] = v[j];
      }
      return cost_at(*cost, trial.data(), r);
    };
    const detail::SearchResult s = detail::global_search(objective, z, lower, upper);
    for (std::size_t j = 0; j < free_index.size(); ++j) {
      x[static_cast<std::size_t>(free_index[j])] = z[j];
    }
    result.iterations = s.evaluations;
    result.converged = s.converged;
    how = s.message;
  }

  result.final_cost = cost_at(*cost, x.data(), r);
  std::array<double, L::kParams> p{};
  for (int i = 0; i < L::kParams; ++i) {
    const auto j = static_cast<std::size_t>(i);
    p[j] = is_free[j] ? std::exp(x[j]) : theta[j];  // held values exactly as given
  }
  Api<M>::store(p.data(), result);
  if constexpr (kExtras) {
    result.delay_s = x[L::kDelay];
    result.friction = x[L::kFriction];
  }
  const bool finite = std::isfinite(result.final_cost) &&
                      std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
  if (!finite) {
    result.status = MatchStatus::not_converged;
    result.converged = false;
    result.message = how + "; the solution is not finite";
    return;
  }

  // Errors on the lines, unweighted (docs/MATH.md §8's log error: real part ln-magnitude, imaginary
  // part phase).
  const std::size_t k = lines.size();
  r.resize(2 * k);
  made.line_residuals(x.data(), r.data());
  double sum_re = 0.0;
  double sum_im = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double re = r[i] / lines.sqrt_w[i];
    const double im = r[i + k] / lines.sqrt_w[i];
    sum_re += re * re;
    sum_im += im * im;
  }
  const auto kd = static_cast<double>(k);
  result.rms_log_error = std::sqrt((sum_re + sum_im) / kd);
  result.rms_db = 20.0 / std::numbers::ln10 * std::sqrt(sum_re / kd);
  result.rms_deg = 180.0 / std::numbers::pi * std::sqrt(sum_im / kd);

  if (!result.converged) {
    result.status = MatchStatus::not_converged;
    result.message = how;
    return;
  }
  result.status = MatchStatus::ok;
  result.message = how + "; rms log error " + num(result.rms_log_error);

  // Standard deviations: the covariance (J^T J)^{-1} of the weighted residuals at the
  // solution, scaled by the residual variance s² = 2·cost/(2K − p) = Σ r²/(n − p) over the
  // n = 2K real residuals and p free variables (docs/MATH.md §8), then σ_θ = θ σ_{log θ}.
  const double dof = 2.0 * kd - static_cast<double>(free_index.size());
  Eigen::MatrixXd c;
  if (dof <= 0.0 || !inverse_normal_matrix(*cost, x.data(), L::kSize, free_index, c)) {
    result.message += "; no standard deviations: the Jacobian is rank deficient at the solution";
    return;
  }
  const double variance = 2.0 * result.final_cost / dof;
  for (std::size_t f = 0; f < free_index.size(); ++f) {
    const int i = free_index[f];
    const auto e = static_cast<Eigen::Index>(f);
    const double sd = std::sqrt(variance * c(e, e));
    if (i < L::kParams) {
      result.std.emplace_back(Model::kNames[static_cast<std::size_t>(i)],
                              p[static_cast<std::size_t>(i)] * sd);
    } else {
      result.std.emplace_back(i == L::kDelay ? "delay_s" : "d_m", sd);
    }
  }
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
  result.model = M;
  const FitLines lines = select_lines(frf, options, n_free, result);
  std::array<double, Model::kParams> theta = Api<M>::values(start);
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
    solve<M, true>(lines, theta, start.total_inertia(), options, result);
  } else {
    solve<M, false>(lines, theta, start.total_inertia(), options, result);
  }
  return result;
}

template <class Params>
std::vector<Complex> zoh_frf_of(const Params& p, std::span<const double> omega, double period_s) {
  constexpr ModelType m =
      std::is_same_v<Params, TwoMassParams> ? ModelType::two_mass : ModelType::three_mass;
  using Model = detail::Model<m>;
  const auto theta = Api<m>::values(p);
  std::array<double, Model::kDegree + 1> n{};
  std::array<double, Model::kDegree + 1> d{};
  Model::polynomials(theta.data(), n.data(), d.data());
  std::vector<Complex> z_inv(omega.size());
  for (std::size_t i = 0; i < omega.size(); ++i) z_inv[i] = std::polar(1.0, -omega[i] * period_s);
  std::vector<Complex> out(omega.size());
  if (!detail::zoh_frf(n, d, 0.0, period_s, z_inv, out)) {
    for (Complex& v : out) {
      if (!(std::isfinite(v.real()) && std::isfinite(v.imag()))) {
        v = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      }
    }
  }
  return out;
}

}  // namespace

std::string_view to_string(FitMethod m) {
  for (const auto& [v, name] : kMethodNames) {
    if (v == m) return name;
  }
  return "unknown";
}

std::optional<FitMethod> fit_method_from_string(std::string_view name) {
  for (const auto& [v, n] : kMethodNames) {
    if (n == name) return v;
  }
  return std::nullopt;
}

void FitOptions::validate() const {
  frf::check_band_option(band_lo_hz, band_hi_hz);
  if (hold == frf::Hold::zoh && !(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    fail("--fs", "a zoh hold needs a positive sample rate, got " + num(sample_rate_hz));
  }
  if (max_iterations < 1) {
    fail("--max-iterations", "must be at least 1, got " + std::to_string(max_iterations));
  }
}

FitOptions options_for(const frf::Frf& frf, FitOptions base) {
  if (const auto hold = frf::find_meta(frf.metadata, "hold")) {
    const auto h = frf::hold_from_string(*hold);
    if (!h) fail("hold", "unknown hold '" + *hold + "' (zoh or foh)");
    base.hold = *h;
  }
  if (const auto rate = frf::find_meta(frf.metadata, "sample_rate_hz")) {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(rate->data(), rate->data() + rate->size(), v);
    if (ec != std::errc() || end != rate->data() + rate->size() || !(std::isfinite(v) && v > 0.0)) {
      fail("sample_rate_hz", "must be a positive number, got '" + *rate + "'");
    }
    base.sample_rate_hz = v;
  }
  return base;
}

std::vector<Complex> zoh_motor_frf(const TwoMassParams& p, std::span<const double> omega_rad_s,
                                   double period_s) {
  return zoh_frf_of(p, omega_rad_s, period_s);
}

std::vector<Complex> zoh_motor_frf(const ThreeMassParams& p, std::span<const double> omega_rad_s,
                                   double period_s) {
  return zoh_frf_of(p, omega_rad_s, period_s);
}

FitResult fit_two_mass(const frf::Frf& frf, const TwoMassParams& start, const FitOptions& options) {
  return fit<ModelType::two_mass>(frf, start, options);
}

FitResult fit_three_mass(const frf::Frf& frf, const ThreeMassParams& start,
                         const FitOptions& options) {
  return fit<ModelType::three_mass>(frf, start, options);
}

}  // namespace match
