// SPDX-License-Identifier: GPL-3.0-or-later
// The sampled-data system of docs/MATH.md §6: discretise() on a case with a closed form, and
// the hold's effect on the thesis plants against the continuous transfer functions of
// docs/MATH.md §2 and §3 written out here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "frf/chain.hpp"
#include "frf/hold.hpp"
#include "frf/state_space.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Eigen::Index kAccM = 2;  // row of the chain state spaces

// Thesis Fig 2.7 (docs/MATH.md §2).
constexpr double kJm = 6e-3, kJg = 30e-3, kKg = 5.0, kDg = 30e-3;
// Thesis Fig 2.10 link (docs/MATH.md §3), with the Fig 2.7 motor and gearbox.
constexpr double kJl = 60e-3, kKl = 5.0, kDl = 30e-3;

Complex two_mass_acc(Complex s) {
  return (kJg * s * s + kDg * s + kKg) /
         (kJm * kJg * s * s + (kJm + kJg) * kDg * s + (kJm + kJg) * kKg);
}

Complex polynomial(const std::vector<double>& coefficients, Complex s) {
  Complex v = 0.0;
  for (const double c : coefficients) v = v * s + c;
  return v;
}

Complex three_mass_acc(Complex s) {
  const double J_tot = kJm + kJg + kJl;
  const std::vector<double> N = {kJg * kJl, kJg * kDl + kJl * kDg + kJl * kDl,
                                 kJg * kKl + kJl * kKg + kJl * kKl + kDg * kDl,
                                 kDg * kKl + kDl * kKg, kKg * kKl};
  const std::vector<double> D = {
      kJm * kJg * kJl, kJg * kJl * kDg + kJm * kJg * kDl + kJm * kJl * kDg + kJm * kJl * kDl,
      kJg * kJl * kKg + kJm * kJg * kKl + kJm * kJl * kKg + kJm * kJl * kKl + J_tot * kDg * kDl,
      J_tot * (kDg * kKl + kDl * kKg), J_tot * kKg * kKl};
  return polynomial(N, s) / polynomial(D, s);
}

frf::Chain fig_2_7() {
  return frf::two_mass_chain({.J_m = kJm, .J_g = kJg, .k_g = kKg, .d_g = kDg});
}
frf::Chain fig_2_10() {
  return frf::three_mass_chain(
      {.J_m = kJm, .J_g = kJg, .J_l = kJl, .k_g = kKg, .k_l = kKl, .d_g = kDg, .d_l = kDl});
}

// |G_hold(e^{jωT}) − G(jω)| / |G(jω)| of the acc_m row at f [Hz].
double hold_error(const frf::Chain& chain, Complex (*continuous)(Complex), double f_hz,
                  double period_s, frf::Hold hold) {
  const double w = kTwoPi * f_hz;
  const std::vector<double> omega = {w};
  const Eigen::MatrixXcd Gd = frf::frequency_response(
      frf::discretise(frf::physical_state_space(chain), period_s, hold), omega);
  const Complex G = continuous(Complex(0.0, w));
  return std::abs(Gd(kAccM, 0) - G) / std::abs(G);
}

}  // namespace

TEST(StateSpace, CheckDimensionsRejectsAMismatchedOutputMatrix) {
  frf::StateSpace s;
  s.A = Eigen::MatrixXd::Zero(2, 2);
  s.B = Eigen::VectorXd::Zero(2);
  s.C = Eigen::MatrixXd::Zero(1, 3);
  s.D = Eigen::VectorXd::Zero(1);
  EXPECT_THROW(s.check_dimensions(), std::invalid_argument);
  s.C = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_NO_THROW(s.check_dimensions());
}

// ẋ = a x + b u: Φ = e^{aT}, Γ0 = b (e^{aT} − 1)/a, and for the triangle hold
// Γ1 = (b/T) ∫_0^T e^{aσ}(T − σ) dσ = b (e^{aT} − 1 − aT)/(a² T).
TEST(StateSpace, DiscretiseOfAFirstOrderSystemMatchesItsClosedForm) {
  const double a = -3.0, b = 2.0, T = 0.1;
  frf::StateSpace s;
  s.A = Eigen::MatrixXd::Constant(1, 1, a);
  s.B = Eigen::VectorXd::Constant(1, b);
  s.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  s.D = Eigen::VectorXd::Zero(1);
  const frf::DiscreteStateSpace zoh = frf::discretise(s, T, frf::Hold::zoh);
  const frf::DiscreteStateSpace foh = frf::discretise(s, T, frf::Hold::foh);
  const double e = std::exp(a * T);
  EXPECT_NEAR(zoh.Phi(0, 0), e, 1e-15);
  EXPECT_NEAR(zoh.Gamma0(0), b * (e - 1.0) / a, 1e-15);
  EXPECT_EQ(zoh.Gamma1(0), 0.0);
  EXPECT_NEAR(foh.Gamma0(0), b * (e - 1.0) / a, 1e-15);
  EXPECT_NEAR(foh.Gamma1(0), b * (e - 1.0 - a * T) / (a * a * T), 1e-15);
  EXPECT_EQ(foh.hold, frf::Hold::foh);
  EXPECT_EQ(foh.period_s, T);
}

// A sampled ramp through a foh is exact: the discrete FRF of ẋ = u (an integrator) with
// the triangle hold is T (z + 1) / (2 (z − 1)), the trapezoidal rule.
TEST(StateSpace, FohIntegratorFrfIsTheTrapezoidalRule) {
  frf::StateSpace s;
  s.A = Eigen::MatrixXd::Zero(1, 1);
  s.B = Eigen::VectorXd::Constant(1, 1.0);
  s.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  s.D = Eigen::VectorXd::Zero(1);
  const double T = 1e-3;
  const std::vector<double> omega = {kTwoPi * 1.0, kTwoPi * 40.0, kTwoPi * 333.0};
  const Eigen::MatrixXcd G = frf::frequency_response(frf::discretise(s, T, frf::Hold::foh), omega);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const Complex z = std::polar(1.0, omega[i] * T);
    const Complex want = T * (z + 1.0) / (2.0 * (z - 1.0));
    EXPECT_LE(std::abs(G(0, static_cast<Eigen::Index>(i)) - want), 1e-12 * std::abs(want))
        << "f " << omega[i] / kTwoPi;
  }
}

// docs/MATH.md §6: on Fig 2.7 at 1 kHz the zoh acceleration FRF is 2 % off G(jω) at 1 Hz and
// 1.6 % at 5 Hz (tolerances: half a unit in the last digit given).
TEST(Hold, ZohAccelerationFrfOfFig27DiffersFromContinuousAsMath6States) {
  EXPECT_NEAR(hold_error(fig_2_7(), two_mass_acc, 1.0, 1e-3, frf::Hold::zoh), 0.02, 0.005);
  EXPECT_NEAR(hold_error(fig_2_7(), two_mass_acc, 5.0, 1e-3, frf::Hold::zoh), 0.016, 0.0005);
}

// docs/MATH.md §6: the foh differences are 2e-5 at 1 Hz and 9e-5 at 5 Hz. The 5 Hz figure is
// 8.496e-5 by the aliasing sum of the next test (and by discretise()), which rounds to 8e-5,
// not 9e-5: asserted here as 8.5e-5 with a tolerance of half a unit in its last digit.
TEST(Hold, FohAccelerationFrfOfFig27DiffersFromContinuousAsMath6States) {
  EXPECT_NEAR(hold_error(fig_2_7(), two_mass_acc, 1.0, 1e-3, frf::Hold::foh), 2e-5, 0.5e-5);
  EXPECT_NEAR(hold_error(fig_2_7(), two_mass_acc, 5.0, 1e-3, frf::Hold::foh), 8.5e-5, 0.05e-5);
}

// The sampled-data FRF is the continuous response through the hold, aliased:
//
//     G_hold(e^{jωT}) = D + Σ_k P(jω_k) H(jω_k),   ω_k = ω + k 2π/T,
//
// with P = G − D the strictly proper part (Fig 2.7: P = −J_g (d_g s + k_g) / (J_m den(s))),
// H = sinc²(ω_k T/2) for the triangle hold and sinc(ω_k T/2) e^{−jω_k T/2} for the zoh
// (sinc x = sin x / x). The D term passes unchanged because Σ_k H(jω_k) = 1 at the samples.
// Summed over |k| ≤ 10⁶: the zoh tail falls as 1/k and leaves about 4e-10 relative at 300 Hz.
TEST(Hold, SampledDataFrfEqualsTheAliasedContinuousResponseThroughTheHold) {
  const double T = 1e-3;
  const double ws = kTwoPi / T;
  auto P = [](Complex s) {
    const Complex den = kJm * kJg * s * s + (kJm + kJg) * kDg * s + (kJm + kJg) * kKg;
    return -kJg * (kDg * s + kKg) / (kJm * den);
  };
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    for (const double f : {1.0, 5.0, 40.0, 300.0}) {
      const double w = kTwoPi * f;
      Complex sum = 0.0;
      for (long k = -1000000; k <= 1000000; ++k) {
        const double wk = w + static_cast<double>(k) * ws;
        const double x = 0.5 * wk * T;
        const double sinc = std::sin(x) / x;
        const Complex H =
            hold == frf::Hold::foh ? Complex(sinc * sinc) : sinc * std::polar(1.0, -x);
        sum += P(Complex(0.0, wk)) * H;
      }
      const Complex want = 1.0 / kJm + sum;
      const std::vector<double> omega = {w};
      const Eigen::MatrixXcd G = frf::frequency_response(
          frf::discretise(frf::physical_state_space(fig_2_7()), T, hold), omega);
      EXPECT_LE(std::abs(G(kAccM, 0) - want), 1e-9 * std::abs(want))
          << frf::to_string(hold) << ", f " << f << " Hz: " << G(kAccM, 0) << " vs " << want;
    }
  }
}

// docs/MATH.md §6: the foh error shrinks as (ωT)²: halving T divides it by 4, twice over.
// Frequencies away from the anti-resonances (Fig 2.7: 2.05 Hz; Fig 2.10: 0.96, 3.10 Hz).
TEST(Hold, FohErrorShrinksAsOmegaTSquaredOnTheTwoMassPlant) {
  for (const double f : {0.5, 1.0, 5.0, 10.0, 20.0}) {
    const double e1 = hold_error(fig_2_7(), two_mass_acc, f, 1e-3, frf::Hold::foh);
    const double e2 = hold_error(fig_2_7(), two_mass_acc, f, 0.5e-3, frf::Hold::foh);
    const double e4 = hold_error(fig_2_7(), two_mass_acc, f, 0.25e-3, frf::Hold::foh);
    EXPECT_NEAR(e1 / e2, 4.0, 0.08) << "f " << f << " Hz";
    EXPECT_NEAR(e2 / e4, 4.0, 0.08) << "f " << f << " Hz";
  }
}

TEST(Hold, FohErrorShrinksAsOmegaTSquaredOnTheThreeMassPlant) {
  for (const double f : {0.3, 2.0, 5.0, 10.0, 20.0}) {
    const double e1 = hold_error(fig_2_10(), three_mass_acc, f, 1e-3, frf::Hold::foh);
    const double e2 = hold_error(fig_2_10(), three_mass_acc, f, 0.5e-3, frf::Hold::foh);
    const double e4 = hold_error(fig_2_10(), three_mass_acc, f, 0.25e-3, frf::Hold::foh);
    EXPECT_NEAR(e1 / e2, 4.0, 0.08) << "f " << f << " Hz";
    EXPECT_NEAR(e2 / e4, 4.0, 0.08) << "f " << f << " Hz";
  }
}

// docs/MATH.md §6: poles map exactly, z = e^{sT}: the eigenvalues of Φ are e^{λT}.
TEST(StateSpace, DiscretisedPolesAreTheExponentialsOfTheContinuousOnes) {
  const frf::StateSpace s = frf::physical_state_space(fig_2_10());
  const double T = 1e-3;
  const frf::DiscreteStateSpace d = frf::discretise(s, T, frf::Hold::zoh);
  const Eigen::VectorXcd lc = s.A.eigenvalues();
  const Eigen::VectorXcd ld = d.Phi.eigenvalues();
  for (Eigen::Index i = 0; i < lc.size(); ++i) {
    if (std::abs(lc(i)) < 1.0) continue;  // the rigid-body pair at 0
    const Complex want = std::exp(lc(i) * T);
    double nearest = 1e300;
    for (Eigen::Index j = 0; j < ld.size(); ++j)
      nearest = std::min(nearest, std::abs(ld(j) - want));
    EXPECT_LE(nearest, 1e-12) << "λ " << lc(i);
  }
}

// decoupled_state_space() separates the rigid-body double integrator exactly (zeros in A),
// so the exact Φ has the block [1 T; 0 1] there and Γ0 = [T²/2; T] / J_tot, however stiff
// the elastic part. On the 15-element thesis chain ‖A T‖ ≈ 1.4e4.
TEST(StateSpace, DiscretiseKeepsTheRigidBodyBlockOfAStiffChainExact) {
  // Thesis Appendix D (docs/MATH.md §14): J_m, J_g, k_g, d_g, J_l, k_l, d_l.
  frf::LumpedLink link{6e-3, 30e-3, 65.0, 30e-3, 60e-3, 20.0, 30e-3};
  link.elements = 15;
  const frf::Chain chain = frf::lumped_link_chain(link);
  const frf::StateSpace s = frf::decoupled_state_space(chain);
  const Eigen::Index N = s.states() / 2;  // r is state 0, ṙ state N
  const double T = 1e-3, J_tot = chain.total_inertia();
  const frf::DiscreteStateSpace d = frf::discretise(s, T, frf::Hold::zoh);
  EXPECT_NEAR(d.Phi(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(d.Phi(N, N), 1.0, 1e-15);
  EXPECT_NEAR(d.Phi(0, N), T, 1e-15 * T);
  EXPECT_NEAR(d.Gamma0(0), T * T / (2.0 * J_tot), 1e-15 * T * T / (2.0 * J_tot));
  EXPECT_NEAR(d.Gamma0(N), T / J_tot, 1e-15 * T / J_tot);
}
