// SPDX-License-Identifier: GPL-3.0-or-later
// Simulated samples per second of LtiPlant (zoh, 1 kHz), a block of 4096 samples per
// step() call: the thesis two-mass plant (Fig 2.7) and the 15-element lumped link of
// docs/MATH.md §13 / Appendix D, modal (default) and dense, acc_m alone and all four signals;
// the finite-element link of docs/MATH.md §5 (beam_fem_two_resonances.json, 20 elements, 42
// states) in full and truncated to its first 3 flexible modes (8 states).
// Targets on one core: ≥ 2e7 samples/s two-mass, ≥ 5e6 samples/s 15-element chain.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "frf/beam_fem.hpp"
#include "frf/chain.hpp"
#include "frf/lti_plant.hpp"

namespace {

constexpr std::size_t kBlock = 4096;

frf::Chain two_mass() {
  return frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3});
}

frf::Chain lumped_15() {
  // Thesis Appendix D (docs/MATH.md §13): J_m, J_g, k_g, d_g, J_l, k_l, d_l.
  frf::LumpedLink link{6e-3, 30e-3, 65.0, 30e-3, 60e-3, 20.0, 30e-3};
  link.elements = 15;
  return frf::lumped_link_chain(link);
}

// The arm of datasets/plants/beam_fem_two_resonances.json; `modes` 0 keeps all 41.
frf::StateSpace beam_20(int modes) {
  frf::BeamFem b;
  b.J_m = 6e-3;
  b.k_g = 30.0;
  b.d_g = 0.02;
  b.gear_ratio = 5.0;
  b.J_hub = 0.5;
  b.length_m = 0.8;
  b.EI = 14.9;
  b.mass_per_length = 0.432;
  b.elements = 20;
  b.tip_mass = 0.2;
  b.tip_inertia = 1e-4;
  b.damping = {.type = frf::BeamDamping::Type::rayleigh, .alpha = 0.05, .beta = 5e-4};
  b.modes = modes;
  return frf::beam_fem_state_space(b);
}

// A persistent excitation (three sines), so no state decays into subnormal numbers.
std::vector<double> torque() {
  std::vector<double> u(kBlock);
  for (std::size_t k = 0; k < kBlock; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    u[k] = std::sin(2.0 * std::numbers::pi * 1.0 * t) +
           0.5 * std::sin(2.0 * std::numbers::pi * 17.0 * t) +
           0.2 * std::sin(2.0 * std::numbers::pi * 123.0 * t);
  }
  return u;
}

void run(benchmark::State& state, const frf::StateSpace& sys, bool modal, bool all_signals) {
  frf::LtiPlant plant(sys, frf::kChainOutputs,
                      {.sample_rate_hz = 1000.0, .hold = frf::Hold::zoh, .modal = modal});
  const std::vector<double> tau = torque();
  std::vector<double> pos_m(kBlock), vel_m(kBlock), acc_m(kBlock), pos_l(kBlock);
  const frf::OutputBlock out =
      all_signals ? frf::OutputBlock{.pos_m = pos_m, .vel_m = vel_m, .acc_m = acc_m, .pos_l = pos_l}
                  : frf::OutputBlock{.acc_m = acc_m};
  state.counters["modes"] = static_cast<double>(plant.modal_count());
  state.counters["dense_states"] = static_cast<double>(plant.dense_states());
  for (auto _ : state) {
    plant.step(tau, out);
    benchmark::DoNotOptimize(acc_m.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kBlock));
}

void run(benchmark::State& state, const frf::Chain& chain, bool modal, bool all_signals) {
  run(state, frf::decoupled_state_space(chain), modal, all_signals);
}

void BM_TwoMassModalAccOnly(benchmark::State& state) { run(state, two_mass(), true, false); }
void BM_TwoMassModalAllSignals(benchmark::State& state) { run(state, two_mass(), true, true); }
void BM_Lumped15ModalAccOnly(benchmark::State& state) { run(state, lumped_15(), true, false); }
void BM_Lumped15ModalAllSignals(benchmark::State& state) { run(state, lumped_15(), true, true); }
void BM_Lumped15DenseAccOnly(benchmark::State& state) { run(state, lumped_15(), false, false); }
void BM_Lumped15DenseAllSignals(benchmark::State& state) { run(state, lumped_15(), false, true); }
void BM_BeamFem20AccOnly(benchmark::State& state) { run(state, beam_20(0), true, false); }
void BM_BeamFem20AllSignals(benchmark::State& state) { run(state, beam_20(0), true, true); }
void BM_BeamFem20Modes3AccOnly(benchmark::State& state) { run(state, beam_20(3), true, false); }
void BM_BeamFem20Modes3AllSignals(benchmark::State& state) { run(state, beam_20(3), true, true); }

BENCHMARK(BM_TwoMassModalAccOnly);
BENCHMARK(BM_TwoMassModalAllSignals);
BENCHMARK(BM_Lumped15ModalAccOnly);
BENCHMARK(BM_Lumped15ModalAllSignals);
BENCHMARK(BM_Lumped15DenseAccOnly);
BENCHMARK(BM_Lumped15DenseAllSignals);
BENCHMARK(BM_BeamFem20AccOnly);
BENCHMARK(BM_BeamFem20AllSignals);
BENCHMARK(BM_BeamFem20Modes3AccOnly);
BENCHMARK(BM_BeamFem20Modes3AllSignals);

}  // namespace

BENCHMARK_MAIN();
