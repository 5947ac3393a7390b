// SPDX-License-Identifier: GPL-3.0-or-later
// The fits' analytic per-line Jacobians (the covariance's, docs/MATH.md §8.4, and for the sampled
// model Ceres' too) equal central differences of their residuals, with and without the extras,
// two- and three-mass, continuous and sampled (zoh and foh, each sensor order).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "frf/hold.hpp"
#include "match/fit_model.hpp"  // private to libmatch (libmatch/src)
#include "match/params.hpp"

namespace {

using match::ModelType;
using match::detail::ContinuousCost;
using match::detail::SampledCost;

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
    lines.phase.push_back(std::arg(v));
    lines.sqrt_w.push_back(1.0 + 0.01 * i);
  }
  return lines;
}

/// The central difference of the 2K line_residuals by variable c at x with step h.
template <class Cost>
Eigen::VectorXd central_difference(const Cost& cost, Eigen::Index rows, std::vector<double> x,
                                   std::size_t c, double h) {
  Eigen::VectorXd plus(rows), minus(rows);
  const double centre = x[c];
  x[c] = centre + h;
  EXPECT_TRUE(cost.line_residuals(x.data(), plus.data()));
  x[c] = centre - h;
  EXPECT_TRUE(cost.line_residuals(x.data(), minus.data()));
  return (plus - minus) / (2.0 * h);
}

/// The analytic Jacobian against central differences with step `step` (relative), or, with
/// `richardson`, their Richardson extrapolation from steps h and h/2 (O(h⁴)): the sampled model's
/// values lose digits to the cancellation of its terms at s = 0 at low ωT, which a small step
/// would amplify.
template <class Cost>
void expect_analytic_equals_central(const match::detail::FitLines& lines, std::vector<double> x,
                                    double tolerance, double step = 1e-6, bool richardson = false) {
  const Cost cost(&lines);
  Eigen::MatrixXd jac;
  ASSERT_TRUE(cost.line_jacobian(x.data(), jac));
  const auto rows = static_cast<Eigen::Index>(2 * lines.size());
  ASSERT_EQ(jac.rows(), rows);
  ASSERT_EQ(jac.cols(), static_cast<Eigen::Index>(x.size()));
  for (std::size_t c = 0; c < x.size(); ++c) {
    const double h = step * std::max(1.0, std::abs(x[c]));
    Eigen::VectorXd numeric = central_difference(cost, rows, x, c, h);
    if (richardson) {
      numeric = (4.0 * central_difference(cost, rows, x, c, h / 2.0) - numeric) / 3.0;
    }
    const double rel = (jac.col(static_cast<Eigen::Index>(c)) - numeric).norm() / numeric.norm();
    EXPECT_LT(rel, tolerance) << "variable " << c;
  }
}

// The largest relative differences measured: 8.4e-10 (continuous, central, h = 1e-6); sampled,
// Richardson from h = 1e-3, 4.7e-7, except for a position sensor under a foh (fractions of G/s⁴),
// 1.6e-4: there the terms at s = 0, T³/(1 − z⁻¹)⁴ ~ 1/(ωT)⁴ = 7e12 at the lowest line, cancel
// in the residuals themselves, and their differences inherit the lost digits.
constexpr double kContinuous = 2e-9;

double sampled_tolerance(const match::detail::SampledForm& form) {
  const bool q4 = form.hold == frf::Hold::foh && form.sensor_order == 2;
  return q4 ? 3e-4 : 1e-6;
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
  expect_analytic_equals_central<ContinuousCost<ModelType::three_mass, false>>(
      lines, log_x(theta, false), kContinuous);
  expect_analytic_equals_central<ContinuousCost<ModelType::three_mass, true>>(
      lines, log_x(theta, true), kContinuous);
}

TEST(FitLineJacobian, TwoMassEqualsCentralDifferences) {
  const auto lines = lines_of([](double w) { return kTwo.motor_frf({0.0, w}); });
  const std::vector<double> theta{kTwo.J_m, kTwo.J_g, kTwo.k_g, kTwo.d_g};
  expect_analytic_equals_central<ContinuousCost<ModelType::two_mass, false>>(
      lines, log_x(theta, false), kContinuous);
  expect_analytic_equals_central<ContinuousCost<ModelType::two_mass, true>>(
      lines, log_x(theta, true), kContinuous);
}

/// The lines of lines_of, measured as `form` says (1 ms, each hold and sensor order).
std::vector<match::detail::FitLines> sampled_lines(const match::detail::FitLines& base) {
  std::vector<match::detail::FitLines> out;
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    for (int order = 0; order <= 2; ++order) {
      out.push_back(base);
      out.back().form = {.period_s = 1e-3, .hold = hold, .sensor_order = order};
    }
  }
  return out;
}

std::string form_name(const match::detail::SampledForm& form) {
  return "sensor order " + std::to_string(form.sensor_order) +
         (form.hold == frf::Hold::zoh ? ", zoh" : ", foh");
}

/// The sampled model's Jacobian of lines_of(frf) near θ, for each form, with and without extras.
template <ModelType M, class Frf>
void expect_sampled_equals_central(Frf frf, const std::vector<double>& theta) {
  for (const auto& lines : sampled_lines(lines_of(frf))) {
    SCOPED_TRACE(form_name(lines.form));
    expect_analytic_equals_central<SampledCost<M, false>>(
        lines, log_x(theta, false), sampled_tolerance(lines.form), 1e-3, true);
    expect_analytic_equals_central<SampledCost<M, true>>(lines, log_x(theta, true),
                                                         sampled_tolerance(lines.form), 1e-3, true);
  }
}

TEST(FitLineJacobian, SampledThreeMassEqualsCentralDifferences) {
  expect_sampled_equals_central<ModelType::three_mass>(
      [](double w) {
        return kThree.motor_frf({0.0, w});
      },
      {kThree.J_m, kThree.J_g, kThree.J_l, kThree.k_g, kThree.k_l, kThree.d_g, kThree.d_l});
}

TEST(FitLineJacobian, SampledTwoMassEqualsCentralDifferences) {
  expect_sampled_equals_central<ModelType::two_mass>(
      [](double w) {
        return kTwo.motor_frf({0.0, w});
      },
      {kTwo.J_m, kTwo.J_g, kTwo.k_g, kTwo.d_g});
}

// At d_m = 0 (its bound) the friction's column is a Richardson-extrapolated forward difference.
// Against the analytic column inside the bound, at d_m = ε J_tot ω_lo, it differs by 0.9 ε
// (measured at ε = 1e-3 … 3e-2: the column's own change, so it extrapolates to agreement at 0),
// for every form but a position under a foh: there the fractions of G/s⁴ cancel (see above), and
// the friction's column is not reliable at small d_m by either way; the Jacobian is still formed.
TEST(FitLineJacobian, SampledFrictionColumnAtItsBound) {
  const auto base = lines_of([](double w) { return kThree.motor_frf({0.0, w}); });
  const std::vector<double> theta{kThree.J_m, kThree.J_g, kThree.J_l, kThree.k_g,
                                  kThree.k_l, kThree.d_g, kThree.d_l};
  using Cost = SampledCost<ModelType::three_mass, true>;
  constexpr auto kFriction = match::detail::Layout<ModelType::three_mass, true>::kFriction;
  const double j_tot = kThree.J_m + kThree.J_g + kThree.J_l;
  for (const auto& lines : sampled_lines(base)) {
    SCOPED_TRACE(form_name(lines.form));
    std::vector<double> x = log_x(theta, true);
    const Cost cost(&lines);
    x[kFriction] = 0.0;
    Eigen::MatrixXd at_bound;
    ASSERT_TRUE(cost.line_jacobian(x.data(), at_bound));
    x[kFriction] = 3e-3 * j_tot * lines.omega.front();
    Eigen::MatrixXd inside;
    ASSERT_TRUE(cost.line_jacobian(x.data(), inside));
    const double rel =
        (at_bound.col(kFriction) - inside.col(kFriction)).norm() / inside.col(kFriction).norm();
    const bool q4 = lines.form.hold == frf::Hold::foh && lines.form.sensor_order == 2;
    if (!q4) {
      EXPECT_LT(rel, 4e-3);  // measured 2.7e-3
    }
  }
}

}  // namespace
