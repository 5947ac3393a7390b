// SPDX-License-Identifier: GPL-3.0-or-later
// The solve of the full-FRF fit (docs/MATH.md §8) on prepared lines, per model and extras: Ceres'
// Levenberg–Marquardt or the NLopt search, then the error figures and the standard deviations.
// fit.cpp calls it; each model's two instantiations (half a minute each at -O3) are compiled once,
// in fit_solve_two_mass.cpp and fit_solve_three_mass.cpp, side by side. Private to libmatch.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "common/text.hpp"
#include "covariance.hpp"
#include "fit_model.hpp"
#include "frf/error.hpp"
#include "match/fit.hpp"

namespace match::detail {

inline constexpr double kSearchFactor = 10.0;  // NLopt box: each θ within a factor 10 of the start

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
    r.model = TwoMassParams{v[0], v[1], v[2], v[3]};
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
    r.model = ThreeMassParams{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
};

/// The start θ of a model, in docs/FORMATS.md §4's order.
template <ModelType M>
using Theta = std::array<double, Model<M>::kParams>;

/// ½ Σ r² at x over the cost's residuals (r is scratch), or +∞ when the model cannot be
/// evaluated.
double cost_at(const ceres::CostFunction& cost, const double* x, std::vector<double>& r);

/// The cost function Ceres and NLopt minimise, and the 2K weighted line residuals at x (real
/// parts, then imaginary parts) for the error figures.
struct Cost {
  ceres::CostFunction* function;  // owned by the ceres::Problem it is added to
  std::function<bool(const double*, double*)> line_residuals;
  LineJacobian line_jacobian;  // analytic
};

template <ModelType M, bool kExtras>
Cost make_cost(const FitLines& lines) {
  if (lines.form.period_s > 0.0) {
    auto* cost = new SampledCost<M, kExtras>(&lines);
    return {cost, [cost](const double* x, double* r) { return cost->line_residuals(x, r); },
            [cost](const double* x, Eigen::MatrixXd& jac) { return cost->line_jacobian(x, jac); }};
  }
  auto* cost = new ContinuousCost<M, kExtras>(&lines);
  return {cost, [cost](const double* x, double* r) { return cost->line_residuals(x, r); },
          [cost](const double* x, Eigen::MatrixXd& jac) { return cost->line_jacobian(x, jac); }};
}

/// Which variables a solve fits: every θ with fit_all, else only the dampings; and the extras
/// asked for. free_index lists them, held the others.
struct FreeVariables {
  std::vector<bool> is_free;
  std::vector<int> free_index;
  std::vector<int> held;
};

template <ModelType M, bool kExtras>
FreeVariables free_variables(const FitOptions& options) {
  using L = Layout<M, kExtras>;
  FreeVariables v;
  v.is_free.assign(L::kSize, options.fit_all);
  for (const int i : Model<M>::kDampings) v.is_free[static_cast<std::size_t>(i)] = true;
  if constexpr (kExtras) {
    v.is_free[L::kDelay] = options.delay;
    v.is_free[L::kFriction] = options.friction;
  }
  for (int i = 0; i < L::kSize; ++i) {
    (v.is_free[static_cast<std::size_t>(i)] ? v.free_index : v.held).push_back(i);
  }
  return v;
}

inline constexpr double kFunctionTolerance = 1e-12;   // Ceres: relative cost change
inline constexpr double kGradientTolerance = 1e-14;   // Ceres: max-norm of the scaled gradient
inline constexpr double kParameterTolerance = 1e-12;  // Ceres: relative step in log θ
inline constexpr double kCornerFactor = 10.0;         // NLopt box: d_m/J_tot ≤ 10 × lowest ω

/// Levenberg–Marquardt on `problem` (docs/MATH.md §8); returns what it did, in one line.
inline std::string solve_ceres(ceres::Problem& problem, const FitOptions& options,
                               FitResult& result) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = kFunctionTolerance;
  so.gradient_tolerance = kGradientTolerance;
  so.parameter_tolerance = kParameterTolerance;
  so.num_threads = 1;
  so.jacobi_scaling = false;  // log θ columns are alike; LM scales by diag(JᵀJ) anyway
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  return "ceres Levenberg–Marquardt, " + std::to_string(result.iterations) +
         " iterations: " + summary.message;
}

/// The NLopt search over the free variables of x, in place; returns what it did, in one line.
/// The box: each θ within a factor 10 of the start; T_d ≤ half a period of the band's top line;
/// d_m/J_tot ≤ 10 × the band's lowest ω.
template <ModelType M, bool kExtras>
std::string solve_nlopt(const ceres::CostFunction& cost, const FitLines& lines,
                        double total_inertia, const std::vector<int>& free_index,
                        std::vector<double>& x, FitResult& result) {
  using L = Layout<M, kExtras>;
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
                                     : kCornerFactor * total_inertia * lines.omega.front());
    }
  }
  std::vector<double> trial = x;
  std::vector<double> r;
  const std::function<double(const double*)> objective = [&](const double* v) {
    for (std::size_t j = 0; j < free_index.size(); ++j) {
      trial[static_cast<std::size_t>(free_index[j])] = v[j];
    }
    return cost_at(cost, trial.data(), r);
  };
  const SearchResult s = global_search(objective, z, lower, upper);
  for (std::size_t j = 0; j < free_index.size(); ++j) {
    x[static_cast<std::size_t>(free_index[j])] = z[j];
  }
  result.iterations = s.evaluations;
  result.converged = s.converged;
  return s.message;
}

/// The unweighted rms errors on the lines at x (docs/MATH.md §8's log error: real part
/// ln-magnitude, imaginary part phase).
inline void error_figures(const FitLines& lines, const Cost& cost, const double* x,
                          FitResult& result) {
  const std::size_t k = lines.size();
  std::vector<double> r(2 * k);
  cost.line_residuals(x, r.data());
  double sum_re = 0.0;
  double sum_im = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double re = r[i] / lines.sqrt_w[i];
    const double im = r[i + k] / lines.sqrt_w[i];
    sum_re += re * re;
    sum_im += im * im;
  }
  const frf::RmsFigures e = frf::rms_figures(sum_re, sum_im, k);
  result.rms_log_error = e.log;
  result.rms_db = e.db;
  result.rms_deg = e.deg;
}

/// The covariance of the fitted parameters (docs/MATH.md §8.4: fit_covariance in log θ, then
/// Cov_θ = diag(θ) Cov_{log θ} diag(θ) with θ = p; T_d and d_m as they are) and their standard
/// deviations, in FORMATS.md §4's names and order.
template <ModelType M, bool kExtras>
void covariance(const Cost& cost, const std::vector<double>& x,
                const std::array<double, Model<M>::kParams>& theta,
                const std::vector<int>& free_index, std::size_t lines, FitResult& result) {
  using L = Layout<M, kExtras>;
  Eigen::MatrixXd c;
  if (!fit_covariance(cost.line_residuals, cost.line_jacobian, x, free_index, lines, c)) {
    result.message += "; no standard deviations: the Jacobian is rank deficient at the solution";
    return;
  }
  const std::size_t p = free_index.size();
  std::vector<double> factor(p);
  for (std::size_t f = 0; f < p; ++f) {
    const int i = free_index[f];
    factor[f] = i < L::kParams ? theta[static_cast<std::size_t>(i)] : 1.0;
    result.std.emplace_back(i < L::kParams   ? Model<M>::kNames[static_cast<std::size_t>(i)]
                            : i == L::kDelay ? "delay_s"
                                             : "d_m",
                            0.0);
  }
  result.covariance.resize(p * p);
  for (std::size_t a = 0; a < p; ++a) {
    for (std::size_t b = 0; b < p; ++b) {
      result.covariance[a * p + b] =
          factor[a] * factor[b] * c(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    }
    result.std[a].second = std::sqrt(result.covariance[a * p + a]);
  }
}

/// The solve on prepared lines from the start θ (dampings already positive).
template <ModelType M, bool kExtras>
void solve(const FitLines& lines, const Theta<M>& theta, double total_inertia,
           const FitOptions& options, FitResult& result) {
  using L = Layout<M, kExtras>;
  std::vector<double> x(L::kSize, 0.0);
  for (int i = 0; i < L::kParams; ++i) x[i] = std::log(theta[static_cast<std::size_t>(i)]);
  const FreeVariables v = free_variables<M, kExtras>(options);

  ceres::Problem problem;
  const Cost made = make_cost<M, kExtras>(lines);
  ceres::CostFunction* cost = made.function;
  problem.AddResidualBlock(cost, nullptr, x.data());
  if constexpr (kExtras) {
    problem.SetParameterLowerBound(x.data(), L::kDelay, 0.0);
    problem.SetParameterLowerBound(x.data(), L::kFriction, 0.0);
  }
  if (!v.held.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(L::kSize, v.held));

  std::vector<double> r;
  result.initial_cost = cost_at(*cost, x.data(), r);
  if (!std::isfinite(result.initial_cost)) {
    result.status = MatchStatus::not_converged;
    result.message = "the model cannot be evaluated at the start (repeated poles?)";
    return;
  }
  const std::string how =
      options.method == FitMethod::ceres
          ? solve_ceres(problem, options, result)
          : solve_nlopt<M, kExtras>(*cost, lines, total_inertia, v.free_index, x, result);

  result.final_cost = cost_at(*cost, x.data(), r);
  std::array<double, L::kParams> p{};
  for (int i = 0; i < L::kParams; ++i) {
    const auto j = static_cast<std::size_t>(i);
    p[j] = v.is_free[j] ? std::exp(x[j]) : theta[j];  // held values exactly as given
  }
  Api<M>::store(p.data(), result);
  if constexpr (kExtras) {
    result.delay_s = x[L::kDelay];
    result.friction = x[L::kFriction];
  }
  const bool finite = std::isfinite(result.final_cost) &&
                      std::all_of(x.begin(), x.end(), [](double e) { return std::isfinite(e); });
  if (!finite) {
    result.status = MatchStatus::not_converged;
    result.converged = false;
    result.message = how + "; the solution is not finite";
    return;
  }
  error_figures(lines, made, x.data(), result);
  if (!result.converged) {
    result.status = MatchStatus::not_converged;
    result.message = how;
    return;
  }
  result.status = MatchStatus::ok;
  result.message = how + "; rms log error " + frf::format_double(result.rms_log_error);
  covariance<M, kExtras>(made, x, p, v.free_index, lines.size(), result);
}

extern template void solve<ModelType::two_mass, false>(const FitLines&,
                                                       const Theta<ModelType::two_mass>&, double,
                                                       const FitOptions&, FitResult&);
extern template void solve<ModelType::two_mass, true>(const FitLines&,
                                                      const Theta<ModelType::two_mass>&, double,
                                                      const FitOptions&, FitResult&);
extern template void solve<ModelType::three_mass, false>(const FitLines&,
                                                         const Theta<ModelType::three_mass>&,
                                                         double, const FitOptions&, FitResult&);
extern template void solve<ModelType::three_mass, true>(const FitLines&,
                                                        const Theta<ModelType::three_mass>&, double,
                                                        const FitOptions&, FitResult&);

}  // namespace match::detail
