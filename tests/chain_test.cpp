// SPDX-License-Identifier: GPL-3.0-or-later
// Chains and their state spaces (docs/MATH.md §2–§4): the FRFs of physical_state_space()
// against the transfer functions written out from docs/MATH.md, the undamped zero and pole
// relations, decoupled_state_space() against physical_state_space(), and the lumped link.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/state_space.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Rows of the chain state spaces (chain.hpp, kChainOutputs).
constexpr Eigen::Index kAccM = 2;
constexpr Eigen::Index kPosL = 3;

// Log-spaced angular frequencies [rad/s] from f0 to f1 [Hz].
std::vector<double> log_omegas(double f0_hz, double f1_hz, int count) {
  std::vector<double> w(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double f = f0_hz * std::pow(f1_hz / f0_hz, static_cast<double>(i) / (count - 1));
    w[static_cast<std::size_t>(i)] = kTwoPi * f;
  }
  return w;
}

// Σ c_i s^(n−i) for coefficients from the highest power down (Horner).
Complex polynomial(const std::vector<double>& coefficients, Complex s) {
  Complex v = 0.0;
  for (const double c : coefficients) v = v * s + c;
  return v;
}

// The largest |actual − expected| / |expected| over the frequencies.
double max_relative_error(const Eigen::MatrixXcd& G, Eigen::Index row,
                          const std::vector<double>& omega,
                          const std::function<Complex(Complex)>& expected) {
  double worst = 0.0;
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const Complex s(0.0, omega[i]);
    const Complex want = expected(s);
    worst = std::max(worst, std::abs(G(row, static_cast<Eigen::Index>(i)) - want) / std::abs(want));
  }
  return worst;
}

using TwoMass = frf::TwoMassChainParams;
using ThreeMass = frf::ThreeMassChainParams;

// Thesis Fig 2.7 and Appendix B (k_g = 32).
constexpr TwoMass kFig27{6e-3, 30e-3, 5.0, 30e-3};
constexpr TwoMass kAppendixB32{6e-3, 30e-3, 32.0, 30e-3};
// Thesis Fig 2.10 and Appendix C (k_g = 65, k_l = 20).
constexpr ThreeMass kFig210{6e-3, 30e-3, 60e-3, 5.0, 5.0, 30e-3, 30e-3};
constexpr ThreeMass kAppendixC65{6e-3, 30e-3, 60e-3, 65.0, 20.0, 30e-3, 30e-3};

// docs/MATH.md §3, N(s) and D(s) from s⁴ down to s⁰.
std::vector<double> three_mass_numerator(const ThreeMass& p) {
  const auto [J_m, J_g, J_l, k_g, k_l, d_g, d_l] = p;
  (void)J_m;
  return {J_g * J_l, J_g * d_l + J_l * d_g + J_l * d_l,
          J_g * k_l + J_l * k_g + J_l * k_l + d_g * d_l, d_g * k_l + d_l * k_g, k_g * k_l};
}

std::vector<double> three_mass_denominator(const ThreeMass& p) {
  const auto [J_m, J_g, J_l, k_g, k_l, d_g, d_l] = p;
  const double J_tot = J_m + J_g + J_l;
  return {J_m * J_g * J_l, J_g * J_l * d_g + J_m * J_g * d_l + J_m * J_l * d_g + J_m * J_l * d_l,
          J_g * J_l * k_g + J_m * J_g * k_l + J_m * J_l * k_g + J_m * J_l * k_l + J_tot * d_g * d_l,
          J_tot * (d_g * k_l + d_l * k_g), J_tot * k_g * k_l};
}

frf::Chain chain_of(const TwoMass& p) { return frf::two_mass_chain(p); }

frf::Chain chain_of(const ThreeMass& p) { return frf::three_mass_chain(p); }

// The squared frequencies ω² = −λ² of the eigenvalues of A away from 0, ascending
// (each conjugate pair once). The rigid-body eigenvalues of a chain sit within
// √ε ‖A‖ of 0, far below 1 rad/s.
std::vector<double> squared_frequencies(const Eigen::MatrixXd& A) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<double> w2;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const Complex l = es.eigenvalues()(i);
    if (std::abs(l) > 1.0 && l.imag() > 0.0) w2.push_back(l.imag() * l.imag());
  }
  std::sort(w2.begin(), w2.end());
  return w2;
}

// The poles of a chain's FRF: eigenvalues of A.
std::vector<double> squared_pole_frequencies(const frf::StateSpace& ss) {
  return squared_frequencies(ss.A);
}

// The zeros of output row `row` (D ≠ 0): the eigenvalues of A − B C_row / D_row.
std::vector<double> squared_zero_frequencies(const frf::StateSpace& ss, Eigen::Index row) {
  const Eigen::MatrixXd Az = ss.A - ss.B * ss.C.row(row) / ss.D(row);
  return squared_frequencies(Az);
}

// The smallest non-zero undamped natural frequency [rad/s] of a chain: √ of the
// eigenvalues of M⁻¹K, from the symmetric M^{-1/2} K M^{-1/2} (docs/MATH.md §4).
double first_mode_rad_s(const frf::Chain& chain) {
  const auto N = static_cast<Eigen::Index>(chain.inertias.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
  for (Eigen::Index i = 1; i < N; ++i) {
    const double k = chain.stiffnesses[static_cast<std::size_t>(i - 1)];
    K(i - 1, i - 1) += k;
    K(i, i) += k;
    K(i - 1, i) -= k;
    K(i, i - 1) -= k;
  }
  Eigen::VectorXd s(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    s(i) = 1.0 / std::sqrt(chain.inertias[static_cast<std::size_t>(i)]);
  }
  const Eigen::MatrixXd S = s.asDiagonal() * K * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
  // Ascending; the first is the rigid-body 0.
  return std::sqrt(es.eigenvalues()(1));
}

// Thesis multi-mass parameters (docs/MATH.md §14, Appendix D).
frf::LumpedLink thesis_multi_mass(int elements) {
  // Thesis Appendix D (docs/MATH.md §14): J_m, J_g, k_g, d_g, J_l, k_l, d_l.
  frf::LumpedLink link{6e-3, 30e-3, 65.0, 30e-3, 60e-3, 20.0, 30e-3};
  link.elements = elements;
  return link;
}

using Realisation = frf::StateSpace (*)(const frf::Chain&);

// The band an acceleration FRF is checked on to 1e-12. The physical coordinates of docs/MATH.md §4
// form acc_m = k (φ_m − φ_g)/J_m from rigid-body angles (ω_p/ω)² larger than the result, so
// below ~0.5 Hz they lose digits to rounding (1.2e-12 at 0.05 Hz, against a long-double
// reference); the decoupled coordinates that LtiPlant and `frfkit response` use do not, and
// are checked down to 0.05 Hz.
double lowest_checked_hz(Realisation realise) {
  return realise == frf::physical_state_space ? 0.5 : 0.05;
}

void expect_two_mass_acceleration_frf(const TwoMass& p, Realisation realise) {
  const auto [J_m, J_g, k_g, d_g] = p;
  const std::vector<double> omega = log_omegas(lowest_checked_hz(realise), 200.0, 400);
  const Eigen::MatrixXcd G = frf::frequency_response(realise(chain_of(p)), omega);
  // docs/MATH.md §2.
  EXPECT_LE(
      max_relative_error(G, kAccM, omega,
                         [&](Complex s) {
                           return (J_g * s * s + d_g * s + k_g) /
                                  (J_m * J_g * s * s + (J_m + J_g) * d_g * s + (J_m + J_g) * k_g);
                         }),
      1e-12);
}

void expect_three_mass_acceleration_frf(const ThreeMass& p, Realisation realise) {
  const std::vector<double> omega = log_omegas(lowest_checked_hz(realise), 200.0, 400);
  const Eigen::MatrixXcd G = frf::frequency_response(realise(chain_of(p)), omega);
  const std::vector<double> N = three_mass_numerator(p);
  const std::vector<double> D = three_mass_denominator(p);
  EXPECT_LE(max_relative_error(G, kAccM, omega,
                               [&](Complex s) { return polynomial(N, s) / polynomial(D, s); }),
            1e-12);
}

// Link acceleration (jω)² φ_l / τ of docs/MATH.md §2 / §3 against row pos_l times (jω)².
void expect_two_mass_link_frf(const TwoMass& p, Realisation realise) {
  const auto [J_m, J_g, k_g, d_g] = p;
  const std::vector<double> omega = log_omegas(0.05, 200.0, 400);
  Eigen::MatrixXcd G = frf::frequency_response(realise(chain_of(p)), omega);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    G(kPosL, static_cast<Eigen::Index>(i)) *= -omega[i] * omega[i];
  }
  EXPECT_LE(
      max_relative_error(G, kPosL, omega,
                         [&](Complex s) {
                           return (d_g * s + k_g) /
                                  (J_m * J_g * s * s + (J_m + J_g) * d_g * s + (J_m + J_g) * k_g);
                         }),
      1e-12);
}

void expect_three_mass_link_frf(const ThreeMass& p, Realisation realise) {
  const std::vector<double> omega = log_omegas(0.05, 200.0, 400);
  Eigen::MatrixXcd G = frf::frequency_response(realise(chain_of(p)), omega);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    G(kPosL, static_cast<Eigen::Index>(i)) *= -omega[i] * omega[i];
  }
  const std::vector<double> D = three_mass_denominator(p);
  EXPECT_LE(
      max_relative_error(
          G, kPosL, omega,
          [&](Complex s) { return (p.d_g * s + p.k_g) * (p.d_l * s + p.k_l) / polynomial(D, s); }),
      1e-12);
}

}  // namespace

// Over 0.05–200 Hz, 1e-12 relative; Fig 2.7 / Appendix B (k_g 32), Fig 2.10 / Appendix C
// (k_g 65, k_l 20).
TEST(ChainFrf, PhysicalTwoMassAccelerationMatchesMath2TransferFunction) {
  expect_two_mass_acceleration_frf(kFig27, frf::physical_state_space);
  expect_two_mass_acceleration_frf(kAppendixB32, frf::physical_state_space);
}

TEST(ChainFrf, PhysicalTwoMassLinkAccelerationMatchesMath2TransferFunction) {
  expect_two_mass_link_frf(kFig27, frf::physical_state_space);
  expect_two_mass_link_frf(kAppendixB32, frf::physical_state_space);
}

TEST(ChainFrf, PhysicalThreeMassAccelerationMatchesMath3TransferFunction) {
  expect_three_mass_acceleration_frf(kFig210, frf::physical_state_space);
  expect_three_mass_acceleration_frf(kAppendixC65, frf::physical_state_space);
}

TEST(ChainFrf, PhysicalThreeMassLinkAccelerationMatchesMath3TransferFunction) {
  expect_three_mass_link_frf(kFig210, frf::physical_state_space);
  expect_three_mass_link_frf(kAppendixC65, frf::physical_state_space);
}

TEST(ChainFrf, DecoupledStateSpaceAccelerationMatchesMath2And3TransferFunctions) {
  expect_two_mass_acceleration_frf(kFig27, frf::decoupled_state_space);
  expect_two_mass_acceleration_frf(kAppendixB32, frf::decoupled_state_space);
  expect_three_mass_acceleration_frf(kFig210, frf::decoupled_state_space);
  expect_three_mass_acceleration_frf(kAppendixC65, frf::decoupled_state_space);
}

TEST(ChainUndamped, TwoMassZeroAndPoleFollowMath2) {
  const auto [J_m, J_g, k_g, d_g] = kFig27;
  (void)d_g;
  const frf::StateSpace ss = frf::physical_state_space(
      frf::two_mass_chain({.J_m = J_m, .J_g = J_g, .k_g = k_g, .d_g = 0.0}));
  const std::vector<double> zeros = squared_zero_frequencies(ss, kAccM);
  const std::vector<double> poles = squared_pole_frequencies(ss);
  ASSERT_EQ(zeros.size(), 1u);
  ASSERT_EQ(poles.size(), 1u);
  EXPECT_NEAR(zeros[0], k_g / J_g, 1e-12 * (k_g / J_g));
  EXPECT_NEAR(poles[0], k_g * (J_m + J_g) / (J_m * J_g), 1e-12 * (k_g * (J_m + J_g) / (J_m * J_g)));
}

TEST(ChainUndamped, ThreeMassZerosAndPolesFollowMath3Relations) {
  for (const ThreeMass& p : {kFig210, kAppendixC65}) {
    const auto [J_m, J_g, J_l, k_g, k_l, d_g, d_l] = p;
    (void)d_g;
    (void)d_l;
    const frf::StateSpace ss = frf::physical_state_space(frf::three_mass_chain(
        {.J_m = J_m, .J_g = J_g, .J_l = J_l, .k_g = k_g, .k_l = k_l, .d_g = 0.0, .d_l = 0.0}));
    const std::vector<double> z = squared_zero_frequencies(ss, kAccM);
    const std::vector<double> w = squared_pole_frequencies(ss);
    ASSERT_EQ(z.size(), 2u);
    ASSERT_EQ(w.size(), 2u);
    const double J_tot = J_m + J_g + J_l;
    const double a1 = k_l / J_l + (k_g + k_l) / J_g;
    const double a0 = k_g * k_l / (J_g * J_l);
    const double b1 = a1 + k_g / J_m;
    const double b0 = a0 * J_tot / J_m;
    EXPECT_NEAR(z[0] + z[1], a1, 1e-12 * a1) << "k_g " << k_g;
    EXPECT_NEAR(z[0] * z[1], a0, 1e-12 * a0) << "k_g " << k_g;
    EXPECT_NEAR(w[0] + w[1], b1, 1e-12 * b1) << "k_g " << k_g;
    EXPECT_NEAR(w[0] * w[1], b0, 1e-12 * b0) << "k_g " << k_g;
    // docs/MATH.md §1: a collocated chain interlaces ω_z1 < ω_p1 < ω_z2 < ω_p2.
    EXPECT_LT(z[0], w[0]);
    EXPECT_LT(w[0], z[1]);
    EXPECT_LT(z[1], w[1]);
  }
}

TEST(ChainDecoupled, HasTheSameFrfAsThePhysicalStateSpaceOnAllOutputs) {
  const std::vector<frf::Chain> chains = {chain_of(kFig27), chain_of(kFig210),
                                          chain_of(kAppendixC65),
                                          frf::lumped_link_chain(thesis_multi_mass(15))};
  // From 0.5 Hz: below it the physical side is the less accurate one (lowest_checked_hz).
  const std::vector<double> omega =
      log_omegas(lowest_checked_hz(frf::physical_state_space), 200.0, 300);
  for (std::size_t c = 0; c < chains.size(); ++c) {
    const Eigen::MatrixXcd Gp =
        frf::frequency_response(frf::physical_state_space(chains[c]), omega);
    const Eigen::MatrixXcd Gd =
        frf::frequency_response(frf::decoupled_state_space(chains[c]), omega);
    ASSERT_EQ(Gd.rows(), 4);
    for (Eigen::Index r = 0; r < 4; ++r) {
      // Lines where a response has fallen below 1e-9 of its largest value (the tip angle of
      // the 15-element chain at 200 Hz is 1e-19 of its 0.05 Hz value) are left out: there
      // both realisations carry only the rounding of their rigid-body coordinates.
      const double floor = 1e-9 * Gp.row(r).cwiseAbs().maxCoeff();
      double worst = 0.0;
      for (Eigen::Index i = 0; i < Gp.cols(); ++i) {
        if (std::abs(Gp(r, i)) < floor) continue;
        worst = std::max(worst, std::abs(Gd(r, i) - Gp(r, i)) / std::abs(Gp(r, i)));
      }
      EXPECT_LE(worst, 1e-10) << "chain " << c << ", row " << r;
    }
  }
}

TEST(LumpedLinkChain, ElementsFollowMath4) {
  frf::LumpedLink link = thesis_multi_mass(5);
  link.J_tip = 0.01;
  const frf::Chain c = frf::lumped_link_chain(link);
  ASSERT_EQ(c.inertias.size(), 7u);
  ASSERT_EQ(c.stiffnesses.size(), 6u);
  ASSERT_EQ(c.dampings.size(), 6u);
  EXPECT_EQ(c.inertias[0], link.J_m);
  EXPECT_EQ(c.inertias[1], link.J_g);
  EXPECT_EQ(c.stiffnesses[0], link.k_g);
  EXPECT_EQ(c.dampings[0], link.d_g);
  const double sum_sq = 5.0 * 6.0 * 11.0 / 6.0;  // Σ_{j=1}^{5} j² = n(n+1)(2n+1)/6 = 55
  double link_inertia = 0.0;
  for (int i = 1; i <= 5; ++i) {
    const auto e = static_cast<std::size_t>(i + 1);
    const double expected = link.J_l * i * i / sum_sq + (i == 5 ? link.J_tip : 0.0);
    EXPECT_NEAR(c.inertias[e], expected, 1e-15 * expected) << "element " << i;
    EXPECT_NEAR(c.stiffnesses[e - 1], 5.0 * link.k_l, 1e-15 * 5.0 * link.k_l) << "element " << i;
    EXPECT_NEAR(c.dampings[e - 1], 5.0 * link.d_l, 1e-15 * 5.0 * link.d_l) << "element " << i;
    link_inertia += c.inertias[e];
  }
  EXPECT_NEAR(link_inertia, link.J_l + link.J_tip, 1e-15);
}

TEST(LumpedLinkChain, LinkElementInertiasAddUpToTheLinkInertia) {
  for (const int n : {1, 2, 7, 15, 60}) {
    const frf::Chain c = frf::lumped_link_chain(thesis_multi_mass(n));
    double link_inertia = 0.0;
    for (std::size_t i = 2; i < c.inertias.size(); ++i) link_inertia += c.inertias[i];
    EXPECT_NEAR(link_inertia, 60e-3, 1e-15) << "elements " << n;
    EXPECT_NEAR(c.total_inertia(), 96e-3, 1e-15) << "elements " << n;
  }
}

TEST(LumpedLinkChain, OneElementIsTheThreeMassChain) {
  const frf::LumpedLink link = thesis_multi_mass(1);
  const frf::Chain lumped = frf::lumped_link_chain(link);
  const frf::Chain three = frf::three_mass_chain({.J_m = link.J_m,
                                                  .J_g = link.J_g,
                                                  .J_l = link.J_l,
                                                  .k_g = link.k_g,
                                                  .k_l = link.k_l,
                                                  .d_g = link.d_g,
                                                  .d_l = link.d_l});
  EXPECT_EQ(lumped.inertias, three.inertias);
  EXPECT_EQ(lumped.stiffnesses, three.stiffnesses);
  EXPECT_EQ(lumped.dampings, three.dampings);
  const std::vector<double> omega = log_omegas(0.05, 200.0, 100);
  const Eigen::MatrixXcd Gl = frf::frequency_response(frf::physical_state_space(lumped), omega);
  const Eigen::MatrixXcd G3 = frf::frequency_response(frf::physical_state_space(three), omega);
  EXPECT_EQ((Gl - G3).cwiseAbs().maxCoeff(), 0.0);
}

TEST(LumpedLinkChain, FirstLinkModeRisesStrictlyTowardsItsLimitAsElementsGrow) {
  const std::vector<int> elements = {1, 2, 3, 5, 10, 15, 30, 60};
  const double limit = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(400)));
  double previous = 0.0;
  for (const int n : elements) {
    const double w = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(n)));
    EXPECT_LT(w, limit) << "elements " << n;
    EXPECT_GT(w, previous) << "elements " << n;
    previous = w;
  }
}

// docs/MATH.md §4 puts each element's inertia at the outer end of its segment, a first-order
// lumping: ω_1(n_e) ≈ ω_1(∞) − c/n_e. So the increments shrink with the step in 1/n_e (the
// steps 10→15 and 15→30 are both 1/30 and give equal increments to leading order), and
// n_e·(ω_1(∞) − ω_1(n_e)) tends to a constant. ω_1(∞) by Richardson from n_e = 400 and 800.
TEST(LumpedLinkChain, FirstLinkModeConvergesFromBelowAtFirstOrderInOneOverElements) {
  const double w400 = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(400)));
  const double w800 = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(800)));
  const double limit = 2.0 * w800 - w400;
  const double c60 =
      60.0 * (limit - first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(60))));
  EXPECT_GT(c60, 0.0);
  for (const int n : {10, 15, 30}) {
    const double cn = n * (limit - first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(n))));
    EXPECT_NEAR(cn, c60, 0.01 * c60) << "elements " << n;
  }
  // Halving 1/n_e halves the increment: 15 → 30 → 60.
  const double w15 = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(15)));
  const double w30 = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(30)));
  const double w60 = first_mode_rad_s(frf::lumped_link_chain(thesis_multi_mass(60)));
  EXPECT_NEAR((w30 - w15) / (w60 - w30), 2.0, 0.02);
}

namespace {

std::string check_error(const frf::Chain& c) {
  try {
    c.check();
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ChainCheck, NamesTheValueThatBreaksARule) {
  EXPECT_EQ(check_error({{1.0, 2.0}, {3.0}, {0.0}}), "");
  EXPECT_EQ(check_error({{1.0}, {}, {}}), "chain: needs at least two inertias, got 1");
  EXPECT_EQ(check_error({{1.0, 2.0}, {3.0, 4.0}, {0.0}}),
            "chain: needs one spring and one damper between neighbours, got 2 inertias, 2 "
            "springs and 1 dampers");
  EXPECT_EQ(check_error({{1.0, -0.5}, {3.0}, {0.0}}), "chain: inertia J_1 must be > 0, got -0.5");
  EXPECT_EQ(check_error({{1.0, 2.0, 3.0}, {3.0, 0.0}, {0.0, 0.0}}),
            "chain: stiffness k_2 must be > 0, got 0");
  EXPECT_EQ(check_error({{1.0, 2.0}, {3.0}, {-1.0}}), "chain: damping d_1 must be >= 0, got -1");
  EXPECT_EQ(check_error({{1.0, 2.0}, {3.0}, {std::nan("")}}),
            "chain: damping d_1 must be >= 0, got nan");
}
