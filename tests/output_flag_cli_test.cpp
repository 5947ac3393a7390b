// SPDX-License-Identifier: GPL-3.0-or-later
// One spelling of the output flag (docs/FORMATS.md §5): `-o` or `--output-file FILE` in every
// subcommand, and the former `--output` still accepted, unlisted, where a command had it and
// it names no output column.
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

TEST_F(OutputFlagCli, EveryCommandListsOutputFileAndNotTheDeprecatedSpelling) {
  for (const std::string command : {"validate", "match", "features", "excite", "simulate",
                                    "estimate", "identify", "response"}) {
    const CliRun r = run(command + " --help");
    EXPECT_EQ(r.status, 0) << command;
    EXPECT_NE(r.out.find("-o,--output-file"), std::string::npos) << command << "\n" << r.out;
  }
  for (const std::string command : {"validate", "match", "features", "excite", "simulate"}) {
    const CliRun r = run(command + " --help");
    EXPECT_EQ(r.out.find("--output "), std::string::npos) << command << "\n" << r.out;
  }
}

TEST_F(OutputFlagCli, SimulateWritesTheSameLogThroughEverySpelling) {
  const std::string base = "simulate --plant " + kPlant + " --duration 1 --fade 0.1 ";
  for (const std::string flag : {"-o", "--output-file", "--output"}) {
    const fs::path out = path("log" + std::to_string(flag.size()) + ".csv");
    const CliRun r = run(base + flag + " " + out.string());
    EXPECT_EQ(r.status, 0) << flag << ": " << r.err;
    EXPECT_TRUE(fs::exists(out)) << flag;
  }
  EXPECT_EQ(slurp(path("log2.csv")), slurp(path("log13.csv")));
  EXPECT_EQ(slurp(path("log2.csv")), slurp(path("log8.csv")));
}

TEST_F(OutputFlagCli, ValidateHasNoOutputAlias) {
  const CliRun r =
      run("validate --plant " + kPlant + " --inverse none --output " + path("r.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(path("r.json")));
}

}  // namespace
