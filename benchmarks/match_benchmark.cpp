// SPDX-License-Identifier: GPL-3.0-or-later
// Matching: the closed forms (docs/MATH.md §8) and the full-FRF fits (Ceres, NLopt) of a
// three-mass model to a 2000-line FRF. benchmarks/compare_match.py runs the same fit with
// scipy.optimize.least_squares from the start reported in the counters.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "match/closed_form.hpp"
#include "match/fit.hpp"

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kLines = 2000;

const match::ThreeMassParams kFig210{0.006, 0.030, 0.060, 5.0, 5.0, 0.030, 0.030};

/// Fig 2.10's exact FRF on 2000 log-spaced lines 0.1–20 Hz, times a deterministic 1 %
/// perturbation 1 + 0.01 (sin 37k + j cos 53k) so that the fit has a non-zero final cost
/// (compare_match.py builds the same data).
const frf::Frf& data() {
  static const frf::Frf frf = [] {
    frf::Frf f;
    for (int k = 0; k < kLines; ++k) {
      const double hz = 0.1 * std::pow(200.0, k / (kLines - 1.0));
      f.freq_hz.push_back(hz);
      const std::complex<double> e(0.01 * std::sin(37.0 * k), 0.01 * std::cos(53.0 * k));
      f.G.push_back(kFig210.motor_frf({0.0, kTwoPi * hz}) * (1.0 + e));
    }
    return f;
  }();
  return frf;
}

/// The pipeline's start: features (docs/MATH.md §7) then the three-mass closed form (docs/MATH.md
/// §8).
const match::ThreeMassParams& start() {
  static const match::ThreeMassParams p = [] {
    const match::ThreeMassMatch m = match::match_three_mass(frf::extract_features(data(), {}));
    if (m.status != match::MatchStatus::ok) throw std::runtime_error(m.message);
    return m.params;
  }();
  return p;
}

void report(benchmark::State& state, const match::FitResult& r) {
  if (r.status != match::MatchStatus::ok) state.SkipWithError(r.message.c_str());
  const match::ThreeMassParams& s = start();
  const std::vector<std::pair<const char*, double>> start_values{
      {"start_J_m", s.J_m}, {"start_J_g", s.J_g}, {"start_J_l", s.J_l}, {"start_k_g", s.k_g},
      {"start_k_l", s.k_l}, {"start_d_g", s.d_g}, {"start_d_l", s.d_l}};
  for (const auto& [name, v] : start_values) state.counters[name] = v;
  state.counters["final_cost"] = r.final_cost;
  state.counters["fit_iterations"] = r.iterations;
  state.counters["lines"] = kLines;
}

void BM_CeresThreeMassFit(benchmark::State& state) {
  const match::FitOptions options;
  const match::ThreeMassParams& s = start();  // setup outside the timed loop
  match::FitResult r;
  for (auto _ : state) {
    r = match::fit_three_mass(data(), s, options);
    // An int: on a double, GCC garbles DoNotOptimize's "+m,r" (google/benchmark#903).
    benchmark::DoNotOptimize(r.iterations);
  }
  report(state, r);
}
BENCHMARK(BM_CeresThreeMassFit)->Unit(benchmark::kMillisecond);

void BM_CeresThreeMassFitZoh(benchmark::State& state) {
  match::FitOptions options;
  options.hold = frf::Hold::zoh;
  options.sample_rate_hz = 1000.0;
  const match::ThreeMassParams& s = start();  // setup outside the timed loop
  match::FitResult r;
  for (auto _ : state) {
    r = match::fit_three_mass(data(), s, options);
    // An int: on a double, GCC garbles DoNotOptimize's "+m,r" (google/benchmark#903).
    benchmark::DoNotOptimize(r.iterations);
  }
  report(state, r);
}
BENCHMARK(BM_CeresThreeMassFitZoh)->Unit(benchmark::kMillisecond);

void BM_NloptThreeMassFit(benchmark::State& state) {
  match::FitOptions options;
  options.method = match::FitMethod::nlopt;
  const match::ThreeMassParams& s = start();  // setup outside the timed loop
  match::FitResult r;
  for (auto _ : state) {
    r = match::fit_three_mass(data(), s, options);
    // An int: on a double, GCC garbles DoNotOptimize's "+m,r" (google/benchmark#903).
    benchmark::DoNotOptimize(r.iterations);
  }
  report(state, r);
}
BENCHMARK(BM_NloptThreeMassFit)->Unit(benchmark::kMillisecond);

void BM_ClosedFormTwoMass(benchmark::State& state) {
  const std::array<double, 3> in{27.78, 12.91, 31.62};  // Fig 2.7's DC gain and pair
  if (match::closed_form_two_mass({in[0], in[1], in[2]}).status != match::MatchStatus::ok) {
    state.SkipWithError("no two-mass solution");
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(in.data());
    const match::TwoMassMatch m = match::closed_form_two_mass({in[0], in[1], in[2]});
    benchmark::DoNotOptimize(m.params.J_m);
  }
}
BENCHMARK(BM_ClosedFormTwoMass);

void BM_ClosedFormThreeMass(benchmark::State& state) {
  const std::array<double, 5> in{1.0 / 0.096, 6.0446, 19.497, 14.650, 32.177};  // Fig 2.10
  if (match::closed_form_three_mass({in[0], in[1], in[2], in[3], in[4]}).status !=
      match::MatchStatus::ok) {
    state.SkipWithError("no three-mass solution");
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(in.data());
    const match::ThreeMassMatch m =
        match::closed_form_three_mass({in[0], in[1], in[2], in[3], in[4]});
    benchmark::DoNotOptimize(m.params.J_m);
  }
}
BENCHMARK(BM_ClosedFormThreeMass);

}  // namespace

BENCHMARK_MAIN();
