// SPDX-License-Identifier: GPL-3.0-or-later
// Closed-loop validation (docs/MATH.md §9, §11): the exact three-mass feed-forward, the 1 kHz P–PI
// servo and the zoh-discretised Fig 2.10 plant, steps per second of a whole validate_tracking
// run (set-up included: discretisation, nominal run, feed-forward sampling) for the thesis's
// 6 s run and a 100 s run that amortises the set-up. benchmarks/compare_validate.py runs the
// same loop in numpy and prints the ratio.
#include <benchmark/benchmark.h>

#include <optional>

#include "frf/chain.hpp"
#include "match/validate.hpp"

namespace {

const match::ThreeMassParams kFig210{
    .J_m = 6e-3, .J_g = 30e-3, .J_l = 60e-3, .k_g = 5.0, .k_l = 5.0, .d_g = 30e-3, .d_l = 30e-3};

// range(0): settle_s [s] (the move takes 1.5 s).
void BM_ValidateThreeMassExact(benchmark::State& state) {
  const frf::StateSpace plant = frf::decoupled_state_space(kFig210.chain());
  const std::optional<match::InverseModel> inverse = kFig210;
  match::ffw::ValidationOptions options;
  options.trajectory.settle_s = static_cast<double>(state.range(0)) - 1.5;
  match::ffw::ValidationResult r;
  for (auto _ : state) {
    r = match::ffw::validate_tracking(plant, inverse, options);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.samples));
  state.counters["samples"] = static_cast<double>(r.samples);
  state.counters["max_angle_error_rad"] = r.max_error.angle_rad;
  state.counters["max_speed_error_rad_s"] = r.max_error.speed_rad_s;
}
BENCHMARK(BM_ValidateThreeMassExact)->Arg(6)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
