// SPDX-License-Identifier: GPL-3.0-or-later
// 1000 identify runs on in-memory FRFs: match::match_frf (features, closed form, Ceres fit;
// docs/MATH.md §7–§8), the library call behind `frfkit identify` once the FRF is estimated, on 1
// and 2 threads. The FRFs are what a 60 s chirp 0.1–20 Hz gives (lines 1/60 Hz apart, 1194 of
// them): half the Fig 2.7 two-mass plant matched as two_mass, half the Fig 2.10 three-mass
// plant matched as three_mass (docs/MATH.md §13), each with its own 1 % complex noise. Wall time
// (UseRealTime) of the whole batch; the threads take the next item from a shared counter.
#include <benchmark/benchmark.h>

#include <atomic>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "frf/frf.hpp"
#include "match/params.hpp"
#include "match/pipeline.hpp"

namespace {

constexpr std::size_t kItems = 1000;

struct Item {
  frf::Frf frf;
  match::MatchOptions options;
};

std::vector<Item> make_items() {
  const match::TwoMassParams two{0.006, 0.030, 5.0, 0.030};
  const match::ThreeMassParams three{0.006, 0.030, 0.060, 5.0, 5.0, 0.030, 0.030};
  std::vector<Item> items(kItems);
  std::mt19937_64 rng(20261214);
  std::normal_distribution<double> noise(0.0, 0.01 / std::numbers::sqrt2);
  for (std::size_t n = 0; n < kItems; ++n) {
    Item& item = items[n];
    const bool three_mass = n % 2 == 1;
    item.options.model = three_mass ? match::ModelType::three_mass : match::ModelType::two_mass;
    for (int k = 6; k <= 1200; ++k) {  // 0.1 … 20 Hz in steps of 1/60 Hz
      const double hz = k / 60.0;
      const std::complex<double> s(0.0, 2.0 * std::numbers::pi * hz);
      const std::complex<double> g = three_mass ? three.motor_frf(s) : two.motor_frf(s);
      item.frf.freq_hz.push_back(hz);
      const double re = noise(rng);
      const double im = noise(rng);
      item.frf.G.push_back(g * (1.0 + std::complex<double>(re, im)));
    }
  }
  return items;
}

const std::vector<Item>& items() {
  static const std::vector<Item> all = make_items();
  return all;
}

/// Runs every item once on `threads` threads; returns how many matched with status ok.
std::size_t run_all(unsigned threads) {
  const std::vector<Item>& all = items();
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> ok{0};
  const auto worker = [&] {
    for (std::size_t i = next++; i < all.size(); i = next++) {
      const match::MatchOutcome out = match::match_frf(all[i].frf, all[i].options);
      if (out.status == match::MatchStatus::ok) ++ok;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return ok;
}

void BM_Identify1000(benchmark::State& state) {
  const auto threads = static_cast<unsigned>(state.range(0));
  items();  // setup outside the timed loop
  std::size_t ok = 0;
  for (auto _ : state) ok = run_all(threads);
  if (ok != kItems) state.SkipWithError("not every identify run returned ok");
  state.counters["ok"] = static_cast<double>(ok);
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(kItems),
                                                    benchmark::Counter::kIsIterationInvariantRate);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kItems));
}
BENCHMARK(BM_Identify1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
