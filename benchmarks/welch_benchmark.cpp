// SPDX-License-Identifier: GPL-3.0-or-later
// The Welch estimator (WelchSpectra + add_record + estimate_frf H1, mean detrend, Hann) on
// 1e7 in-memory samples of two channels, nperseg 8192, 50 % overlap, beside the bare FFTW
// real-to-complex transforms of the same segments (the same count: two per segment), planned
// as the estimator plans them (FFTW_ESTIMATE) and, for reference, with FFTW_MEASURE. Target: the
// estimator within 1.5× of the bare transforms. After the run the ratio is printed on stderr
// (stdout stays the chosen format, so
// --benchmark_format=json gives clean JSON for benchmarks/compare_welch.py).
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "frf/welch.hpp"

namespace {

constexpr std::size_t kSamples = 10'000'000;
constexpr std::size_t kSegment = 8192;
constexpr std::size_t kStep = kSegment / 2;
constexpr double kFs = 1000.0;

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuffer = std::unique_ptr<double[], FftwFree>;

/// The two channels, FFTW-aligned so that the bare benchmark can transform segments in place.
/// The same closed form as benchmarks/compare_welch.py.
struct Data {
  RealBuffer u{fftw_alloc_real(kSamples)};
  RealBuffer y{fftw_alloc_real(kSamples)};
  Data() {
    for (std::size_t i = 0; i < kSamples; ++i) {
      const auto k = static_cast<double>(i);
      double p = k * 0.6180339887498949;
      p = p - std::floor(p) - 0.5;
      u[i] = std::sin(0.01 * k + 1e-8 * k * k) + p;
      y[i] = 0.5 * u[i] + std::cos(0.37 * k);
    }
  }
};

const Data& data() {
  static const Data d;
  return d;
}

std::size_t segments() { return (kSamples - kSegment) / kStep + 1; }

/// Seconds per iteration of the last (final) run of each benchmark, for the ratio.
std::map<std::string, double>& seconds_per_iteration() {
  static std::map<std::string, double> m;
  return m;
}

void BM_WelchEstimatorH1(benchmark::State& state) {
  const Data& d = data();
  const std::span<const double> u(d.u.get(), kSamples);
  const std::span<const double> y(d.y.get(), kSamples);
  const frf::WelchOptions options{.segment_samples = kSegment, .overlap = 0.5};
  std::size_t lines = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    frf::WelchSpectra s(kFs, options, kSamples);
    s.add_record(u, y);
    const frf::Frf h = frf::estimate_frf(s, frf::Estimator::h1);
    lines = h.G.size();
    benchmark::DoNotOptimize(h.G.data());
  }
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  seconds_per_iteration()["estimator"] = dt.count() / static_cast<double>(state.iterations());
  state.counters["segments"] = static_cast<double>(segments());
  state.counters["lines"] = static_cast<double>(lines);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 2 * kSamples));
}

/// The bare transforms with a plan made with `flags`; `name` keys the ratio printed at the end.
void bare_fftw_r2c(benchmark::State& state, unsigned flags, const std::string& name) {
  const Data& d = data();
  const RealBuffer in(fftw_alloc_real(kSegment));
  auto* out = fftw_alloc_complex(kSegment / 2 + 1);
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(kSegment), in.get(), out, flags);
  const std::size_t n = segments();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (std::size_t s = 0; s < n; ++s) {
      fftw_execute_dft_r2c(plan, d.u.get() + s * kStep, out);
      fftw_execute_dft_r2c(plan, d.y.get() + s * kStep, out);
      benchmark::DoNotOptimize(out);
    }
    benchmark::ClobberMemory();
  }
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  seconds_per_iteration()[name] = dt.count() / static_cast<double>(state.iterations());
  state.counters["segments"] = static_cast<double>(n);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 2 * kSamples));
  fftw_destroy_plan(plan);
  fftw_free(out);
}

/// The estimator's own plan (FFTW_ESTIMATE, libfrf/src/welch.cpp).
void BM_BareFftwR2c(benchmark::State& state) { bare_fftw_r2c(state, FFTW_ESTIMATE, "bare"); }

/// A measured plan (FFTW_MEASURE, 0.3 s of planning at this size), the fastest FFTW offers.
void BM_BareFftwR2cMeasured(benchmark::State& state) {
  bare_fftw_r2c(state, FFTW_MEASURE, "bare_measured");
}

BENCHMARK(BM_WelchEstimatorH1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareFftwR2c)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareFftwR2cMeasured)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const auto& t = seconds_per_iteration();
  if (t.count("estimator") != 0 && t.count("bare") != 0) {
    std::fprintf(stderr, "estimator / bare r2c transforms: %.3f (target <= 1.5)\n",
                 t.at("estimator") / t.at("bare"));
  }
  if (t.count("estimator") != 0 && t.count("bare_measured") != 0) {
    std::fprintf(stderr, "estimator / bare r2c transforms, FFTW_MEASURE plan: %.3f\n",
                 t.at("estimator") / t.at("bare_measured"));
  }
  return 0;
}
