// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit batch` and `batch-merge` end to end (docs/FORMATS.md §8): rows in manifest order, a
// broken item as its row, shards through GNU parallel merged back, and --resume after SIGTERM.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "batch_manifest.hpp"
#include "batch_results.hpp"
#include "cli_fixture.hpp"
#include "match/inverse_model.hpp"

namespace frfkit::test {
namespace {

namespace fs = std::filesystem;
using cli::ResultRow;

const fs::path kDatasets = FRFKIT_DATASETS;

class BatchCli : public CliTest {};

/// Two runs of one manifest agree on every field but the time taken.
void expect_same_rows(const std::vector<ResultRow>& a, const std::vector<ResultRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("result row " + std::to_string(i));
    EXPECT_EQ(a[i].item.row, b[i].item.row);
    EXPECT_EQ(a[i].item.log, b[i].item.log);
    EXPECT_EQ(a[i].item.method, b[i].item.method);
    EXPECT_EQ(a[i].status, b[i].status);
    EXPECT_EQ(a[i].reason, b[i].reason);
    EXPECT_EQ(a[i].rms_log_error, b[i].rms_log_error);
    EXPECT_EQ(a[i].parameters, b[i].parameters);
    EXPECT_EQ(a[i].max_param_rel_err, b[i].max_param_rel_err);
  }
}

/// The result rows a manifest's items expand to, in order: (row, method).
std::vector<std::pair<std::size_t, std::string>> expected_rows(const cli::Manifest& m) {
  std::vector<std::pair<std::size_t, std::string>> rows;
  for (const cli::ManifestItem& item : m.items) {
    if (item.method != "all") {
      rows.emplace_back(item.row, item.method);
      continue;
    }
    for (const char* method : {"closed_form", "appendix_e", "ceres", "nlopt"}) {
      rows.emplace_back(item.row, method);
    }
  }
  return rows;
}

TEST_F(BatchCli, BundledManifestInOrderAndShardsThroughGnuParallelMergeToTheSame) {
  const std::string manifest = (kDatasets / "manifest.csv").string();
  const CliRun whole = run("batch " + manifest + " --jobs 2 -o " + path("all.csv").string());
  ASSERT_EQ(whole.status, 0) << whole.err;
  const cli::ResultsFile all = cli::read_results(path("all.csv").string());
  const cli::Manifest m = cli::read_manifest(manifest);
  const auto expected = expected_rows(m);
  ASSERT_EQ(all.rows.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(all.rows[i].item.row, expected[i].first) << i;
    EXPECT_EQ(all.rows[i].item.method, expected[i].second) << i;
    EXPECT_EQ(all.rows[i].item.log, m.items[expected[i].first].log) << i;
  }
  // A row is what `identify` with the item's flags writes: Fig 2.10, three_mass, ceres.
  const CliRun one = run("identify " + (kDatasets / m.items[0].log).string() +
                         " --model three_mass --method ceres -o " + path("m.json").string());
  ASSERT_EQ(one.status, 0) << one.err;
  for (const auto& [name, value] :
       match::named_parameters(match::read_inverse_model(path("m.json").string()))) {
    EXPECT_EQ(all.rows[0].parameters.at(name), value) << name;
  }
  EXPECT_TRUE(fs::is_regular_file(path("all.summary.json")));
  EXPECT_NE(whole.out.find("median_err"), std::string::npos) << whole.out;

  // Three shards, one process each, through GNU parallel, then merged.
  const std::string shards = "parallel -j2 " + std::string(FRFKIT_CLI) + " batch " + manifest +
                             " --jobs 1 --shard {}/3 -o " + path("part{}.csv").string() +
                             " ::: 1 2 3 2>/dev/null";
  ASSERT_EQ(std::system(shards.c_str()), 0) << shards;
  const CliRun merged =
      run("batch-merge " + path("part3.csv").string() + " " + path("part1.csv").string() + " " +
          path("part2.csv").string() + " -o " + path("merged.csv").string());
  ASSERT_EQ(merged.status, 0) << merged.err;
  expect_same_rows(cli::read_results(path("merged.csv").string()).rows, all.rows);
  // A part missing is refused, and nothing is written.
  const CliRun partial =
      run("batch-merge " + path("part1.csv").string() + " -o " + path("none.csv").string());
  EXPECT_EQ(partial.status, 2);
  EXPECT_NE(partial.err.find("is in no part"), std::string::npos) << partial.err;
  EXPECT_FALSE(fs::exists(path("none.csv")));
}

TEST_F(BatchCli, ABrokenItemIsItsRowWithTheReason) {
  const std::string log = (kDatasets / "logs/thesis_fig_2_7_chirp_foh_40db.csv").string();
  // The same log (t,tau_m,acc_m) with a NaN in the acceleration of file line 56.
  std::string text = slurp(log);
  std::size_t at = 0;
  for (int line = 0; line < 55; ++line) at = text.find('\n', at) + 1;
  const std::size_t field = text.find(',', text.find(',', at) + 1) + 1;
  text.replace(field, text.find('\n', field) - field, "nan");
  write("nan.csv", text);
  write("m.csv",
        "log,model,method,strategy,true_plant,options\n" + log +
            ",two_mass,ceres,,,\nmissing.csv,two_mass,ceres,,,\nnan.csv,two_mass,ceres,,,\n" + log +
            ",two_mass,ceres,,,--no-such-flag\n" + log + ",foo,ceres,,,\n");
  const CliRun r = run("batch " + path("m.csv").string() + " -o " + path("r.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<ResultRow> rows = cli::read_results(path("r.csv").string()).rows;
  ASSERT_EQ(rows.size(), 5U);
  EXPECT_EQ(rows[0].status, "ok");
  EXPECT_EQ(rows[0].parameters.size(), 4U);
  for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(rows[i].status, "failed") << i;
  EXPECT_EQ(rows[1].reason.rfind("input: " + path("missing.csv").string(), 0), 0U)
      << rows[1].reason;
  EXPECT_EQ(rows[2].reason.rfind("input: " + path("nan.csv").string() + ":56: acc_m", 0), 0U)
      << rows[2].reason;
  EXPECT_EQ(rows[3].reason.rfind("input: " + path("m.csv").string() + ":5: options", 0), 0U)
      << rows[3].reason;
  EXPECT_EQ(rows[4].reason.rfind("input: " + path("m.csv").string() + ":6: model: 'foo'", 0), 0U)
      << rows[4].reason;
  // The results and their summary go to files, never stdout nor over the manifest.
  EXPECT_EQ(run("batch " + path("m.csv").string() + " -o -").status, 2);
  const CliRun over = run("batch " + path("m.csv").string() + " -o " + path("m.csv").string());
  EXPECT_EQ(over.status, 2);
  EXPECT_NE(over.err.find("is the manifest itself"), std::string::npos) << over.err;
  // A misspelt column is an error, not options dropped unseen.
  write("typo.csv", "log,model,method,strategy,true_plant,option\n" + log + ",two_mass,ceres,,,\n");
  const CliRun typo = run("batch " + path("typo.csv").string() + " -o " + path("t.csv").string());
  EXPECT_EQ(typo.status, 2);
  EXPECT_EQ(typo.err, "frfkit batch: " + path("typo.csv").string() +
                          ":1: header: unknown column 'option' (expected log, model, method, "
                          "strategy, true_plant, options)\n");
  EXPECT_FALSE(fs::exists(path("t.csv")));
}

TEST_F(BatchCli, ResumeAfterSigtermGivesTheUninterruptedRun) {
  std::string manifest = "log,model,method,strategy,true_plant,options\n";
  for (const char* name :
       {"thesis_fig_2_7_chirp_foh_40db", "thesis_fig_2_7_chirp_zoh_40db",
        "thesis_appendix_b_kg32_chirp_foh_40db", "thesis_fig_2_7_chirp_foh_20db",
        "beam_fem_one_resonance_chirp_foh_40db", "thesis_fig_2_10_chirp_zoh_40db"}) {
    manifest +=
        (kDatasets / "logs" / (std::string(name) + ".csv")).string() + ",two_mass,ceres,,,\n";
  }
  write("m.csv", manifest);
  const std::string batch = std::string(FRFKIT_CLI) + " batch " + path("m.csv").string() +
                            " --jobs 1 -o " + path("r.csv").string();
  ASSERT_EQ(
      run("batch " + path("m.csv").string() + " --jobs 1 -o " + path("full.csv").string()).status,
      0);
  // Started in the background and stopped by SIGTERM once two items are done.
  const std::string script = batch + " 2>" + path("progress.txt").string() +
                             " & pid=$!; until grep -q \"batch: 2/\" " +
                             path("progress.txt").string() +
                             " 2>/dev/null; do sleep 0.05; done; kill -TERM $pid; wait $pid";
  const int rc = std::system(("bash -c '" + script + "'").c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 128 + 15);
  const std::vector<ResultRow> partial = cli::read_results(path("r.csv").string()).rows;
  EXPECT_GE(partial.size(), 2U);
  EXPECT_LT(partial.size(), 6U);
  const CliRun resumed =
      run("batch " + path("m.csv").string() + " --jobs 1 --resume -o " + path("r.csv").string());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  expect_same_rows(cli::read_results(path("r.csv").string()).rows,
                   cli::read_results(path("full.csv").string()).rows);
}

}  // namespace
}  // namespace frfkit::test
