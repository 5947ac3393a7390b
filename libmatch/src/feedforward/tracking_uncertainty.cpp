// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/tracking_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "frf/error.hpp"

namespace match::ffw {
namespace {

constexpr std::size_t kMinDraws = 20;
constexpr double kInf = std::numeric_limits<double>::infinity();
// record_factor_for's range of covariance scales and its bisection steps on log s.
constexpr double kMinScale = 1e-6, kMaxScale = 1e2;
constexpr int kBisections = 16;

/// Quantile q of sorted `x` (linear between order statistics, numpy's default); +∞ when it
/// touches an infinite one.
double quantile(const std::vector<double>& x, double q) {
  const double h = q * static_cast<double>(x.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double frac = h - static_cast<double>(lo);
  if (frac == 0.0 || lo + 1 >= x.size()) return x[lo];
  if (std::isinf(x[lo + 1])) return kInf;
  return x[lo] + frac * (x[lo + 1] - x[lo]);
}

/// The parameters of the model the covariance names: their indices in named_parameters'
/// order, and the log-parameter covariance's square root F (F Fᵀ = D⁻¹ Σ D⁻¹).
struct LogFactor {
  std::vector<std::size_t> index;
  Eigen::MatrixXd F;
};

LogFactor log_factor(const std::vector<std::pair<std::string, double>>& params,
                     const ParameterCovariance& cov) {
  std::vector<Eigen::Index> rows;
  LogFactor out;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto it = std::find(cov.names.begin(), cov.names.end(), params[i].first);
    if (it == cov.names.end() || !(params[i].second > 0.0)) continue;
    rows.push_back(it - cov.names.begin());
    out.index.push_back(i);
  }
  if (rows.empty()) {
    throw frf::InputError("", 0, "covariance", "names none of the model's parameters");
  }
  const auto q = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd s(q, q);
  for (Eigen::Index a = 0; a < q; ++a) {
    for (Eigen::Index b = 0; b < q; ++b) {
      s(a, b) = cov.matrix(rows[a], rows[b]) /
                (params[out.index[a]].second * params[out.index[b]].second);
    }
  }
  // The eigen-decomposition, not Cholesky: a covariance singular to rounding still factors.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  out.F = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return out;
}

/// The max angle errors of runs, into their quantiles.
class Quantiles {
 public:
  void add(const ValidationResult& r) {
    const bool ok = r.status == ValidationStatus::ok;
    errors_.push_back(ok ? r.max_error.angle_rad : kInf);
    if (!ok) ++unstable_;
  }
  TrackingSpread spread() {
    std::sort(errors_.begin(), errors_.end());
    return {.draws = errors_.size(),
            .unstable = unstable_,
            .p5 = quantile(errors_, 0.05),
            .p50 = quantile(errors_, 0.50),
            .p95 = quantile(errors_, 0.95)};
  }

 private:
  std::vector<double> errors_;
  std::size_t unstable_ = 0;
};

}  // namespace

void DrawOptions::validate() const {
  if (draws < kMinDraws) {
    throw frf::InputError("", 0, "draws",
                          "needs at least " + std::to_string(kMinDraws) +
                              " (p5 and p95 need a draw beyond each), got " +
                              std::to_string(draws));
  }
  if (!(std::isfinite(covariance_scale) && covariance_scale > 0.0)) {
    throw frf::InputError(
        "", 0, "covariance_scale",
        "must be positive and finite, got " + frf::format_double(covariance_scale));
  }
}

std::vector<InverseModel> draw_models(const InverseModel& nominal,
                                      const ParameterCovariance& covariance,
                                      const DrawOptions& options) {
  options.validate();
  const auto params = named_parameters(nominal);
  const LogFactor f = log_factor(params, covariance);
  std::vector<double> theta(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) theta[i] = params[i].second;
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal;
  const double root = std::sqrt(options.covariance_scale);
  Eigen::VectorXd z(f.F.cols());
  std::vector<InverseModel> out;
  out.reserve(options.draws);
  std::vector<double> v(theta.size());
  for (std::size_t n = 0; n < options.draws; ++n) {
    for (Eigen::Index a = 0; a < z.size(); ++a) z(a) = normal(rng);
    const Eigen::VectorXd delta = root * (f.F * z);
    v = theta;
    for (std::size_t a = 0; a < f.index.size(); ++a) {
      v[f.index[a]] *= std::exp(delta(static_cast<Eigen::Index>(a)));
    }
    out.push_back(inverse_model(model_type(nominal), v));
  }
  return out;
}

TrackingSpread tracking_spread(const frf::StateSpace& plant, const InverseModel& nominal,
                               const ParameterCovariance& covariance,
                               const ValidationOptions& options, const DrawOptions& draw) {
  Quantiles q;
  for (const InverseModel& m : draw_models(nominal, covariance, draw)) {
    q.add(validate_tracking(plant, m, options));
  }
  return q.spread();
}

std::vector<TrackingSpread> predicted_tracking(const InverseModel& reference,
                                               const ParameterCovariance& covariance,
                                               const std::vector<InverseModel>& inverses,
                                               const ValidationOptions& options,
                                               const DrawOptions& draw) {
  std::vector<TrackingRun> runs;
  runs.reserve(inverses.size());
  for (const InverseModel& inverse : inverses) runs.emplace_back(inverse, options);
  std::vector<Quantiles> q(inverses.size());
  for (const InverseModel& plant : draw_models(reference, covariance, draw)) {
    if (runs.empty()) break;
    const SampledPlant sampled = runs.front().sample(frf::decoupled_state_space(chain(plant)));
    for (std::size_t i = 0; i < runs.size(); ++i) q[i].add(runs[i].run_for_max_angle(sampled));
  }
  std::vector<TrackingSpread> out;
  out.reserve(q.size());
  for (Quantiles& quantiles : q) out.push_back(quantiles.spread());
  return out;
}

std::optional<double> record_factor_for(double target_rad, const InverseModel& reference,
                                        const ParameterCovariance& covariance,
                                        const InverseModel& inverse,
                                        const ValidationOptions& options, DrawOptions draw) {
  if (!(std::isfinite(target_rad) && target_rad > 0.0)) {
    throw frf::InputError("", 0, "target_error",
                          "must be positive and finite, got " + frf::format_double(target_rad));
  }
  const auto p95_at = [&](double log_scale) {
    draw.covariance_scale = std::exp(log_scale);
    return predicted_tracking(reference, covariance, {inverse}, options, draw).front().p95;
  };
  double lo = std::log(kMinScale), hi = std::log(kMaxScale);  // p95 ≤ target at lo, > at hi
  if (p95_at(lo) > target_rad) return std::nullopt;
  if (p95_at(hi) <= target_rad) return 1.0 / kMaxScale;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (p95_at(mid) <= target_rad ? lo : hi) = mid;
  }
  return std::exp(-0.5 * (lo + hi));
}

}  // namespace match::ffw
