// SPDX-License-Identifier: GPL-3.0-or-later
// The finite-element flexible link (docs/MATH.md §5): hub-locked frequencies against the exact
// clamped beam with a tip mass and rotary inertia, the rigid-rotation coupling, angular
// momentum, the modal realisation against the finite-element FRF, the motor FRF's shape
// (docs/MATH.md §1), modal truncation, the bundled presets, and bad model files.
#include "frf/beam_fem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "cli_fixture.hpp"
#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/model_file.hpp"
#include "frf/state_space.hpp"

namespace {

using Complex = std::complex<double>;
using Eigen::Index;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr Index kAccM = 2;  // rows of kChainOutputs
constexpr Index kPosL = 3;

// A light arm: the bundled presets' 0.8 m aluminium strip and tip load.
frf::BeamFem arm(int elements = 20) {
  frf::BeamFem b;
  b.J_m = 0.006;
  b.k_g = 30.0;
  b.d_g = 0.02;
  b.gear_ratio = 5.0;
  b.J_hub = 0.05;
  b.length_m = 0.8;
  b.EI = 14.9;
  b.mass_per_length = 0.432;
  b.elements = elements;
  b.tip_mass = 0.2;
  b.tip_inertia = 1e-4;
  b.damping = {.type = frf::BeamDamping::Type::modal, .zeta = 0.01};
  return b;
}

// The frequency equation of a clamped-free Euler–Bernoulli beam carrying a point mass m and
// rotary inertia J at x = L. With w = C1 (cosh βx − cos βx) + C2 (sinh βx − sin βx) (clamped
// at 0), ξ = βL, μ = m/(ρA L), j = J/(ρA L³) and ω² = β⁴ EI/ρA, the tip conditions
// EI w″(L) = ω² J w′(L) and EI w‴(L) = −ω² m w(L) (the boundary terms of the variation of
// ½∫EI w″² − ½ω²(∫ρA w² + m w(L)² + J w′(L)²)) give det [a11 a12; a21 a22] = 0 with
//   a11 = ch + c − j ξ³ (sh + s),   a12 = sh + s − j ξ³ (ch − c),
//   a21 = sh − s + μ ξ (ch − c),    a22 = ch + c + μ ξ (sh − s).
// μ = j = 0 gives 1 + cosh ξ cos ξ = 0. Divided by cosh² ξ to keep it O(1).
double frequency_equation(double xi, double mu, double j) {
  const double ch = std::cosh(xi), sh = std::sinh(xi), c = std::cos(xi), s = std::sin(xi);
  const double x3 = xi * xi * xi;
  const double a11 = ch + c - j * x3 * (sh + s);
  const double a12 = sh + s - j * x3 * (ch - c);
  const double a21 = sh - s + mu * xi * (ch - c);
  const double a22 = ch + c + mu * xi * (sh - s);
  return (a11 * a22 - a12 * a21) / (ch * ch);
}

// The first `count` roots ξ_i: sign changes on a 0.01 grid, then bisection to rounding.
std::vector<double> frequency_roots(double mu, double j, std::size_t count) {
  std::vector<double> roots;
  constexpr double kStep = 0.01;
  for (double a = kStep; roots.size() < count && a < 100.0; a += kStep) {
    double lo = a, hi = a + kStep;
    double f_lo = frequency_equation(lo, mu, j);
    if (f_lo * frequency_equation(hi, mu, j) > 0.0) continue;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double f_mid = frequency_equation(mid, mu, j);
      if ((f_mid < 0.0) == (f_lo < 0.0)) {
        lo = mid;
        f_lo = f_mid;
      } else {
        hi = mid;
      }
    }
    roots.push_back(0.5 * (lo + hi));
  }
  return roots;
}

// ω_i = ξ_i² √(EI / (ρA L⁴)) [rad/s] of the hub-locked beam.
std::vector<double> exact_hub_locked(const frf::BeamFem& b, std::size_t count) {
  const double L = b.length_m;
  const double rA = b.mass_per_length;
  std::vector<double> w =
      frequency_roots(b.tip_mass / (rA * L), b.tip_inertia / (rA * L * L * L), count);
  for (double& x : w) x = x * x * std::sqrt(b.EI / (rA * L * L * L * L));
  return w;
}

// The natural frequencies [rad/s] of the finite-element beam with the hub locked: the
// deflection block of M and K (gear ratio 1, so the block is the link's own).
Eigen::VectorXd fem_hub_locked(frf::BeamFem b) {
  b.gear_ratio = 1.0;
  const frf::BeamFemMatrices fem = frf::beam_fem_matrices(b);
  const Index nw = fem.M.rows() - 2;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
      fem.K.bottomRightCorner(nw, nw), fem.M.bottomRightCorner(nw, nw), Eigen::EigenvaluesOnly);
  return es.eigenvalues().cwiseSqrt();
}

TEST(BeamFemAnalytic, FrequencyEquationRootsMatchScipy) {
  // /usr/bin/python3, SciPy 1.10.1: scipy.optimize.brentq(f, a, a + 0.01, xtol=1e-15) on the
  // same f (divided by cosh² ξ) with mu = 0.5, j = 0.05, over a 0.01 grid from 0.01.
  const std::vector<double> scipy = {1.3706148371904274, 2.8638757228484417, 5.1462480629453795};
  const std::vector<double> roots = frequency_roots(0.5, 0.05, 3);
  ASSERT_EQ(roots.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(roots[i], scipy[i], 1e-12) << i;
  // No tip load: 1 + cosh ξ cos ξ = 0, ξ_1 = 1.8751040687119611.
  EXPECT_NEAR(frequency_roots(0.0, 0.0, 1)[0], 1.8751040687119611, 1e-12);
}

TEST(BeamFem, HubLockedFrequenciesMatchTheClampedBeamWithTipMassAndRotaryInertia) {
  frf::BeamFem heavy_tip = arm();
  heavy_tip.length_m = 1.0;
  heavy_tip.EI = 1.0;
  heavy_tip.mass_per_length = 1.0;
  heavy_tip.tip_mass = 0.5;  // μ = 0.5, j = 0.05: the SciPy case above
  heavy_tip.tip_inertia = 0.05;
  for (const frf::BeamFem& b : {arm(), heavy_tip}) {
    const std::vector<double> exact = exact_hub_locked(b, 3);
    const Eigen::VectorXd fem = fem_hub_locked(b);
    ASSERT_EQ(exact.size(), 3U);
    for (Index i = 0; i < 3; ++i) {
      const double err = fem(i) / exact[static_cast<std::size_t>(i)] - 1.0;
      EXPECT_LT(std::abs(err), 1e-3) << "mode " << i << " tip mass " << b.tip_mass;
    }
  }
}

TEST(BeamFem, HubLockedFrequenciesConvergeFromAboveAsElementsAreAdded) {
  const std::vector<double> exact = exact_hub_locked(arm(), 3);
  std::vector<double> previous(3, 1e300);
  for (const int n : {2, 4, 8, 16}) {  // nested meshes: Rayleigh–Ritz bounds that decrease
    const Eigen::VectorXd fem = fem_hub_locked(arm(n));
    for (std::size_t i = 0; i < 3; ++i) {
      const double err = fem(static_cast<Index>(i)) / exact[i] - 1.0;
      EXPECT_GT(err, -1e-12) << "n " << n << " mode " << i;
      EXPECT_LT(err, previous[i]) << "n " << n << " mode " << i;
      previous[i] = err;
    }
  }
}

TEST(BeamFem, MassAndStiffnessAreExactOnACubicDeflection) {
  // w(x) = x² (nodal (x_i², 2 x_i), clamped at the root) lies in the Hermite space, so the
  // energies are exact: wᵀ M_ww w = ∫ρA x⁴ dx + m L⁴ + I (2L)², wᵀ K_ww w = ∫EI (w″)² dx
  // = 4 EI L, and the rigid-rotation coupling (docs/MATH.md §5) cᵀ w = ∫ρA x w dx + m L w(L)
  // + I w′(L) = ρA L⁴/4 + m L³ + 2 I L; the hub entry is J_hub + ∫ρA x² dx + m L² + I.
  const frf::BeamFem b = arm(7);
  const frf::BeamFemMatrices fem = frf::beam_fem_matrices(b);
  const Index nw = fem.M.rows() - 2;
  const double N2 = b.gear_ratio * b.gear_ratio;
  const double L = b.length_m;
  const double rA = b.mass_per_length;
  const double m = b.tip_mass;
  const double I = b.tip_inertia;
  Eigen::VectorXd w(nw);
  for (Index i = 0; i < nw / 2; ++i) {
    const double x = L * static_cast<double>(i + 1) / b.elements;
    w(2 * i) = x * x;
    w(2 * i + 1) = 2.0 * x;
  }
  const Eigen::MatrixXd Mww = fem.M.bottomRightCorner(nw, nw) * N2;
  const Eigen::MatrixXd Kww = fem.K.bottomRightCorner(nw, nw) * N2;
  const Eigen::VectorXd c = fem.M.col(1).tail(nw) * N2;
  const double kinetic = rA * std::pow(L, 5) / 5.0 + m * std::pow(L, 4) + I * 4.0 * L * L;
  EXPECT_NEAR(w.dot(Mww * w), kinetic, 1e-13 * kinetic);
  EXPECT_NEAR(w.dot(Kww * w), 4.0 * b.EI * L, 1e-12 * b.EI * L);
  const double coupling = rA * std::pow(L, 4) / 4.0 + m * L * L * L + 2.0 * I * L;
  EXPECT_NEAR(c.dot(w), coupling, 1e-13 * coupling);
  const double rigid = rA * L * L * L / 3.0 + m * L * L + I;
  EXPECT_NEAR(fem.M(1, 1) * N2, b.J_hub + rigid, 1e-14 * rigid);
  EXPECT_DOUBLE_EQ(fem.M(0, 0), b.J_m);
  EXPECT_NEAR(b.total_inertia(), b.J_m + (b.J_hub + rigid) / N2, 1e-15);
}

// The angular momentum about the motor axis, J_m φ̇_m + (first row of the link's M) q̇_link
// / N = (e_0 + e_1)ᵀ M q̇ in motor-side coordinates, after a torque pulse: it must equal the
// impulse Σ u_k T (zoh) from then on. Largest relative deviation over a 3 s free run.
struct MomentumDrift {
  double fem = 0.0;    // the finite-element model itself
  double modal = 0.0;  // the modal realisation, q̇ = modes · η̇
};

MomentumDrift momentum_drift(const frf::BeamFem& b) {
  const frf::BeamFemMatrices fem = frf::beam_fem_matrices(b);
  const Index q = fem.M.rows();
  // The finite-element model in its generalised momenta, x = [q; p], p = M q̇:
  // q̇ = M⁻¹ p, ṗ = e_0 u − K q − D M⁻¹ p, so (e_0 + e_1)ᵀ p is read without M⁻¹'s rounding.
  const Eigen::MatrixXd Minv = fem.M.inverse();
  frf::StateSpace sys;
  sys.A = Eigen::MatrixXd::Zero(2 * q, 2 * q);
  sys.A.topRightCorner(q, q) = Minv;
  sys.A.bottomLeftCorner(q, q) = -fem.K;
  sys.A.bottomRightCorner(q, q) = -fem.D * Minv;
  sys.B = Eigen::VectorXd::Unit(2 * q, q);
  sys.C = Eigen::MatrixXd::Zero(1, 2 * q);
  sys.D = Eigen::VectorXd::Zero(1);
  const frf::BeamFemModel model = frf::beam_fem_model(b);
  constexpr double T = 1e-3;
  const frf::DiscreteStateSpace d = frf::discretise(sys, T, frf::Hold::zoh);
  const frf::DiscreteStateSpace dm = frf::discretise(model.system, T, frf::Hold::zoh);
  const Eigen::RowVectorXd h = fem.M.topRows(2).colwise().sum();
  const Eigen::RowVectorXd h_modal = h * model.modes;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * q);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(dm.Phi.rows());
  const Index n = model.modes.cols();
  double impulse = 0.0;
  MomentumDrift drift;
  for (int k = 0; k < 3000; ++k) {
    const double u = k < 20 ? 0.5 : 0.0;  // 20 ms pulse, then 2.98 s free
    x = d.Phi * x + d.Gamma0 * u;
    z = dm.Phi * z + dm.Gamma0 * u;
    impulse += u * T;
    if (k < 20) continue;
    drift.fem = std::max(drift.fem, std::abs(x.tail(q).head(2).sum() - impulse) / impulse);
    drift.modal = std::max(drift.modal, std::abs(h_modal.dot(z.tail(n)) - impulse) / impulse);
  }
  return drift;
}

TEST(BeamFem, AngularMomentumIsConservedAfterATorquePulse) {
  frf::BeamFem undamped = arm(20);
  undamped.d_g = 0.0;
  undamped.damping.zeta = 0.0;
  // Damping is internal too: gearbox, modal and Rayleigh beam damping leave it unchanged.
  frf::BeamFem rayleigh = arm(20);
  rayleigh.damping = {.type = frf::BeamDamping::Type::rayleigh, .alpha = 0.5, .beta = 1e-3};
  // The bound is the rounding of the dense e^{AT} over 3000 steps: the top Rayleigh-damped
  // modes make ‖A T‖ ≈ 1e4. A torque on the rigid rotation (a damper or spring to ground, a
  // wrong coupling) would move it by its own size, ~1e-2 and more.
  for (const frf::BeamFem& b : {undamped, arm(20), rayleigh}) {
    const MomentumDrift drift = momentum_drift(b);
    EXPECT_LT(drift.fem, 1e-8) << "d_g " << b.d_g;
    EXPECT_LT(drift.modal, 1e-8) << "d_g " << b.d_g;
  }
}

// The finite-element FRF (K + jω D − ω² M) q = e_0 on the rows of BeamFemModel::system.
Eigen::MatrixXcd fem_frf(const frf::BeamFem& b, const std::vector<double>& omega) {
  const frf::BeamFemMatrices fem = frf::beam_fem_matrices(b);
  const Index q = fem.M.rows();
  const double L = b.length_m;
  const double N = b.gear_ratio;
  Eigen::MatrixXcd G(6, static_cast<Index>(omega.size()));
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const double w = omega[i];
    const Eigen::MatrixXcd Z = fem.K.cast<Complex>() + Complex(0.0, w) * fem.D.cast<Complex>() -
                               (w * w) * fem.M.cast<Complex>();
    const Eigen::VectorXcd x = Z.partialPivLu().solve(Eigen::VectorXcd::Unit(q, 0));
    const auto col = static_cast<Index>(i);
    G(0, col) = x(0);
    G(1, col) = Complex(0.0, w) * x(0);
    G(2, col) = -w * w * x(0);
    G(kPosL, col) = x(1) + x(q - 2) / L;
    G(frf::kBeamHubRow, col) = x(1) / N;
    G(frf::kBeamTipDeflectionRow, col) = x(q - 2) / N;
  }
  return G;
}

std::vector<double> log_omega(double f0_hz, double f1_hz, int points) {
  std::vector<double> w(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    w[static_cast<std::size_t>(i)] =
        kTwoPi * f0_hz * std::pow(f1_hz / f0_hz, static_cast<double>(i) / (points - 1));
  }
  return w;
}

TEST(BeamFem, ModalRealisationEqualsTheFiniteElementFrf) {
  frf::BeamFem rayleigh = arm(12);
  rayleigh.gear_ratio = 3.0;
  rayleigh.damping = {.type = frf::BeamDamping::Type::rayleigh, .alpha = 0.2, .beta = 2e-4};
  // Up to the Nyquist frequency of a 1 kHz drive (above it pos_l falls below 1e-20).
  const std::vector<double> omega = log_omega(0.05, 500.0, 200);
  for (const frf::BeamFem& b : {arm(12), rayleigh}) {
    const Eigen::MatrixXcd truth = fem_frf(b, omega);
    const Eigen::MatrixXcd G = frf::frequency_response(frf::beam_fem_model(b).system, omega);
    for (Index r = 0; r < 6; ++r) {
      for (Index i = 0; i < G.cols(); ++i) {
        EXPECT_LT(std::abs(G(r, i) - truth(r, i)), 1e-8 * std::abs(truth(r, i)))
            << "row " << r << " at " << omega[static_cast<std::size_t>(i)] / kTwoPi << " Hz";
      }
    }
  }
}

// The undamped anti-resonances (motor locked: drop coordinate 0) and resonances [rad/s] of
// the finite-element model, the rigid mode left out.
void undamped_pairs(const frf::BeamFem& b, Eigen::VectorXd& zeros, Eigen::VectorXd& poles) {
  const frf::BeamFemMatrices fem = frf::beam_fem_matrices(b);
  const Index q = fem.M.rows();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> z(
      fem.K.bottomRightCorner(q - 1, q - 1), fem.M.bottomRightCorner(q - 1, q - 1),
      Eigen::EigenvaluesOnly);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> p(fem.K, fem.M,
                                                                    Eigen::EigenvaluesOnly);
  zeros = z.eigenvalues().cwiseSqrt();
  poles = p.eigenvalues().tail(q - 1).cwiseSqrt();
}

TEST(BeamFem, MotorFrfInterlacesAndHasDcGainOverJtotAndHfGainOverJm) {
  for (const double J_hub : {0.005, 0.5}) {
    frf::BeamFem b = arm(20);
    b.J_hub = J_hub;
    Eigen::VectorXd zeros, poles;
    undamped_pairs(b, zeros, poles);
    ASSERT_EQ(zeros.size(), poles.size());
    // ω_z1 < ω_p1 < ω_z2 < ω_p2 (docs/MATH.md §1): strictly for the first pairs; the high beam
    // modes barely move the motor, their zero and pole agree to the eigensolver's rounding.
    EXPECT_LT(zeros(0), poles(0));
    EXPECT_LT(poles(0), zeros(1));
    EXPECT_LT(zeros(1), poles(1));
    for (Index i = 0; i < zeros.size(); ++i) {
      EXPECT_LT(zeros(i), poles(i) * (1.0 + 1e-9)) << "pair " << i;
      if (i + 1 < zeros.size()) {
        EXPECT_LT(poles(i), zeros(i + 1) * (1.0 + 1e-9)) << "pair " << i;
      }
    }
    const frf::StateSpace sys = frf::beam_fem_state_space(b);
    // G = (1/J_tot)(1 + O(ω²/ω_z1²)) far below the first anti-resonance and
    // (1/J_m)(1 + O(ω_pmax²/ω²)) far above the last resonance.
    const std::vector<double> omega = {1e-4 * zeros(0), 1e4 * poles(poles.size() - 1)};
    const Eigen::MatrixXcd G = frf::frequency_response(sys, omega);
    EXPECT_LT(std::abs(G(kAccM, 0) * b.total_inertia() - 1.0), 1e-7) << J_hub;
    EXPECT_LT(std::abs(G(kAccM, 1) * b.J_m - 1.0), 1e-7) << J_hub;
    EXPECT_NEAR(sys.D(kAccM) * b.J_m, 1.0, 1e-10) << J_hub;
  }
}

TEST(BeamFem, TruncatedModelKeepsTheStaticComplianceOfTheDroppedModes) {
  frf::BeamFem full = arm(20);  // undamped: damping couples kept and dropped modes
  full.d_g = 0.0;
  full.damping.zeta = 0.0;
  frf::BeamFem truncated = full;
  truncated.modes = 3;
  const frf::BeamFemModel model = frf::beam_fem_model(truncated);
  ASSERT_EQ(model.system.states(), 2 * (1 + 3));
  ASSERT_EQ(model.omega_rad_s.size(), 3);
  // Far below the dropped modes the truncated and the full response agree on every
  // displacement row, and only because of the feedthrough: without it they differ by it.
  const std::vector<double> omega = {0.1 * model.omega_rad_s(0)};
  const Eigen::MatrixXcd G_full = frf::frequency_response(frf::beam_fem_model(full).system, omega);
  const Eigen::MatrixXcd G_trunc = frf::frequency_response(model.system, omega);
  frf::StateSpace uncorrected = model.system;
  uncorrected.D.setZero();
  uncorrected.D(kAccM) = model.system.D(kAccM);
  const Eigen::MatrixXcd G_plain = frf::frequency_response(uncorrected, omega);
  for (const Index r : {Index{0}, kPosL, frf::kBeamHubRow, frf::kBeamTipDeflectionRow}) {
    const double correction = std::abs(model.system.D(r));
    EXPECT_GT(correction, 0.0) << r;
    EXPECT_LT(std::abs(G_trunc(r, 0) - G_full(r, 0)), 1e-3 * correction) << r;
    EXPECT_NEAR(std::abs(G_plain(r, 0) - G_full(r, 0)), correction, 1e-3 * correction) << r;
  }
}

// The log grid of the preset check: 400 lines in 0.5–15 Hz, ln(30)/399 = 0.85 % apart
// (the narrowest peak, ζ ≈ 0.007, is 1.3 % wide at half power).
constexpr int kBandLines = 400;
const double kBandStep = std::log(15.0 / 0.5) / (kBandLines - 1);

// Interior local minima and maxima of |G| (acc_m) on that grid [Hz].
void frf_extrema(const frf::StateSpace& sys, std::vector<double>& minima,
                 std::vector<double>& maxima) {
  const std::vector<double> omega = log_omega(0.5, 15.0, kBandLines);
  const Eigen::MatrixXcd G = frf::frequency_response(sys, omega);
  for (Index i = 1; i + 1 < G.cols(); ++i) {
    const double a = std::abs(G(kAccM, i - 1)), m = std::abs(G(kAccM, i)),
                 c = std::abs(G(kAccM, i + 1));
    if (m < a && m < c) minima.push_back(omega[static_cast<std::size_t>(i)] / kTwoPi);
    if (m > a && m > c) maxima.push_back(omega[static_cast<std::size_t>(i)] / kTwoPi);
  }
}

// The natural frequencies |λ|/2π of the system's oscillating poles in 0.5–15 Hz.
std::vector<double> poles_in_band(const frf::StateSpace& sys) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(sys.A, false);
  std::vector<double> f;
  for (Index i = 0; i < es.eigenvalues().size(); ++i) {
    const Complex l = es.eigenvalues()(i);
    const double hz = std::abs(l) / kTwoPi;
    if (l.imag() > 0.0 && hz > 0.5 && hz < 15.0) f.push_back(hz);
  }
  std::sort(f.begin(), f.end());
  return f;
}

TEST(BeamFem, PresetsHaveThePairsTheyPromiseInBand) {
  for (const auto& [name, pairs] : {std::pair<std::string, std::size_t>{"one_resonance", 1},
                                    std::pair<std::string, std::size_t>{"two_resonances", 2}}) {
    const frf::PlantModel pm =
        frf::read_plant_model(std::string(FRFKIT_DATASETS) + "/plants/beam_fem_" + name + ".json");
    EXPECT_EQ(pm.model, "beam_fem");
    EXPECT_TRUE(pm.chain.inertias.empty());
    std::vector<double> minima, maxima;
    frf_extrema(pm.system, minima, maxima);
    ASSERT_EQ(minima.size(), pairs) << name;
    ASSERT_EQ(maxima.size(), pairs) << name;
    for (std::size_t i = 0; i < pairs; ++i) {
      EXPECT_LT(minima[i], maxima[i]) << name << " pair " << i;  // interlacing
      if (i + 1 < pairs) {
        EXPECT_LT(maxima[i], minima[i + 1]) << name << " pair " << i;
      }
    }
    // Each peak is a lightly damped pole of the model: within a grid step (the peak of a
    // mode with ζ ≈ 0.03 lies ζ² ≈ 1e-3 below |λ|, inside the 8.5e-3 step).
    const std::vector<double> poles = poles_in_band(pm.system);
    ASSERT_EQ(poles.size(), pairs) << name;
    for (std::size_t i = 0; i < pairs; ++i) {
      EXPECT_LT(std::abs(std::log(maxima[i] / poles[i])), kBandStep) << name << " pair " << i;
    }
  }
}

std::string beam_text(const std::string& parameters) {
  return "{\n  \"format\": \"frfkit.model/1\",\n  \"model\": \"beam_fem\",\n  \"parameters\": {\n" +
         parameters + "\n  }\n}\n";
}

// Valid parameters, one per line (lines 5…16 of beam_text), with `key` replaced by `line`.
std::string beam_with(const std::string& key, const std::string& line) {
  const std::vector<std::pair<std::string, std::string>> lines = {
      {"J_m", "\"J_m\": 0.006,"},
      {"k_g", "\"k_g\": 30,"},
      {"d_g", "\"d_g\": 0.02,"},
      {"gear_ratio", "\"gear_ratio\": 5,"},
      {"J_hub", "\"J_hub\": 0.05,"},
      {"length_m", "\"length_m\": 0.8,"},
      {"EI", "\"EI\": 14.9,"},
      {"mass_per_length", "\"mass_per_length\": 0.432,"},
      {"elements", "\"elements\": 20,"},
      {"tip_mass", "\"tip_mass\": 0.2,"},
      {"tip_inertia", "\"tip_inertia\": 1e-4,"},
      {"damping", "\"damping\": {\"type\": \"modal\", \"zeta\": 0.01}"}};
  std::string p;
  for (const auto& [k, l] : lines) p += (p.empty() ? "" : "\n") + (k == key ? line : l);
  return beam_text(p);
}

std::string error_of(const std::string& text) {
  try {
    frf::parse_plant_model(text, "b.json");
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(BeamFemModelFile, ReadsEveryParameter) {
  const frf::PlantModel pm = frf::parse_plant_model(beam_with("damping",
                                                              "\"damping\": {\"type\": \"modal\", "
                                                              "\"zeta\": 0.01}, \"modes\": 4"),
                                                    "b.json");
  EXPECT_EQ(pm.model, "beam_fem");
  frf::BeamFem b = arm(20);
  b.modes = 4;
  EXPECT_DOUBLE_EQ(pm.total_inertia, b.total_inertia());
  const frf::StateSpace expected = frf::beam_fem_state_space(b);
  EXPECT_EQ(pm.system.A, expected.A);
  EXPECT_EQ(pm.system.C, expected.C);
  EXPECT_EQ(pm.system.D, expected.D);
}

TEST(BeamFemModelFile, BadParametersNameTheKeyAndTheLine) {
  EXPECT_EQ(error_of(beam_with("length_m", "\"length_m\": 0,")),
            "b.json:10: parameters.length_m: must be positive, got 0");
  EXPECT_EQ(error_of(beam_with("EI", "\"EI\": -14.9,")),
            "b.json:11: parameters.EI: must be positive, got -14.9");
  EXPECT_EQ(error_of(beam_with("mass_per_length", "\"mass_per_length\": 0,")),
            "b.json:12: parameters.mass_per_length: must be positive, got 0");
  EXPECT_EQ(error_of(beam_with("elements", "\"elements\": 0,")),
            "b.json:13: parameters.elements: must be positive, got 0");
  EXPECT_EQ(error_of(beam_with("gear_ratio", "\"gear_ratio\": 0.5,")),
            "b.json:8: parameters.gear_ratio: must be at least 1, got 0.5");
  EXPECT_EQ(error_of(beam_with("tip_mass", "")), "b.json:4: parameters.tip_mass: missing");
  EXPECT_EQ(error_of(beam_with("damping", "\"damping\": {\"type\": \"viscous\"}")),
            "b.json:16: parameters.damping.type: must be \"modal\" or \"rayleigh\", got "
            "\"viscous\"");
  EXPECT_EQ(error_of(beam_with("damping",
                               "\"damping\": {\"type\": \"rayleigh\", \"alpha\": 1,\n"
                               "\"beta\": -2}")),
            "b.json:17: parameters.damping.beta: must not be negative, got -2");
  EXPECT_EQ(error_of(beam_with("damping", "\"damping\": {\"type\": \"modal\"}")),
            "b.json:16: parameters.damping.zeta: missing");
}

TEST(BeamFemModelFile, TruncationBeyondTheModelsModesIsRejected) {
  EXPECT_EQ(error_of(beam_with("damping",
                               "\"damping\": {\"type\": \"modal\", \"zeta\": 0.01},\n"
                               "\"modes\": 42")),
            "b.json:17: parameters.modes: must be a whole number from 1 to 41 (the flexible "
            "modes of 20 elements), got 42");
}

class BeamFemCli : public frfkit::test::CliTest {};

TEST_F(BeamFemCli, SimulatesAPresetAndRejectsABadBeam) {
  const frfkit::test::CliRun ok =
      run("simulate --plant " + std::string(FRFKIT_DATASETS) +
          "/plants/beam_fem_two_resonances.json --duration 2 -o " + path("log.csv").string());
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(path("log.csv")));
  const std::string p = write("bad.json", beam_with("EI", "\"EI\": 0,")).string();
  expect_failure("simulate --plant " + p, 2,
                 "frfkit simulate: " + p + ":11: parameters.EI: must be positive, got 0");
}

}  // namespace
