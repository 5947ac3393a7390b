// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit estimate` end to end, CSV in, FRF out, through the library calls the CLI makes
// (apps/estimate.cpp): read_log of a 1e7-row log (docs/FORMATS.md §1: t, tau_m, acc_m at 1 kHz), H1
// with a Hann window, mean detrend, nperseg 8192 and 50 % overlap (2440 segments), then write_frf
// (docs/FORMATS.md §2, atomic, synced) of the 4095 lines. As in a fresh `frfkit estimate` process,
// every iteration plans its FFT anew (FFTW_ESTIMATE; FFTW's wisdom is forgotten first). Beside it
// the parts alone: reading, planning, estimating from the columns in memory with the plan in
// FFTW's wisdom (welch_benchmark's case), writing. Wall time (UseRealTime): reading and writing
// are I/O. What the CLI adds (process start and exit) is timed by compare_estimate.py.
//
// The log is written once before the benchmarks, with write_log, from the closed form of
// benchmarks/welch_benchmark.cpp and benchmarks/compare_welch.py (tau_m = u, acc_m = y). With
// FRFKIT_ESTIMATE_LOG=PATH in the environment the log is PATH, kept after the run and written
// only if PATH does not exist yet (benchmarks/compare_estimate.py gives pandas and the CLI the
// same file that way); otherwise it goes to a temporary folder removed at the end.
#include <benchmark/benchmark.h>
#include <fftw3.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "frf/error.hpp"
#include "frf/frf.hpp"
#include "frf/time_log.hpp"
#include "frf/welch.hpp"

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kSamples = 10'000'000;
constexpr std::size_t kSegment = 8192;
constexpr double kFs = 1000.0;

/// The temporary folder (FRF output, and the log unless FRFKIT_ESTIMATE_LOG names one) and the
/// log's path; the folder is removed at exit.
struct Files {
  fs::path dir;
  fs::path log;
  Files() {
    dir = fs::temp_directory_path() / ("frfkit-estimate-benchmark-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const char* given = std::getenv("FRFKIT_ESTIMATE_LOG");
    log = given != nullptr && *given != '\0' ? fs::path(given) : dir / "log.csv";
    if (!fs::exists(log)) write();
  }
  ~Files() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Files(const Files&) = delete;
  Files& operator=(const Files&) = delete;
  Files(Files&&) = delete;
  Files& operator=(Files&&) = delete;

  fs::path frf() const { return dir / "frf.csv"; }

 private:
  void write() const {
    std::vector<double> t(kSamples);
    std::vector<double> u(kSamples);
    std::vector<double> y(kSamples);
    for (std::size_t i = 0; i < kSamples; ++i) {
      const auto k = static_cast<double>(i);
      double p = k * 0.6180339887498949;
      p = p - std::floor(p) - 0.5;
      t[i] = k / kFs;
      u[i] = std::sin(0.01 * k + 1e-8 * k * k) + p;
      y[i] = 0.5 * u[i] + std::cos(0.37 * k);
    }
    frf::TimeLog out;
    out.set_meta("sample_rate_hz", "1000");
    out.set_meta("hold", "zoh");
    out.add_column("t", std::move(t));
    out.add_column("tau_m", std::move(u));
    out.add_column("acc_m", std::move(y));
    frf::write_log(log.string(), out);
  }
};

const Files& files() {
  static const Files f;
  return f;
}

/// The sample rate as `estimate` takes it: from t, or the stated rate when they agree.
double sample_rate(const frf::TimeLog& log) {
  const std::vector<double>& t = log.column("t");
  double rate = static_cast<double>(t.size() - 1) / (t.back() - t.front());
  if (const auto stated = log.meta("sample_rate_hz")) {
    const double s = std::stod(*stated);
    if (std::abs(s - rate) <= 1e-6 * s) rate = s;
  }
  return rate;
}

frf::WelchOptions welch_options() {
  frf::WelchOptions o;
  o.segment_samples = kSegment;
  o.overlap = 0.5;
  o.window = frf::Window::hann;
  o.detrend = frf::Detrend::mean;
  return o;
}

/// H1 of the log's tau_m → acc_m with the metadata `estimate` adds.
frf::Frf estimate(const frf::TimeLog& log) {
  const double rate = sample_rate(log);
  const std::span<const double> u(log.column("tau_m"));
  const std::span<const double> y(log.column("acc_m"));
  const frf::WelchOptions o = welch_options();
  o.validate(u.size());
  frf::WelchSpectra spectra(rate, o, u.size());
  spectra.add_record(u, y);
  frf::Frf result = frf::estimate_frf(spectra, frf::Estimator::h1);
  result.set_meta("input", "tau_m");
  result.set_meta("output", "acc_m");
  result.set_meta("sample_rate_hz", frf::format_double(rate));
  result.set_meta("hold", log.meta("hold").value_or("zoh"));
  return result;
}

/// Makes the FFTW plan (FFTW_ESTIMATE) as WelchSpectra does.
void plan_fftw() { const frf::WelchSpectra warm(kFs, welch_options(), kSamples); }

void counters(benchmark::State& state, const frf::Frf& h) {
  state.counters["lines"] = static_cast<double>(h.freq_hz.size());
  state.counters["averages"] = std::stod(frf::find_meta(h.metadata, "averages").value_or("0"));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kSamples));
}

void BM_EstimateEndToEnd(benchmark::State& state) {
  const Files& f = files();
  frf::Frf h;
  for (auto _ : state) {
    fftw_forget_wisdom();
    const frf::TimeLog log = frf::read_log(f.log.string());
    h = estimate(log);
    frf::write_frf(f.frf().string(), h);
  }
  counters(state, h);
}

void BM_ReadLog(benchmark::State& state) {
  const Files& f = files();
  for (auto _ : state) {
    const frf::TimeLog log = frf::read_log(f.log.string());
    benchmark::DoNotOptimize(log.columns.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kSamples));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(fs::file_size(f.log)));
}

void BM_PlanFftw(benchmark::State& state) {
  for (auto _ : state) {
    fftw_forget_wisdom();
    plan_fftw();
  }
}

void BM_EstimateInMemory(benchmark::State& state) {
  const frf::TimeLog log = frf::read_log(files().log.string());
  plan_fftw();
  frf::Frf h;
  for (auto _ : state) {
    h = estimate(log);
    benchmark::DoNotOptimize(h.G.data());
  }
  counters(state, h);
}

void BM_WriteFrf(benchmark::State& state) {
  const Files& f = files();
  const frf::Frf h = estimate(frf::read_log(f.log.string()));
  for (auto _ : state) frf::write_frf(f.frf().string(), h);
  state.counters["lines"] = static_cast<double>(h.freq_hz.size());
}

BENCHMARK(BM_EstimateEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadLog)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PlanFftw)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EstimateInMemory)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteFrf)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::fprintf(stderr, "log: %s (%ju bytes)\n", files().log.c_str(),
               static_cast<std::uintmax_t>(fs::file_size(files().log)));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
