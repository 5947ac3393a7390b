// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit demo` end to end on the bundled Fig 2.10 log: the figures against the plant's truth
// (the targets: pairs ≤ 0.5 %, three-mass parameters ≤ 3 % at 40 dB, the matched
// three-mass inverse ≥ 100× less tracking error than PID only), the files it writes, and
// `frfkit` alone pointing to it (tests/shown_output_test.cpp checks the README's copy of its
// summary).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/frf.hpp"
#include "match/inverse_model.hpp"

namespace {

using frfkit::test::CliTest;
using nlohmann::json;

class Demo : public CliTest {};

TEST_F(Demo, FindsThePairsAndParametersAndTracksBetterThanPidOnly) {
  const frfkit::test::CliRun r = run("demo --json --out " + path("out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(r.out);
  ASSERT_EQ(s["pairs"].size(), 4U) << s.dump();  // z1 p1 z2 p2 of the three-mass plant
  for (const json& p : s["pairs"]) {
    const double f = p["freq_hz"], f_true = p["true_freq_hz"];
    EXPECT_LT(std::abs(f / f_true - 1.0), 0.005) << p.dump();
  }
  ASSERT_EQ(s["models"].size(), 2U);
  for (const json& m : s["models"]) ASSERT_EQ(m["status"], "ok") << m.dump();
  ASSERT_EQ(s["models"][1]["parameters"].size(), 7U);
  for (const json& p : s["models"][1]["parameters"]) {  // three_mass against the plant file
    const double v = p["value"], t = p["true"];
    EXPECT_LT(std::abs(v / t - 1.0), 0.03) << p.dump();
  }
  // two_mass against the closed form of the true lowest pair: J_m, J_g, k_g (a reduced
  // model's damping has no true value).
  ASSERT_EQ(s["models"][0]["parameters"].size(), 4U);
  for (const json& p : s["models"][0]["parameters"]) {
    ASSERT_EQ(p.contains("true"), p["name"] != "d_g") << p.dump();
    if (p["name"] == "d_g") continue;
    const double v = p["value"], t = p["true"];
    EXPECT_LT(std::abs(v / t - 1.0), 0.03) << p.dump();
  }
  ASSERT_EQ(s["tracking"].size(), 4U);
  EXPECT_EQ(s["tracking"][0]["name"], "PID only");
  EXPECT_EQ(s["tracking"][3]["name"], "matched three_mass inverse");
  for (const json& t : s["tracking"]) ASSERT_EQ(t["status"], "ok") << t.dump();
  const double ratio = s["tracking"][3]["times_less_than_pid"];
  EXPECT_GE(ratio, 100.0);
  const double pid = s["tracking"][0]["max_angle_rad"];
  const double three = s["tracking"][3]["max_angle_rad"];
  EXPECT_DOUBLE_EQ(ratio, pid / three);
}

TEST_F(Demo, WritesTheFilesItNames) {
  const frfkit::test::CliRun r = run("demo --json --out " + path("out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(r.out);
  std::vector<std::string> names;
  for (const json& f : s["files"]) names.push_back(f);
  const std::vector<std::string> expected{"frf.csv",
                                          "features.json",
                                          "two_mass.json",
                                          "three_mass.json",
                                          "validation_pid.json",
                                          "validation_true.json",
                                          "validation_two_mass.json",
                                          "validation_three_mass.json"};
  EXPECT_EQ(names, expected);
  std::vector<std::string> on_disk;
  for (const auto& e : std::filesystem::directory_iterator(path("out"))) {
    on_disk.push_back(e.path().filename().string());
  }
  std::sort(on_disk.begin(), on_disk.end());
  std::vector<std::string> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(on_disk, sorted);
  // Each reads back as its format: the models' parameters equal the summary's.
  const match::InverseModel three = match::read_inverse_model(path("out/three_mass.json"));
  const auto params = match::named_parameters(three);
  ASSERT_EQ(params.size(), s["models"][1]["parameters"].size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    EXPECT_EQ(params[i].second, s["models"][1]["parameters"][i]["value"].get<double>());
  }
  EXPECT_GT(frf::read_frf(path("out/frf.csv").string()).freq_hz.size(), 100U);
  const json v = json::parse(frfkit::test::slurp(path("out/validation_three_mass.json")));
  EXPECT_EQ(v["max_error"]["angle_rad"], s["tracking"][3]["max_angle_rad"]);
}

TEST_F(Demo, FrfkitAlonePrintsTheUsageAndPointsToTheDemo) {
  const frfkit::test::CliRun r = run("");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("Subcommands:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Start with `frfkit demo`"), std::string::npos) << r.out;
}

TEST_F(Demo, ABadOutFolderIsAOneLineErrorNamingTheFlag) {
  write("file", "x");
  const frfkit::test::CliRun r = run("demo --out " + path("file").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
