// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/model_file.hpp"
#include "frf/state_space.hpp"

namespace {

using Complex = std::complex<double>;
using match::FitOptions;
using match::FitResult;
using match::MatchStatus;
using match::ThreeMassParams;
using match::TwoMassParams;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

const TwoMassParams kFig27{0.006, 0.030, 5.0, 0.030};
const ThreeMassParams kFig210{0.006, 0.030, 0.060, 5.0, 5.0, 0.030, 0.030};

/// 2000 log-spaced lines 0.1–20 Hz.
std::vector<double> test_freqs(int n = 2000) {
  std::vector<double> f(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) f[static_cast<std::size_t>(i)] = 0.1 * std::pow(200.0, i / (n - 1.0));
  return f;
}

std::vector<double> omegas(const std::vector<double>& f) {
  std::vector<double> w(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) w[i] = kTwoPi * f[i];
  return w;
}

template <class Params>
frf::Frf exact_frf(const Params& p) {
  frf::Frf out;
  out.freq_hz = test_freqs();
  for (const double f : out.freq_hz) out.G.push_back(p.motor_frf({0.0, kTwoPi * f}));
  return out;
}

/// The sampled-data FRF of the plant with `hold` (docs/MATH.md §6), acc_m row, by the discretised
/// state space (frf::discretise: the matrix exponential, not partial fractions).
template <class Params>
frf::Frf sampled_frf(const Params& p, double fs, frf::Hold hold) {
  frf::Frf out;
  out.freq_hz = test_freqs();
  const auto d = frf::discretise(frf::physical_state_space(p.chain()), 1.0 / fs, hold);
  const Eigen::MatrixXcd h = frf::frequency_response(d, omegas(out.freq_hz));
  for (Eigen::Index i = 0; i < h.cols(); ++i) out.G.push_back(h(2, i));
  return out;
}

/// The FRF a speed (r = 1) or position (r = 2) sensor gives under `hold`, converted to
/// acceleration as `estimate` converts it (docs/MATH.md §6.5): (jω)^r times the sampled-data FRF
/// of the vel_m or pos_m row, and for zoh times e^{jωT/2}, by the discretised state space.
template <class Params>
frf::Frf sensor_frf(const Params& p, double fs, frf::Hold hold, int r) {
  frf::Frf out;
  out.freq_hz = test_freqs();
  const std::vector<double> w = omegas(out.freq_hz);
  const auto d = frf::discretise(frf::physical_state_space(p.chain()), 1.0 / fs, hold);
  const Eigen::MatrixXcd h = frf::frequency_response(d, w);
  for (Eigen::Index i = 0; i < h.cols(); ++i) {
    const double wi = w[static_cast<std::size_t>(i)];
    std::complex<double> g = h(2 - r, i) * std::pow(std::complex<double>(0.0, wi), r);
    if (hold == frf::Hold::zoh) g *= std::polar(1.0, 0.5 * wi / fs);
    out.G.push_back(g);
  }
  return out;
}

ThreeMassParams three_mass_of(const frf::Chain& c) {
  return {c.inertias[0],    c.inertias[1], c.inertias[2], c.stiffnesses[0],
          c.stiffnesses[1], c.dampings[0], c.dampings[1]};
}

ThreeMassParams appendix_c(int k_g) {
  return three_mass_of(frf::read_plant_model(FRFKIT_DATASETS "/plants/thesis_appendix_c_kg" +
                                             std::to_string(k_g) + ".json")
                           .chain);
}

/// |s| of the roots of Σ c_j s^j (coefficients of s⁰ first), sorted, one per complex pair.
std::vector<double> natural_frequencies(const std::vector<double>& c) {
  const auto m = static_cast<Eigen::Index>(c.size()) - 1;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    companion(0, j) = -c[static_cast<std::size_t>(m - 1 - j)] / c.back();
    if (j + 1 < m) companion(j + 1, j) = 1.0;
  }
  const Eigen::VectorXcd r = Eigen::EigenSolver<Eigen::MatrixXd>(companion).eigenvalues();
  std::vector<double> w;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (r(i).imag() > 0.0) w.push_back(std::abs(r(i)));
  }
  std::sort(w.begin(), w.end());
  return w;
}

/// The closed form (docs/MATH.md §8) from the damped zeros and poles (roots of N and D,
/// docs/MATH.md §2).
TwoMassParams damped_start(const TwoMassParams& p) {
  const double J_tot = p.total_inertia();
  const auto z = natural_frequencies({p.k_g, p.d_g, p.J_g});
  const auto q = natural_frequencies({J_tot * p.k_g, J_tot * p.d_g, p.J_m * p.J_g});
  const auto m = match::closed_form_two_mass({1.0 / J_tot, z.at(0), q.at(0)});
  EXPECT_EQ(m.status, MatchStatus::ok) << m.message;
  return m.params;
}

/// The same for three masses (docs/MATH.md §3's N and D).
ThreeMassParams damped_start(const ThreeMassParams& p) {
  const double Jt = p.total_inertia();
  const std::vector<double> n{p.k_g * p.k_l, p.d_g * p.k_l + p.d_l * p.k_g,
                              p.J_g * p.k_l + p.J_l * p.k_g + p.J_l * p.k_l + p.d_g * p.d_l,
                              p.J_g * p.d_l + p.J_l * p.d_g + p.J_l * p.d_l, p.J_g * p.J_l};
  const std::vector<double> d{
      Jt * p.k_g * p.k_l, Jt * (p.d_g * p.k_l + p.d_l * p.k_g),
      p.J_g * p.J_l * p.k_g + p.J_m * p.J_g * p.k_l + p.J_m * p.J_l * p.k_g +
          p.J_m * p.J_l * p.k_l + Jt * p.d_g * p.d_l,
      p.J_g * p.J_l * p.d_g + p.J_m * p.J_g * p.d_l + p.J_m * p.J_l * p.d_g + p.J_m * p.J_l * p.d_l,
      p.J_m * p.J_g * p.J_l};
  const auto z = natural_frequencies(n);
  const auto q = natural_frequencies(d);
  const auto m = match::closed_form_three_mass({1.0 / Jt, z.at(0), z.at(1), q.at(0), q.at(1)});
  EXPECT_EQ(m.status, MatchStatus::ok) << m.message;
  return m.params;
}

std::vector<double> values(const TwoMassParams& p) { return {p.J_m, p.J_g, p.k_g, p.d_g}; }
std::vector<double> values(const ThreeMassParams& p) {
  return {p.J_m, p.J_g, p.J_l, p.k_g, p.k_l, p.d_g, p.d_l};
}
std::vector<double> values(const FitResult& r) {
  return std::visit([](const auto& p) { return values(p); }, r.model);
}

FitResult fit(const frf::Frf& data, const TwoMassParams& start, const FitOptions& o) {
  return match::fit_two_mass(data, start, o);
}
FitResult fit(const frf::Frf& data, const ThreeMassParams& start, const FitOptions& o) {
  return match::fit_three_mass(data, start, o);
}

void expect_relative(const std::vector<double>& got, const std::vector<double>& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i] / want[i], 1.0, tol)
        << "parameter " << i << ": " << got[i] << " vs " << want[i];
  }
}

/// Ĝ = G (1 + ε), ε complex with independent N(0, σ_k²) parts; coherence γ² = w/(1 + w) with
/// w_k ∝ 1/σ_k² (docs/MATH.md §8's weight, below its cap), σ_k from `sigma` to 2·sigma along the
/// band.
frf::Frf noisy(const frf::Frf& exact, double sigma, unsigned seed, std::size_t window = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  // Complex noise averaged over `window` neighbouring lines (an estimator's smoothing, as an LPM
  // window): the same variance per line, correlated over window − 1 lags, L = window.
  std::vector<Complex> white(exact.G.size() + window - 1);
  for (Complex& e : white) e = {normal(rng), normal(rng)};
  frf::Frf out = exact;
  const auto n = static_cast<double>(exact.G.size());
  for (std::size_t i = 0; i < exact.G.size(); ++i) {
    Complex e = 0.0;
    for (std::size_t j = 0; j < window; ++j) e += white[i + j];
    e /= std::sqrt(static_cast<double>(window));
    const double s = sigma * (1.0 + static_cast<double>(i) / n);
    out.G[i] *= 1.0 + s * e;
    const double w = 100.0 * (sigma / s) * (sigma / s);
    out.coherence.push_back(w / (1.0 + w));
  }
  return out;
}

template <class Params>
void expect_exact_recovery(const Params& truth) {
  const FitResult r = fit(exact_frf(truth), damped_start(truth), {});
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  EXPECT_TRUE(r.converged);
  expect_relative(values(r), values(truth), 1e-6);
  EXPECT_LT(r.rms_log_error, 1e-8);
  EXPECT_LT(r.final_cost, r.initial_cost);
}

TEST(FitCeres, RecoversTheFig27TwoMassFromItsExactFrf) { expect_exact_recovery(kFig27); }

TEST(FitCeres, RecoversTheFig210ThreeMassFromItsExactFrf) { expect_exact_recovery(kFig210); }

TEST(FitCeres, RecoversTheAppendixCThreeMassSetsFromTheirExactFrfs) {
  for (const int k_g : {32, 45, 65}) {
    SCOPED_TRACE("k_g = " + std::to_string(k_g));
    expect_exact_recovery(appendix_c(k_g));
  }
}

/// The worst relative difference between the partial-fraction model and the state space.
template <class Params>
double worst_model_difference(const Params& p, frf::Hold hold) {
  const std::vector<double> w = omegas(test_freqs());
  const auto model = match::sampled_motor_frf(p, w, 1e-3, hold);
  const frf::Frf ref = sampled_frf(p, 1000.0, hold);
  double worst = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    worst = std::max(worst, std::abs(model[i] - ref.G[i]) / std::abs(ref.G[i]));
  }
  return worst;
}

TEST(FitZoh, PartialFractionModelEqualsTheDiscretisedStateSpace) {
  EXPECT_LT(worst_model_difference(kFig27, frf::Hold::zoh), 1e-9);
  EXPECT_LT(worst_model_difference(kFig210, frf::Hold::zoh), 1e-9);
  EXPECT_LT(worst_model_difference(appendix_c(65), frf::Hold::zoh), 1e-9);
}

// The foh model, (1 − z⁻¹)²/(T z⁻¹) Z{G/s²} with G/s²'s double pole at 0, against the triangle
// hold's matrix exponential (frf::discretise's Γ1): the same to rounding.
TEST(FitFoh, PartialFractionModelEqualsTheDiscretisedStateSpace) {
  EXPECT_LT(worst_model_difference(kFig27, frf::Hold::foh), 1e-9);
  EXPECT_LT(worst_model_difference(kFig210, frf::Hold::foh), 1e-9);
  EXPECT_LT(worst_model_difference(appendix_c(65), frf::Hold::foh), 1e-9);
}

// A speed or position sensor's converted FRF (docs/MATH.md §6.5), (jω)^r (e^{jωT/2}) times the
// hold's FRF of G/s^r, by partial fractions of G/s^{r+1} (zoh) or G/s^{r+2} (foh), against the
// matrix exponential's vel_m and pos_m rows.
TEST(FitSensor, PartialFractionModelEqualsTheDiscretisedStateSpace) {
  for (const frf::Hold hold : {frf::Hold::zoh, frf::Hold::foh}) {
    for (const int r : {1, 2}) {
      SCOPED_TRACE(std::string(frf::to_string(hold)) + " order " + std::to_string(r));
      const std::vector<double> w = omegas(test_freqs());
      for (const ThreeMassParams& p : {kFig210, appendix_c(65)}) {
        const auto model = match::sampled_motor_frf(p, w, 1e-3, hold, r);
        const frf::Frf ref = sensor_frf(p, 1000.0, hold, r);
        double worst = 0.0;
        for (std::size_t i = 0; i < w.size(); ++i) {
          worst = std::max(worst, std::abs(model[i] - ref.G[i]) / std::abs(ref.G[i]));
        }
        EXPECT_LT(worst, 1e-9);
      }
    }
  }
}

// The zoh position path as a source of bias (issue 15): its converted FRF is G (1 − (ωT)²/24 +
// …), and the continuous fit reads that as scale: on the exact FRF of Appendix C k_g = 65 over
// test_freqs, J_m +0.0068 % and k_g +0.0070 % (measured; 0.04–0.05 % on the logs of the issue
// under a 0.1–28 Hz sweep). The sensor's model recovers every parameter to 1e-6.
TEST(FitSensor, ThePositionSensorsModelRecoversTheParametersAndTheContinuousOneDoesNot) {
  const ThreeMassParams truth = appendix_c(65);
  FitOptions o;
  o.hold = frf::Hold::zoh;
  o.sample_rate_hz = 1000.0;
  o.sensor_order = 2;
  const frf::Frf data = sensor_frf(truth, 1000.0, frf::Hold::zoh, 2);
  const FitResult r = fit(data, damped_start(truth), o);
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  expect_relative(values(r), values(truth), 1e-6);
  o.continuous = true;
  const FitResult c = fit(data, damped_start(truth), o);
  ASSERT_EQ(c.status, MatchStatus::ok) << c.message;
  const auto& got = std::get<ThreeMassParams>(c.model);
  EXPECT_NEAR(got.J_m / truth.J_m - 1.0, 6.8e-5, 1e-5);
  EXPECT_NEAR(got.k_g / truth.k_g - 1.0, 7.0e-5, 1e-5);
}

template <class Params>
void expect_sampled_recovery(const Params& truth, frf::Hold hold) {
  FitOptions o;
  o.hold = hold;
  o.sample_rate_hz = 1000.0;
  const FitResult r = fit(sampled_frf(truth, 1000.0, hold), damped_start(truth), o);
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  expect_relative(values(r), values(truth), 1e-6);
}

TEST(FitZoh, HoldAwareFitRecoversTheParametersFromZohData) {
  expect_sampled_recovery(kFig27, frf::Hold::zoh);
  expect_sampled_recovery(kFig210, frf::Hold::zoh);
}

// The hold as a source of bias (issue 15): a foh log's FRF departs from G(jω) by O((ωT)²),
// most near the anti-resonances. Fitted with the continuous model, the exact foh FRF of the
// Appendix C k_g = 65 set at 1 kHz gives J_m +0.090 %, k_g +0.072 %, d_g +0.081 % (measured);
// the foh model recovers every parameter to 1e-6.
TEST(FitFoh, HoldAwareFitRecoversTheParametersFromFohData) {
  expect_sampled_recovery(kFig27, frf::Hold::foh);
  expect_sampled_recovery(kFig210, frf::Hold::foh);
  expect_sampled_recovery(appendix_c(65), frf::Hold::foh);
}

TEST(FitFoh, ContinuousFitOfFohDataIsOffByTheHoldsSecondOrderTerm) {
  const ThreeMassParams truth = appendix_c(65);
  FitOptions o;
  o.continuous = true;
  o.hold = frf::Hold::foh;
  o.sample_rate_hz = 1000.0;
  const FitResult r = fit(sampled_frf(truth, 1000.0, frf::Hold::foh), damped_start(truth), o);
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  const auto& got = std::get<ThreeMassParams>(r.model);
  EXPECT_NEAR(got.J_m / truth.J_m - 1.0, 9.0e-4, 1.0e-4);
  EXPECT_NEAR(got.k_g / truth.k_g - 1.0, 7.2e-4, 1.0e-4);
}

TEST(FitZoh, ContinuousFitOfZohDataGetsTheDampingWrongByMoreThanTenPercent) {
  const FitResult r = fit(sampled_frf(kFig27, 1000.0, frf::Hold::zoh), damped_start(kFig27), {});
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  EXPECT_GT(std::abs(std::get<TwoMassParams>(r.model).d_g / kFig27.d_g - 1.0), 0.1)
      << std::get<TwoMassParams>(r.model).d_g;
}

TEST(FitZoh, OptionsForTakesTheHoldAndSampleRateFromTheMetadata) {
  frf::Frf f = exact_frf(kFig27);
  f.set_meta("hold", "zoh");
  f.set_meta("sample_rate_hz", "1000");
  const FitOptions o = match::options_for(f);
  EXPECT_EQ(o.hold, frf::Hold::zoh);
  EXPECT_EQ(o.sample_rate_hz, 1000.0);
}

template <class Params>
void expect_nlopt_agrees(const frf::Frf& data, const Params& start) {
  const FitResult c = fit(data, start, {});
  FitOptions o;
  o.method = match::FitMethod::nlopt;
  const FitResult n = fit(data, start, o);
  ASSERT_EQ(c.status, MatchStatus::ok) << c.message;
  ASSERT_EQ(n.status, MatchStatus::ok) << n.message;
  expect_relative(values(n), values(c), 0.01);
  EXPECT_LE(n.final_cost, c.final_cost * 1.01 + 1e-20);
}

TEST(FitNlopt, AgreesWithCeresOnCleanData) {
  expect_nlopt_agrees(exact_frf(kFig27), damped_start(kFig27));
  expect_nlopt_agrees(exact_frf(kFig210), damped_start(kFig210));
}

TEST(FitNlopt, AgreesWithCeresOnNoisyData) {
  expect_nlopt_agrees(noisy(exact_frf(kFig27), 0.01, 7), damped_start(kFig27));
  expect_nlopt_agrees(noisy(exact_frf(kFig210), 0.01, 8), damped_start(kFig210));
}

/// Median reported std over seeded repeats against the observed scatter of the estimates.
template <class Params>
void expect_std_matches_scatter(const Params& truth, std::size_t window = 1) {
  constexpr int kRepeats = 40;
  const frf::Frf exact = exact_frf(truth);
  const Params start = damped_start(truth);
  const std::size_t p = values(truth).size();
  std::vector<std::vector<double>> est(p);
  std::vector<std::vector<double>> reported(p);
  for (int seed = 1; seed <= kRepeats; ++seed) {
    const FitResult r = fit(noisy(exact, 0.01, static_cast<unsigned>(seed), window), start, {});
    ASSERT_EQ(r.status, MatchStatus::ok) << "seed " << seed << ": " << r.message;
    ASSERT_EQ(r.std.size(), p);
    const std::vector<double> v = values(r);
    for (std::size_t i = 0; i < p; ++i) {
      est[i].push_back(v[i]);
      reported[i].push_back(r.std[i].second);
    }
  }
  for (std::size_t i = 0; i < p; ++i) {
    double mean = 0.0;
    for (const double v : est[i]) mean += v / kRepeats;
    double ss = 0.0;
    for (const double v : est[i]) ss += (v - mean) * (v - mean);
    const double observed = std::sqrt(ss / (kRepeats - 1));
    std::nth_element(reported[i].begin(), reported[i].begin() + kRepeats / 2, reported[i].end());
    const double ratio = reported[i][kRepeats / 2] / observed;
    EXPECT_GE(ratio, 0.67) << "parameter " << i;
    EXPECT_LE(ratio, 1.5) << "parameter " << i;
  }
}

TEST(FitStd, ReportedStdAgreesWithTheScatterOfNoisyRepeats) {
  expect_std_matches_scatter(kFig27);
  expect_std_matches_scatter(kFig210);
}

// Errors correlated over 5 neighbouring lines (L = 5, as an LPM window makes them): the
// covariance that counts every line as independent reports √5 ≈ 2.2 times too small a std
// (the ratio 0.45); the sandwich of docs/MATH.md §8.4 gives 0.76–1.17 over the 11 parameters
// (0.85–1.31 with independent lines, the test above).
TEST(FitStd, ReportedStdAgreesWithTheScatterWhenNeighbouringLinesAreCorrelated) {
  expect_std_matches_scatter(kFig27, 5);
  expect_std_matches_scatter(kFig210, 5);
}

TEST(FitStd, NamesFollowTheModelFileOrder) {
  const FitResult r = fit(exact_frf(kFig210), damped_start(kFig210), {});
  std::vector<std::string> names;
  for (const auto& [name, sd] : r.std) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"J_m", "J_g", "J_l", "k_g", "k_l", "d_g", "d_l"}));
}

TEST(FitDampingOnly, RecoversTheDampingsWithTheRestHeld) {
  FitOptions o;
  o.fit_all = false;
  TwoMassParams start = kFig27;
  start.d_g = 0.0;
  const FitResult r = fit(exact_frf(kFig27), start, o);
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  EXPECT_NEAR(std::get<TwoMassParams>(r.model).d_g / kFig27.d_g, 1.0, 1e-6);
  EXPECT_EQ(std::get<TwoMassParams>(r.model).J_m, kFig27.J_m);
  EXPECT_EQ(std::get<TwoMassParams>(r.model).k_g, kFig27.k_g);
  ASSERT_EQ(r.std.size(), 1U);
  EXPECT_EQ(r.std[0].first, "d_g");

  ThreeMassParams start3 = kFig210;
  start3.d_g = 0.01;
  start3.d_l = 0.0;
  const FitResult r3 = fit(exact_frf(kFig210), start3, o);
  ASSERT_EQ(r3.status, MatchStatus::ok) << r3.message;
  EXPECT_NEAR(std::get<ThreeMassParams>(r3.model).d_g / kFig210.d_g, 1.0, 1e-6);
  EXPECT_NEAR(std::get<ThreeMassParams>(r3.model).d_l / kFig210.d_l, 1.0, 1e-6);
  EXPECT_EQ(std::get<ThreeMassParams>(r3.model).J_l, kFig210.J_l);
}

TEST(FitExtras, RecoverADeadTimeAndMotorFriction) {
  // Friction to ground at the motor feeds −d_m φ̇_m back: G_f = G/(1 + d_m G/s); dead time
  // e^{−jωT_d}.
  constexpr double kDelay = 2e-3;
  constexpr double kFriction = 0.004;
  frf::Frf data = exact_frf(kFig27);
  for (std::size_t i = 0; i < data.G.size(); ++i) {
    const Complex s(0.0, kTwoPi * data.freq_hz[i]);
    data.G[i] = data.G[i] / (1.0 + kFriction * data.G[i] / s) * std::exp(-s * kDelay);
  }
  FitOptions o;
  o.delay = true;
  o.friction = true;
  const FitResult r = fit(data, damped_start(kFig27), o);
  ASSERT_EQ(r.status, MatchStatus::ok) << r.message;
  expect_relative(values(r), values(kFig27), 1e-6);
  EXPECT_NEAR(r.delay_s / kDelay, 1.0, 1e-6);
  EXPECT_NEAR(r.friction / kFriction, 1.0, 1e-6);
  ASSERT_EQ(r.std.size(), 6U);
  EXPECT_EQ(r.std[4].first, "delay_s");
  EXPECT_EQ(r.std[5].first, "d_m");
}

TEST(FitStatus, StoppingEarlyIsNotConvergedWithAMessage) {
  FitOptions o;
  o.max_iterations = 1;
  const FitResult r = fit(exact_frf(kFig210), damped_start(kFig210), o);
  EXPECT_EQ(r.status, MatchStatus::not_converged);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.message.empty());
}

/// A ten-line FRF at 1…10 Hz.
frf::Frf small_frf() {
  frf::Frf f;
  for (int i = 1; i <= 10; ++i) {
    f.freq_hz.push_back(i);
    f.G.push_back(kFig27.motor_frf({0.0, kTwoPi * i}));
  }
  return f;
}

std::string error_of(const frf::Frf& f, const FitOptions& o) {
  try {
    fit(f, kFig27, o);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FitInput, TooFewLinesInTheBandIsAnError) {
  FitOptions o;
  o.band_lo_hz = 2.0;
  o.band_hi_hz = 4.0;
  EXPECT_EQ(error_of(small_frf(), o),
            "frf: the band 2–4 Hz holds 3 lines with non-zero coherence, fewer than the 4 "
            "parameters fitted");
}

TEST(FitInput, NanInTheResponseIsAnError) {
  frf::Frf f = small_frf();
  f.G[4] = {std::nan(""), 0.0};
  EXPECT_EQ(error_of(f, {}), "frf: line 5 (5 Hz): the response must be finite and non-zero");
}

TEST(FitInput, BandOutsideTheFrfIsAnError) {
  FitOptions o;
  o.band_lo_hz = 0.5;
  o.band_hi_hz = 30.0;
  EXPECT_EQ(error_of(small_frf(), o), "--band: 0.5:30 Hz is outside the FRF's 1–10 Hz");
}

TEST(FitInput, ZohWithoutASampleRateIsAnError) {
  FitOptions o;
  o.hold = frf::Hold::zoh;
  EXPECT_EQ(error_of(small_frf(), o), "--fs: a zoh hold needs a positive sample rate, got 0");
}

TEST(FitMethodNames, RoundTrip) {
  for (const auto m : {match::FitMethod::ceres, match::FitMethod::nlopt}) {
    EXPECT_EQ(match::fit_method_from_string(match::to_string(m)), m);
  }
  EXPECT_FALSE(match::fit_method_from_string("lbfgs"));
}

}  // namespace
