// SPDX-License-Identifier: GPL-3.0-or-later
// The user's commands on the bundled data sets (datasets/manifest.csv, docs/FORMATS.md §8):
// `frfkit identify` on each log of a manifest row without extra options (its model, the default
// method), and `frfkit batch` over the whole manifest with --jobs 1 and 2. Wall time of the
// command (UseRealTime), process start included; benchmarks/compare_batch.py runs this beside a
// SciPy loop over the same logs.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "batch_manifest.hpp"

namespace {

const std::string kDatasets = FRFKIT_DATASETS;

/// The manifest rows whose log needs no options, one per log: (log, model).
std::vector<std::pair<std::string, std::string>> plain_logs() {
  const frfkit::cli::Manifest m = frfkit::cli::read_manifest(kDatasets + "/manifest.csv");
  std::vector<std::pair<std::string, std::string>> logs;
  std::set<std::string> seen;
  for (const frfkit::cli::ManifestItem& item : m.items) {
    if (item.options.empty() && seen.insert(item.log).second) {
      logs.emplace_back(m.resolve(item.log), item.model);
    }
  }
  return logs;
}

std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("frfkit_batch_benchmark_" + name)).string();
}

void run(benchmark::State& state, const std::string& command) {
  if (std::system(command.c_str()) != 0) state.SkipWithError(command.c_str());
}

void BM_Identify(benchmark::State& state) {
  static const auto logs = plain_logs();
  const auto& [log, model] = logs.at(static_cast<std::size_t>(state.range(0)));
  state.SetLabel(std::filesystem::path(log).filename().string() + " " + model);
  const std::string command = std::string(FRFKIT_CLI) + " identify " + log + " --model " + model +
                              " -o " + scratch("model.json") + " 2>/dev/null";
  for (auto _ : state) run(state, command);
}
BENCHMARK(BM_Identify)
    ->DenseRange(0, static_cast<int>(plain_logs().size()) - 1)
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Batch(benchmark::State& state) {
  const std::string manifest = kDatasets + "/manifest.csv";
  const std::string command = std::string(FRFKIT_CLI) + " batch " + manifest + " --jobs " +
                              std::to_string(state.range(0)) + " -o " + scratch("results.csv") +
                              " >/dev/null 2>&1";
  for (auto _ : state) run(state, command);
  const auto items = static_cast<double>(frfkit::cli::read_manifest(manifest).items.size());
  state.counters["items"] = items;
  state.counters["items_per_s"] =
      benchmark::Counter(items, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
