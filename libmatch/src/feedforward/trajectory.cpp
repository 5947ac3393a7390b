// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <string>

#include "common/text.hpp"
#include "frf/error.hpp"

namespace match::ffw {
namespace {

constexpr int kMaxExtraSmoothing = 8;
constexpr int kGridPoints = 20001;
constexpr std::array<double, 18> kInverseFactorial = [] {
  std::array<double, 18> f{};
  double v = 1.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (i > 0) v /= static_cast<double>(i);
    f[i] = v;
  }
  return f;
}();

using frf::fail;

}  // namespace

void TrajectoryOptions::validate() const {
  if (!std::isfinite(q0)) fail("q0", "must be finite");
  if (!std::isfinite(q1)) fail("q1", "must be finite");
  if (q1 == q0) fail("q1", "must differ from q0 (no move)");
  for (std::size_t i = 0; i < limits.size(); ++i) {
    if (!(std::isfinite(limits[i]) && limits[i] > 0.0)) {
      fail("limits[" + std::to_string(i) + "]",
           "must be positive and finite, got " + frf::format_double(limits[i]));
    }
  }
  if (extra_smoothing < 0 || extra_smoothing > kMaxExtraSmoothing) {
    fail("extra_smoothing", "must be between 0 and " + std::to_string(kMaxExtraSmoothing) +
                                ", got " + std::to_string(extra_smoothing));
  }
  if (!(std::isfinite(settle_s) && settle_s >= 0.0)) {
    fail("settle_s", "must not be negative, got " + frf::format_double(settle_s));
  }
}

Trajectory::Trajectory(const TrajectoryOptions& options) : options_(options) {
  options_.validate();
  const auto& l = options_.limits;
  // docs/MATH.md §10: T₁ = |Δq|/v, T₂ = v/a, T₃ = a/j, T₄ = j/s.
  std::array<double, 4> T{std::abs(options_.q1 - options_.q0) / l[0], l[0] / l[1], l[1] / l[2],
                          l[2] / l[3]};
  // Each limit is met exactly when T_k ≥ T_{k+1} + … + T₄; lengthen from the last one up.
  for (int k = 2; k >= 0; --k) {
    const double later = std::accumulate(T.begin() + k + 1, T.end(), 0.0);
    T[static_cast<std::size_t>(k)] = std::max(T[static_cast<std::size_t>(k)], later);
  }
  windows_.assign(T.begin(), T.end());
  windows_.insert(windows_.end(), static_cast<std::size_t>(options_.extra_smoothing), T[3]);
  duration_ = std::accumulate(windows_.begin(), windows_.end(), 0.0);

  // Raw moments E[X_jⁱ] of X_j = U_j + … + U_n, U_i uniform on [0, T_i] (level n + 1 is
  // X = 0), and the support lengths L_j = T_j + … + T_n.
  const std::size_t n = windows_.size();
  moments_.assign(n + 1, std::vector<double>(n + 2, 0.0));
  support_.assign(n + 1, 0.0);
  moments_[n][0] = 1.0;
  for (std::size_t j = n; j-- > 0;) {
    const double Tj = windows_[j];
    support_[j] = support_[j + 1] + Tj;
    for (std::size_t k = 0; k <= n + 1; ++k) {
      double binom = 1.0;
      double m = 0.0;
      for (std::size_t i = 0; i <= k; ++i) {
        // E[(U + Y)^k] = Σ C(k, i) E[Uⁱ] E[Y^(k−i)], E[Uⁱ] = Tⁱ/(i + 1).
        m += binom * std::pow(Tj, static_cast<double>(i)) / static_cast<double>(i + 1) *
             moments_[j + 1][k - i];
        binom = binom * static_cast<double>(k - i) / static_cast<double>(i + 1);
      }
      moments_[j][k] = m;
    }
  }
}

void Trajectory::level(std::size_t j, int lo, int count, double y, double* out) const {
  // out[i] = D^(lo + i) f_j(y): derivatives for orders ≥ 0, the (−order)th antiderivative for
  // orders < 0, of f_j = B_j * … * B_n (B_i the unit-area box of length T_i; f_{n+1} = δ).
  std::fill(out, out + count, 0.0);
  if (y <= 0.0) return;  // every derivative and antiderivative vanishes left of the support
  if (y >= support_[j]) {
    // Beyond the support f_j and its derivatives vanish, and the m-th antiderivative is
    // E[(y − X_j)^(m−1)]/(m−1)! from the moments: exact, no differences taken.
    const std::vector<double>& mu = moments_[j];
    for (int i = 0; i < count; ++i) {
      const int m = -(lo + i);
      if (m < 1) continue;
      // Σ_q (−1)^q y^(m−1−q) μ_q / (q! (m−1−q)!), by Horner in y.
      double sum = 0.0;
      for (int q = 0; q < m; ++q) {
        const double c = (q % 2 == 0 ? 1.0 : -1.0) * mu[static_cast<std::size_t>(q)] *
                         kInverseFactorial[static_cast<std::size_t>(q)] *
                         kInverseFactorial[static_cast<std::size_t>(m - 1 - q)];
        sum = sum * y + c;
      }
      out[i] = sum;
    }
    return;
  }
  // Inside the support (j ≤ n): D^r f_j(y) = (D^(r−1) f_{j+1}(y) − D^(r−1) f_{j+1}(y − T_j))/T_j.
  std::array<double, kMaxOrders> a{};
  std::array<double, kMaxOrders> b{};
  level(j + 1, lo - 1, count, y, a.data());
  level(j + 1, lo - 1, count, y - windows_[j], b.data());
  for (int i = 0; i < count; ++i)
    out[i] = (a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]) / windows_[j];
}

void Trajectory::evaluate(double t, std::span<double> out) const {
  std::fill(out.begin(), out.end(), 0.0);
  if (out.empty()) return;
  const auto n = static_cast<int>(windows_.size());
  // q = q₀ + Δq F₁ (F₁ the distribution function of f₁), q⁽ᵏ⁾ = Δq D^(k−1) f₁ (docs/MATH.md §10).
  if (t >= duration_) {
    out[0] = options_.q1;  // at rest, exactly
    return;
  }
  const int count = std::min(static_cast<int>(out.size()), n + 1);
  std::array<double, kMaxOrders> d{};
  level(0, -1, count, t, d.data());
  const double dq = options_.q1 - options_.q0;
  for (int k = 0; k < count; ++k)
    out[static_cast<std::size_t>(k)] = dq * d[static_cast<std::size_t>(k)];
  out[0] += options_.q0;
}

double Trajectory::derivative(double t, int k) const {
  std::array<double, kMaxOrders> d{};
  const auto count = static_cast<std::size_t>(std::clamp(k, 0, kMaxOrders - 1)) + 1;
  evaluate(t, std::span(d).first(count));
  return d[count - 1];
}

TrajectoryMaxima Trajectory::realised_maxima() const {
  // One pass over the grid for all four orders, then a golden-section refinement of each
  // within a grid step either side of its largest sample.
  std::array<double, 4> best{};
  std::array<double, 4> t_best{};
  std::array<double, 5> d{};
  for (int i = 0; i < kGridPoints; ++i) {
    const double t = duration_ * i / (kGridPoints - 1);
    evaluate(t, d);
    for (std::size_t k = 0; k < 4; ++k) {
      if (std::abs(d[k + 1]) > best[k]) {
        best[k] = std::abs(d[k + 1]);
        t_best[k] = t;
      }
    }
  }
  const double h = duration_ / (kGridPoints - 1);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (std::size_t k = 0; k < 4; ++k) {
    auto value = [&](double t) { return std::abs(derivative(t, static_cast<int>(k) + 1)); };
    double a = std::max(0.0, t_best[k] - h);
    double b = std::min(duration_, t_best[k] + h);
    for (int it = 0; it < 60; ++it) {
      const double c = b - g * (b - a);
      const double e = a + g * (b - a);
      if (value(c) > value(e)) {
        b = e;
      } else {
        a = c;
      }
    }
    best[k] = std::max(best[k], value(0.5 * (a + b)));
  }
  return {best[0], best[1], best[2], best[3]};
}

}  // namespace match::ffw
