// SPDX-License-Identifier: GPL-3.0-or-later
// The bundled data sets (datasets/README.md): scripts/make_datasets.sh regenerates them bit for
// bit, SHA256SUMS holds every log's checksum, and the manifest (docs/FORMATS.md §8) lists every
// log and names only files that exist.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "match/sha256.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;

const fs::path kDatasets = FRFKIT_DATASETS;
const fs::path kScript = kDatasets.parent_path() / "scripts" / "make_datasets.sh";

/// Runs `bash make_datasets.sh ARGS`; its exit status, and stdout in `out`.
int run_script(const std::string& args, std::string& out, const frfkit::test::TempDir& dir) {
  const std::string cmd =
      "bash '" + kScript.string() + "' " + args + " >'" + dir.file("script.out") + "'";
  const int rc = std::system(cmd.c_str());
  out = slurp(dir.file("script.out"));
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The names (without .csv) of the bundled logs, sorted.
std::vector<std::string> bundled_logs() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kDatasets / "logs")) {
    names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// The fields of one CSV line, with RFC 4180 quoting ("a,b" and "" inside quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

TEST(Datasets, MakeDatasetsRegeneratesBundledLogsBitForBit) {
  // The demo's log (every channel, metadata) and a drive-logger file (no metadata, renamed,
  // scaled columns, whole counts), each by the script's own command for it.
  const frfkit::test::TempDir dir;
  for (const std::string name :
       {"thesis_fig_2_10_chirp_foh_40db", "thesis_fig_2_7_chirp_zoh_drive_logger"}) {
    std::string out;
    ASSERT_EQ(
        run_script(std::string("'") + FRFKIT_CLI + "' '" + dir.file("out") + "' " + name, out, dir),
        0);
    const std::string regenerated = slurp(dir.file("out/logs/" + name + ".csv"));
    const std::string bundled = slurp(kDatasets / "logs" / (name + ".csv"));
    ASSERT_FALSE(bundled.empty()) << name;
    EXPECT_TRUE(regenerated == bundled)
        << name << ": regenerated " << regenerated.size() << " bytes, bundled " << bundled.size();
  }
  // A single log leaves the checksum list alone.
  EXPECT_FALSE(fs::exists(dir.file("out/SHA256SUMS")));
}

TEST(Datasets, MakeDatasetsRefusesAnUnknownLogName) {
  const frfkit::test::TempDir dir;
  std::string out;
  EXPECT_EQ(run_script(std::string("'") + FRFKIT_CLI + "' '" + dir.file("out") +
                           "' no_such_log 2>'" + dir.file("err") + "'",
                       out, dir),
            2);
  EXPECT_EQ(slurp(dir.file("err")), "make_datasets.sh: no log 'no_such_log' (see --list)\n");
  EXPECT_FALSE(fs::exists(dir.file("out")));
}

TEST(Datasets, MakeDatasetsMakesEveryBundledLogAndNoOther) {
  const frfkit::test::TempDir dir;
  std::string out;
  ASSERT_EQ(run_script("--list", out, dir), 0);
  std::vector<std::string> listed = lines_of(out);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, bundled_logs());
}

TEST(Datasets, EveryBundledLogMatchesItsChecksum) {
  std::set<std::string> summed;
  for (const std::string& line : lines_of(slurp(kDatasets / "SHA256SUMS"))) {
    // sha256sum's format: 64 hex digits, two blanks, the path relative to datasets/.
    ASSERT_GT(line.size(), 66U) << line;
    ASSERT_EQ(line.substr(64, 2), "  ") << line;
    const std::string file = line.substr(66);
    EXPECT_EQ(match::sha256_file((kDatasets / file).string()), line.substr(0, 64)) << file;
    summed.insert(file);
  }
  std::set<std::string> bundled;
  for (const std::string& name : bundled_logs()) bundled.insert("logs/" + name + ".csv");
  EXPECT_EQ(summed, bundled);
}

TEST(Datasets, ManifestListsEveryBundledLogAndOnlyFilesThatExist) {
  const std::vector<std::string> lines = lines_of(slurp(kDatasets / "manifest.csv"));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), "log,model,method,strategy,true_plant,options");
  std::set<std::string> listed;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = csv_fields(lines[i]);
    ASSERT_EQ(f.size(), 6U) << "manifest.csv:" << i + 1;
    EXPECT_TRUE(fs::is_regular_file(kDatasets / f[0])) << "manifest.csv:" << i + 1 << ": " << f[0];
    EXPECT_TRUE(f[1] == "two_mass" || f[1] == "three_mass") << "manifest.csv:" << i + 1;
    EXPECT_TRUE(f[4].empty() || fs::is_regular_file(kDatasets / f[4]))
        << "manifest.csv:" << i + 1 << ": " << f[4];
    listed.insert(fs::path(f[0]).lexically_normal().string());
  }
  for (const std::string& name : bundled_logs()) {
    EXPECT_EQ(listed.count("logs/" + name + ".csv"), 1U) << name << " is not in the manifest";
  }
}

}  // namespace
