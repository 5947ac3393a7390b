// SPDX-License-Identifier: GPL-3.0-or-later
// LtiPlant: the simulated steady state against the exact sampled-data FRF (docs/MATH.md §6),
// modal against dense realisation, block independence, reset, and the first samples of
// the docs/FORMATS.md §1 alignment.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "frf/chain.hpp"
#include "frf/lti_plant.hpp"
#include "frf/state_space.hpp"
#include "thesis_chains.hpp"

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFs = 1000.0;
constexpr Eigen::Index kAccM = 2;  // row of the chain state spaces

frf::Chain fig_2_7() { return frf::two_mass_chain(frfkit::test::kFig2_7); }
frf::Chain fig_2_10() { return frf::three_mass_chain(frfkit::test::kFig2_10); }

// Thesis multi-mass parameters (docs/MATH.md §14, Appendix D).
frf::Chain thesis_lumped(int elements, double d_l = 30e-3) {
  frf::LumpedLink link;
  link.J_m = 6e-3;
  link.J_g = 30e-3;
  link.d_g = 30e-3;
  link.k_g = 65.0;
  link.J_l = 60e-3;
  link.d_l = d_l;
  link.k_l = 20.0;
  link.elements = elements;
  return frf::lumped_link_chain(link);
}

frf::LtiPlant make_plant(const frf::Chain& chain, frf::Hold hold, bool modal = true) {
  return frf::LtiPlant(frf::decoupled_state_space(chain), frf::kChainOutputs,
                       {.sample_rate_hz = kFs, .hold = hold, .modal = modal});
}

// The non-zero eigenvalues of the physical A (the rigid-body pair sits within √ε ‖A‖ of 0,
// far below 1 rad/s; every elastic eigenvalue of these chains is above 5 rad/s).
std::vector<Complex> elastic_eigenvalues(const frf::Chain& chain) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(frf::physical_state_space(chain).A, false);
  std::vector<Complex> l;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    if (std::abs(es.eigenvalues()(i)) > 1.0) l.push_back(es.eigenvalues()(i));
  }
  return l;
}

// The slowest decay rate σ = min |Re λ| of the elastic modes [1/s].
double slowest_decay_rate(const frf::Chain& chain) {
  double sigma = 1e300;
  for (const Complex l : elastic_eigenvalues(chain)) sigma = std::min(sigma, -l.real());
  return sigma;
}

// Drives the plant from rest with u_k = sin(ω k T) = Im(e^{jω t_k}) for 25/σ seconds (the
// elastic transients fall by e^{−25} ≈ 1.4e-11, below 1e-9), then fits a sin + b cos to
// acc_m over at least 3 whole periods and 1 s. In steady state the output is
// Im(G e^{jω t_k}) = Re(G) sin(ω t_k) + Im(G) cos(ω t_k), so G = a + j b.
Complex simulated_gain(frf::LtiPlant& plant, double sigma, double f_hz) {
  const double T = 1.0 / plant.sample_rate_hz();
  const double w = kTwoPi * f_hz;
  const double periods = std::max(3.0, std::ceil(f_hz));
  const auto n_fit = static_cast<std::size_t>(std::llround(periods / (f_hz * T)));
  const auto n_settle = static_cast<std::size_t>(std::ceil(25.0 / sigma / T));
  const std::size_t n = n_settle + n_fit;
  std::vector<double> tau(n), acc(n);
  for (std::size_t k = 0; k < n; ++k) tau[k] = std::sin(w * static_cast<double>(k) * T);
  plant.reset();
  plant.step(tau, {.acc_m = acc});
  Eigen::MatrixXd X(static_cast<Eigen::Index>(n_fit), 2);
  Eigen::VectorXd y(static_cast<Eigen::Index>(n_fit));
  for (std::size_t i = 0; i < n_fit; ++i) {
    const double t = static_cast<double>(n_settle + i) * T;
    X(static_cast<Eigen::Index>(i), 0) = std::sin(w * t);
    X(static_cast<Eigen::Index>(i), 1) = std::cos(w * t);
    y(static_cast<Eigen::Index>(i)) = acc[n_settle + i];
  }
  const Eigen::Vector2d ab = X.colPivHouseholderQr().solve(y);
  return {ab(0), ab(1)};
}

// The exact sampled-data FRF of the acc_m row (docs/MATH.md §6), from the physical state space.
Complex sampled_data_gain(const frf::Chain& chain, frf::Hold hold, double f_hz) {
  const std::vector<double> omega = {kTwoPi * f_hz};
  const frf::DiscreteStateSpace d =
      frf::discretise(frf::physical_state_space(chain), 1.0 / kFs, hold);
  return frf::frequency_response(d, omega)(kAccM, 0);
}

void expect_steady_state_matches_sampled_data_frf(const frf::Chain& chain) {
  const double sigma = slowest_decay_rate(chain);
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    frf::LtiPlant plant = make_plant(chain, hold);
    for (const double f : {0.5, 2.0, 5.0, 13.0, 40.0}) {
      const Complex sim = simulated_gain(plant, sigma, f);
      const Complex want = sampled_data_gain(chain, hold, f);
      EXPECT_LE(std::abs(sim - want), 1e-6 * std::abs(want))
          << frf::to_string(hold) << ", f " << f << " Hz: " << sim << " vs " << want;
    }
  }
}

// Continuous G(jω) of Fig 2.7 (docs/MATH.md §2).
Complex fig_2_7_acc(double f_hz) {
  const double J_m = 6e-3, J_g = 30e-3, k_g = 5.0, d_g = 30e-3;
  const Complex s(0.0, kTwoPi * f_hz);
  return (J_g * s * s + d_g * s + k_g) /
         (J_m * J_g * s * s + (J_m + J_g) * d_g * s + (J_m + J_g) * k_g);
}

// A sine whose frequency rises linearly from 0.1 Hz to 100 Hz over 20 s.
std::vector<double> chirp(double fs_hz) {
  const double duration = 20.0, f0 = 0.1, f1 = 100.0;
  const auto n = static_cast<std::size_t>(duration * fs_hz);
  std::vector<double> u(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs_hz;
    u[k] = std::sin(kTwoPi * (f0 * t + 0.5 * (f1 - f0) / duration * t * t));
  }
  return u;
}

struct Outputs {
  std::vector<double> pos_m, vel_m, acc_m, pos_l;
  explicit Outputs(std::size_t n) : pos_m(n), vel_m(n), acc_m(n), pos_l(n) {}
  frf::OutputBlock block(std::size_t begin, std::size_t count) {
    return {.pos_m = std::span(pos_m).subspan(begin, count),
            .vel_m = std::span(vel_m).subspan(begin, count),
            .acc_m = std::span(acc_m).subspan(begin, count),
            .pos_l = std::span(pos_l).subspan(begin, count)};
  }
  std::vector<const std::vector<double>*> all() const { return {&pos_m, &vel_m, &acc_m, &pos_l}; }
};

Outputs run(frf::LtiPlant& plant, const std::vector<double>& tau, std::size_t block_size) {
  Outputs out(tau.size());
  for (std::size_t b = 0; b < tau.size(); b += block_size) {
    const std::size_t count = std::min(block_size, tau.size() - b);
    plant.step(std::span(tau).subspan(b, count), out.block(b, count));
  }
  return out;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

TEST(LtiPlant, TwoMassSteadyStateSinusoidMatchesTheSampledDataFrf) {
  expect_steady_state_matches_sampled_data_frf(fig_2_7());
}

TEST(LtiPlant, ThreeMassSteadyStateSinusoidMatchesTheSampledDataFrf) {
  expect_steady_state_matches_sampled_data_frf(fig_2_10());
}

TEST(LtiPlant, FiveElementLumpedLinkSteadyStateSinusoidMatchesTheSampledDataFrf) {
  expect_steady_state_matches_sampled_data_frf(thesis_lumped(5));
}

// docs/MATH.md §6 on Fig 2.7 at 1 kHz: the simulated zoh response is 2 % off G(jω) at 1 Hz and
// 1.6 % at 5 Hz; the foh response 2e-5 at 1 Hz and 8.5e-5 at 5 Hz (docs/MATH.md says 9e-5; the
// value is 8.496e-5, see Hold.SampledDataFrfEqualsTheAliasedContinuousResponseThroughTheHold).
TEST(LtiPlant, SimulatedHoldResponseDiffersFromContinuousAsMath6States) {
  const double sigma = slowest_decay_rate(fig_2_7());
  frf::LtiPlant zoh = make_plant(fig_2_7(), frf::Hold::zoh);
  frf::LtiPlant foh = make_plant(fig_2_7(), frf::Hold::foh);
  auto error = [&](frf::LtiPlant& p, double f) {
    return std::abs(simulated_gain(p, sigma, f) - fig_2_7_acc(f)) / std::abs(fig_2_7_acc(f));
  };
  EXPECT_NEAR(error(zoh, 1.0), 0.02, 0.005);
  EXPECT_NEAR(error(zoh, 5.0), 0.016, 0.0005);
  EXPECT_NEAR(error(foh, 1.0), 2e-5, 0.5e-5);
  EXPECT_NEAR(error(foh, 5.0), 8.5e-5, 0.05e-5);
}

TEST(LtiPlant, ModalAndDenseRealisationsGiveTheSameOutputsOnAChirp) {
  const std::vector<double> tau = chirp(kFs);
  const std::vector<std::pair<const char*, frf::Chain>> chains = {
      {"two-mass", fig_2_7()}, {"three-mass", fig_2_10()}, {"15-element", thesis_lumped(15)}};
  for (const auto& [name, chain] : chains) {
    for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
      frf::LtiPlant modal = make_plant(chain, hold, true);
      frf::LtiPlant dense = make_plant(chain, hold, false);
      ASSERT_GT(modal.modal_count(), 0u);
      ASSERT_EQ(dense.modal_count(), 0u);
      const Outputs a = run(modal, tau, tau.size());
      const Outputs b = run(dense, tau, tau.size());
      const auto sa = a.all(), sb = b.all();
      for (std::size_t s = 0; s < sa.size(); ++s) {
        double worst = 0.0;
        for (std::size_t k = 0; k < tau.size(); ++k) {
          worst = std::max(worst, std::abs((*sa[s])[k] - (*sb[s])[k]));
        }
        EXPECT_LE(worst, 1e-9 * rms(*sb[s]))
            << name << ", " << frf::to_string(hold) << ", " << frf::to_string(frf::kAllSignals[s]);
      }
    }
  }
}

TEST(LtiPlant, BlockSizeDoesNotChangeTheOutput) {
  const std::vector<double> tau = chirp(kFs);
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    frf::LtiPlant whole = make_plant(thesis_lumped(15), hold);
    const Outputs reference = run(whole, tau, tau.size());
    for (const std::size_t block : {std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
      frf::LtiPlant plant = make_plant(thesis_lumped(15), hold);
      const Outputs out = run(plant, tau, block);
      EXPECT_EQ(out.pos_m, reference.pos_m) << frf::to_string(hold) << ", block " << block;
      EXPECT_EQ(out.vel_m, reference.vel_m) << frf::to_string(hold) << ", block " << block;
      EXPECT_EQ(out.acc_m, reference.acc_m) << frf::to_string(hold) << ", block " << block;
      EXPECT_EQ(out.pos_l, reference.pos_l) << frf::to_string(hold) << ", block " << block;
    }
  }
}

TEST(LtiPlant, ResetRestoresRest) {
  const std::vector<double> tau = chirp(kFs);
  const std::vector<double> head(tau.begin(), tau.begin() + 3000);
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    frf::LtiPlant fresh = make_plant(fig_2_10(), hold);
    const Outputs reference = run(fresh, head, head.size());
    frf::LtiPlant plant = make_plant(fig_2_10(), hold);
    run(plant, tau, tau.size());
    plant.reset();
    const Outputs out = run(plant, head, head.size());
    EXPECT_EQ(out.pos_m, reference.pos_m) << frf::to_string(hold);
    EXPECT_EQ(out.vel_m, reference.vel_m) << frf::to_string(hold);
    EXPECT_EQ(out.acc_m, reference.acc_m) << frf::to_string(hold);
    EXPECT_EQ(out.pos_l, reference.pos_l) << frf::to_string(hold);
  }
}

// With light link damping (d_l = 3e-3) all 16 elastic modes of the 15-element chain are
// underdamped: 16 complex modes, and the rigid-body double integrator as 2 dense states.
TEST(LtiPlant, FifteenElementChainRealisesAsSixteenComplexModesAndTwoDenseStates) {
  const frf::Chain chain = thesis_lumped(15, 3e-3);
  const std::vector<Complex> l = elastic_eigenvalues(chain);
  ASSERT_EQ(l.size(), 32u);
  ASSERT_TRUE(std::all_of(l.begin(), l.end(), [](Complex x) { return x.imag() != 0.0; }));
  const frf::LtiPlant plant = make_plant(chain, frf::Hold::zoh);
  EXPECT_EQ(plant.modal_count(), 16u);
  EXPECT_EQ(plant.dense_states(), 2u);
}

// With the thesis damping (d_l = 30e-3) the two stiffest link modes of the 15-element chain
// are overdamped (ζ > 1: element inertias down to J_l/1240 on springs of 300 N·m/rad and
// dampers of 0.45 N·m·s/rad); each is two real eigenvalues and so two modes: 14 + 4 = 18.
TEST(LtiPlant, OverdampedModesOfTheThesisFifteenElementChainAreTwoRealModesEach) {
  const frf::Chain chain = thesis_lumped(15);
  const std::vector<Complex> l = elastic_eigenvalues(chain);
  ASSERT_EQ(l.size(), 32u);
  const auto real = static_cast<std::size_t>(
      std::count_if(l.begin(), l.end(), [](Complex x) { return x.imag() == 0.0; }));
  ASSERT_EQ(real, 4u);
  const frf::LtiPlant plant = make_plant(chain, frf::Hold::zoh);
  EXPECT_EQ(plant.modal_count(), (l.size() - real) / 2 + real);
  EXPECT_EQ(plant.dense_states(), 2u);
}

TEST(LtiPlant, AskingForASignalThePlantLacksThrowsLogicError) {
  frf::StateSpace ss = frf::decoupled_state_space(fig_2_7());
  ss.C = Eigen::MatrixXd(ss.C.row(kAccM));
  ss.D = Eigen::VectorXd::Constant(1, ss.D(kAccM));
  const frf::Signal rows[] = {frf::Signal::acc_m};
  frf::LtiPlant plant(ss, rows, {.sample_rate_hz = kFs});
  std::vector<double> tau(4, 1.0), acc(4), pos(4);
  EXPECT_NO_THROW(plant.step(tau, {.acc_m = acc}));
  try {
    plant.step(tau, {.pos_m = pos, .acc_m = acc});
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("pos_m"), std::string::npos) << e.what();
  }
}

// docs/FORMATS.md §1: sample 0 is at t_0 from rest, so its outputs are C·0 + D tau[0]:
// acc_m[0] = tau[0] / J_m (D = 1/J_m) and the motor angle and speed are exactly 0.
TEST(LtiPlant, FirstSampleFromRestIsTheDirectFeedthroughOnly) {
  const double J_m = 6e-3;
  const std::vector<double> tau = {0.7, -0.2, 0.4};
  for (const bool modal : {true, false}) {
    frf::LtiPlant plant(frf::decoupled_state_space(fig_2_7()), frf::kChainOutputs,
                        {.sample_rate_hz = kFs, .hold = frf::Hold::zoh, .modal = modal});
    const Outputs out = run(plant, tau, tau.size());
    EXPECT_EQ(out.acc_m[0], (1.0 / J_m) * tau[0]) << "modal " << modal;
    EXPECT_EQ(out.pos_m[0], 0.0) << "modal " << modal;
    EXPECT_EQ(out.vel_m[0], 0.0) << "modal " << modal;
    EXPECT_EQ(out.pos_l[0], 0.0) << "modal " << modal;
  }
}

// Sample 1 under zoh: the torque tau[0] held over [0, T) moves the motor by Γ0 = ∫_0^T e^{Aσ}B
// dσ; to second order in T, vel_m[1] = T tau[0] / J_m and pos_m[1] = T² tau[0] / (2 J_m).
TEST(LtiPlant, SecondSampleUnderZohFollowsTheHeldFirstTorque) {
  const double J_m = 6e-3, T = 1.0 / kFs;
  const std::vector<double> tau = {0.7, 0.0};
  frf::LtiPlant plant = make_plant(fig_2_7(), frf::Hold::zoh);
  const Outputs out = run(plant, tau, tau.size());
  // The gearbox damper corrects these by O(d_g T (1/J_m + 1/J_g)) = 6e-3 relative, the
  // spring by O(k_g T² / J_m) ≈ 1e-3.
  EXPECT_NEAR(out.vel_m[1], T * tau[0] / J_m, 1e-2 * T * tau[0] / J_m);
  EXPECT_NEAR(out.pos_m[1], T * T * tau[0] / (2.0 * J_m), 1e-2 * T * T * tau[0] / (2.0 * J_m));
}
