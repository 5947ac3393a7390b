// SPDX-License-Identifier: GPL-3.0-or-later
// One spelling of the output flag (docs/FORMATS.md §5): `-o` or `--output FILE`, and the former
// `--output-file` still accepted, unlisted, where a command had it.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::CliRun;
using frfkit::test::slurp;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";

class OutputFlagCli : public frfkit::test::CliTest {};

TEST_F(OutputFlagCli, ValidateWritesTheSameResultThroughEverySpelling) {
  const std::string base = "validate --plant " + kPlant + " --inverse none ";
  for (const std::string flag : {"-o", "--output", "--output-file"}) {
    const fs::path out = path("result" + std::to_string(flag.size()) + ".json");
    const CliRun r = run(base + flag + " " + out.string());
    EXPECT_EQ(r.status, 0) << flag << ": " << r.err;
    EXPECT_TRUE(fs::exists(out)) << flag;
  }
  EXPECT_EQ(slurp(path("result2.json")), slurp(path("result8.json")));
  EXPECT_EQ(slurp(path("result2.json")), slurp(path("result13.json")));
}

TEST_F(OutputFlagCli, HelpListsOutputAndNotTheDeprecatedSpelling) {
  for (const std::string command : {"validate", "match", "features", "excite", "simulate"}) {
    const CliRun r = run(command + " --help");
    EXPECT_EQ(r.status, 0) << command;
    EXPECT_NE(r.out.find("-o,--output"), std::string::npos) << command << "\n" << r.out;
    EXPECT_EQ(r.out.find("--output-file"), std::string::npos) << command << "\n" << r.out;
  }
}

TEST_F(OutputFlagCli, ExciteHasNoOutputFileAlias) {
  const CliRun r = run("excite --duration 1 --output-file " + path("e.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(path("e.csv")));
}

}  // namespace
