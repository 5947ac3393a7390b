// SPDX-License-Identifier: GPL-3.0-or-later
// The features' product model (docs/MATH.md §7): its residuals against log G_θ written out
// with std::complex, its Jacobian against central differences of those residuals, and its
// Levenberg–Marquardt fit back to the θ that made the lines.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <numbers>
#include <vector>

#include "features/product_model.hpp"

namespace {

using frf::detail::Complex;
using frf::detail::Line;
using frf::detail::Model;

/// A non-collocated model with every kind of parameter: two paired sections, an unpaired
/// pole and a real zero (log J_tot −2, sections at 1.3, 2.2, 4.1, 7.5 and 9 Hz).
Model mixed_model() {
  constexpr double w = 2.0 * std::numbers::pi;
  return frf::detail::make_model(-2.0, {{1.3 * w, 0.02}, {4.1 * w, 0.04}},
                                 {{2.2 * w, 0.03}, {7.5 * w, 0.05}, {9.0 * w, 0.2}},
                                 {1.0 / (12.0 * w)});
}

/// G_θ(jω) of the model, straight from its definition (product_model.hpp).
Complex model_frf(const Model& m, double omega) {
  const Complex s(0.0, omega);
  auto q = [&](double wn, double zeta) { return s * s / (wn * wn) + 2.0 * zeta * s / wn + 1.0; };
  Complex g = std::exp(-m.theta(0));
  for (int i = 0; i < m.n_z; ++i) g *= q(m.omega_z(i), m.zeta_z(i));
  for (int i = 0; i < m.n_p; ++i) g /= q(m.omega_p(i), m.zeta_p(i));
  for (int r = 0; r < m.n_r; ++r) g *= m.tau(r) * s + 1.0;
  return g;
}

/// 200 lines over 0.5–15 Hz of `truth` times a ripple, with weights 0.5–2.
std::vector<Line> lines_of(const Model& truth) {
  std::vector<Line> lines;
  for (int i = 0; i < 200; ++i) {
    const double omega = 2.0 * std::numbers::pi * (0.5 + 14.5 * i / 199.0);
    const Complex ripple = std::polar(1.0 + 0.05 * std::sin(0.3 * i), 0.02 * std::cos(0.7 * i));
    lines.push_back({omega, model_frf(truth, omega) * ripple, 0.5 + 1.5 * (i % 7) / 6.0});
  }
  return lines;
}

TEST(ProductModel, ResidualsAreTheWeightedComplexLogError) {
  const Model m = mixed_model();
  const std::vector<Line> lines = lines_of(m);
  Eigen::VectorXd r;
  frf::detail::residuals(m, lines, r, nullptr);
  const auto k = static_cast<Eigen::Index>(lines.size());
  for (Eigen::Index i = 0; i < k; ++i) {
    const Line& l = lines[static_cast<std::size_t>(i)];
    const Complex e = std::log(model_frf(m, l.omega) / l.g) * std::sqrt(l.weight);
    EXPECT_NEAR(r(i), e.real(), 1e-13) << "line " << i;
    EXPECT_NEAR(r(i + k), e.imag(), 1e-13) << "line " << i;
  }
}

TEST(ProductModel, JacobianMatchesCentralDifferences) {
  const Model m = mixed_model();
  const std::vector<Line> lines = lines_of(m);
  Eigen::VectorXd r;
  frf::detail::Jacobian jac;
  frf::detail::residuals(m, lines, r, &jac);
  ASSERT_EQ(jac.cols(), m.theta.size());
  constexpr double h = 1e-6;
  for (Eigen::Index j = 0; j < m.theta.size(); ++j) {
    Model plus = m;
    Model minus = m;
    plus.theta(j) += h;
    minus.theta(j) -= h;
    Eigen::VectorXd rp;
    Eigen::VectorXd rm;
    frf::detail::residuals(plus, lines, rp, nullptr);
    frf::detail::residuals(minus, lines, rm, nullptr);
    const Eigen::VectorXd numeric = (rp - rm) / (2.0 * h);
    // Central differences at h = 1e-6 agree to 8e-10 of the column's largest entry (measured).
    EXPECT_LT((jac.col(j) - numeric).lpNorm<Eigen::Infinity>(),
              2e-9 * std::max(1.0, numeric.lpNorm<Eigen::Infinity>()))
        << "column " << j;
  }
}

TEST(ProductModel, LevenbergMarquardtRecoversTheModelOfExactLines) {
  const Model truth = frf::detail::make_model(-2.0, {{2.0 * std::numbers::pi * 1.3, 0.02}},
                                              {{2.0 * std::numbers::pi * 2.2, 0.03}}, {});
  std::vector<Line> lines;
  for (int i = 0; i < 300; ++i) {
    const double omega = 2.0 * std::numbers::pi * (0.5 + 9.5 * i / 299.0);
    lines.push_back({omega, model_frf(truth, omega), 1.0});
  }
  Model m = frf::detail::make_model(-1.8, {{2.0 * std::numbers::pi * 1.25, 0.05}},
                                    {{2.0 * std::numbers::pi * 2.3, 0.05}}, {});
  const auto [cost, iterations] = frf::detail::levenberg_marquardt(m, lines);
  EXPECT_LT(cost, 1e-20);
  EXPECT_LT(iterations, 50);
  for (Eigen::Index j = 0; j < m.theta.size(); ++j) {
    EXPECT_NEAR(m.theta(j), truth.theta(j), 1e-9) << "theta " << j;
  }
}

TEST(ProductModel, LevenbergMarquardtStopsWhenToldToGiveUp) {
  const Model truth = frf::detail::make_model(-2.0, {{2.0 * std::numbers::pi * 1.3, 0.02}},
                                              {{2.0 * std::numbers::pi * 2.2, 0.03}}, {});
  const std::vector<Line> lines = lines_of(truth);
  Model free = frf::detail::make_model(-1.0, {{2.0 * std::numbers::pi * 1.0, 0.1}},
                                       {{2.0 * std::numbers::pi * 3.0, 0.1}}, {});
  Model stopped = free;
  const int free_iterations = frf::detail::levenberg_marquardt(free, lines).second;
  ASSERT_GT(free_iterations, 4);
  int calls = 0;
  const auto [cost, iterations] =
      frf::detail::levenberg_marquardt(stopped, lines, [&](const Model&) { return ++calls == 3; });
  EXPECT_EQ(calls, 3);       // once per accepted step, and not after it gave up
  EXPECT_EQ(iterations, 3);  // an iteration ends in an accepted step or the end of the fit
  EXPECT_GT(cost, 0.0);
  EXPECT_NE(stopped.theta, free.theta);
}

}  // namespace
