// SPDX-License-Identifier: GPL-3.0-or-later
// The continuous fit's analytic per-line Jacobian (the covariance's, docs/MATH.md §8.4) equals
// central differences of its residuals, with and without the extras, two- and three-mass.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "match/fit_model.hpp"  // private to libmatch (libmatch/src)
#include "match/params.hpp"

namespace {

using match::ModelType;
using match::detail::ContinuousCost;

/// 300 log-spaced lines 0.1–30 Hz of `g` (a model's FRF), perturbed by a smooth 2 % ripple so
/// that the residuals are not zero, with weights 1…4.
template <class G>
match::detail::FitLines lines_of(G g) {
  match::detail::FitLines lines;
  constexpr int kLines = 300;
  for (int i = 0; i < kLines; ++i) {
    const double f = 0.1 * std::pow(300.0, i / (kLines - 1.0));
    const double w = 2.0 * std::numbers::pi * f;
    const std::complex<double> v =
        g(w) * std::polar(1.0 + 0.02 * std::sin(0.1 * i), 0.01 * i / kLines);
    lines.omega.push_back(w);
    lines.mag2.push_back(std::norm(v));
    lines.log_mag.push_back(0.5 * std::log(std::norm(v)));
    lines.unwind_re.push_back(v.real() / std::abs(v));
    lines.unwind_im.push_back(-v.imag() / std::abs(v));
    lines.sqrt_w.push_back(1.0 + 0.01 * i);
  }
  return lines;
}

template <ModelType M, bool kExtras>
void expect_analytic_equals_central(const match::detail::FitLines& lines, std::vector<double> x) {
  const ContinuousCost<M, kExtras> cost(&lines);
  Eigen::MatrixXd jac;
  ASSERT_TRUE(cost.line_jacobian(x.data(), jac));
  const auto rows = static_cast<Eigen::Index>(2 * lines.size());
  ASSERT_EQ(jac.rows(), rows);
  ASSERT_EQ(jac.cols(), static_cast<Eigen::Index>(x.size()));
  Eigen::VectorXd plus(rows), minus(rows);
  for (std::size_t c = 0; c < x.size(); ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[c]));
    const double centre = x[c];
    x[c] = centre + h;
    ASSERT_TRUE(cost.line_residuals(x.data(), plus.data()));
    x[c] = centre - h;
    ASSERT_TRUE(cost.line_residuals(x.data(), minus.data()));
    x[c] = centre;
    const Eigen::VectorXd central = (plus - minus) / (2.0 * h);
    // Central differences err by O(h²) and by rounding, ~1e-16/h.
    const double rel = (jac.col(static_cast<Eigen::Index>(c)) - central).norm() / central.norm();
    EXPECT_LT(rel, 2e-9) << "variable " << c;  // measured at most 8.4e-10
  }
}

const match::ThreeMassParams kThree{
    .J_m = 6e-3, .J_g = 0.03, .J_l = 0.06, .k_g = 5.0, .k_l = 5.0, .d_g = 0.03, .d_l = 0.03};
const match::TwoMassParams kTwo{.J_m = 6e-3, .J_g = 0.03, .k_g = 5.0, .d_g = 0.03};

std::vector<double> log_x(std::vector<double> theta, bool extras) {
  for (double& v : theta) v = std::log(v * 1.01);       // near the data, not at them
  if (extras) theta.insert(theta.end(), {2e-3, 0.01});  // T_d [s], d_m
  return theta;
}

TEST(FitLineJacobian, ThreeMassEqualsCentralDifferences) {
  const auto lines = lines_of([](double w) { return kThree.motor_frf({0.0, w}); });
  const std::vector<double> theta{kThree.J_m, kThree.J_g, kThree.J_l, kThree.k_g,
                                  kThree.k_l, kThree.d_g, kThree.d_l};
  expect_analytic_equals_central<ModelType::three_mass, false>(lines, log_x(theta, false));
  expect_analytic_equals_central<ModelType::three_mass, true>(lines, log_x(theta, true));
}

TEST(FitLineJacobian, TwoMassEqualsCentralDifferences) {
  const auto lines = lines_of([](double w) { return kTwo.motor_frf({0.0, w}); });
  const std::vector<double> theta{kTwo.J_m, kTwo.J_g, kTwo.k_g, kTwo.d_g};
  expect_analytic_equals_central<ModelType::two_mass, false>(lines, log_x(theta, false));
  expect_analytic_equals_central<ModelType::two_mass, true>(lines, log_x(theta, true));
}

}  // namespace
