// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit validate` (docs/FORMATS.md §5–§7): the result file, the thesis gains
// by plant type, the time series, an unstable loop recorded, and bad input refused by name.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;

std::string plant(const std::string& name) {
  return std::string(FRFKIT_DATASETS) + "/plants/" + name + ".json";
}

class ValidateCli : public frfkit::test::CliTest {
 protected:
  // Runs `frfkit validate ARGS -o result.json --json`; expects `status`, returns the file.
  nlohmann::json result_of(const std::string& args, int status = 0) const {
    const frfkit::test::CliRun r =
        run("validate " + args + " -o " + path("result.json").string() + " --json");
    EXPECT_EQ(r.status, status) << args << "\n" << r.err;
    EXPECT_TRUE(fs::exists(path("result.json"))) << args;
    if (!fs::exists(path("result.json"))) return {};
    const auto summary = nlohmann::json::parse(r.out);
    auto file = nlohmann::json::parse(slurp(path("result.json")));
    EXPECT_EQ(summary["status"], file["status"]);
    return file;
  }

  std::string trajectory(const std::string& body) const {
    return write("t.json", "{\"format\": \"frfkit.trajectory/1\",\n" + body + "}").string();
  }
};

const std::string kLimits = "\"limits\": [1.0, 5.0, 50.0, 1000.0],\n";

// docs/MATH.md §11: Fig 2.7 PID only, 0.0586 rad / 0.500 rad/s.
TEST_F(ValidateCli, PidOnlyOnFig27GivesTheMath11FiguresWithTheLumpedGains) {
  const auto j = result_of("--plant " + plant("thesis_fig_2_7") + " --inverse none");
  EXPECT_EQ(j["format"], "frfkit.validation/1");
  EXPECT_EQ(j["plant"], "two_mass");
  EXPECT_EQ(j["inverse"], "none");
  EXPECT_EQ(j["feedforward"], "none");
  EXPECT_EQ(j["compensation"], "none");
  EXPECT_EQ(j["gains"], (nlohmann::json{{"k_p", 0.75}, {"k_v", 1.5}, {"T_i", 0.25}}));
  EXPECT_EQ(j["sample_rate_hz"], 1000.0);
  EXPECT_EQ(j["duration_s"], 6.0);
  EXPECT_NEAR(j["max_error"]["angle_rad"].get<double>(), 0.0586, 0.03 * 0.0586);
  EXPECT_NEAR(j["max_error"]["speed_rad_s"].get<double>(), 0.500, 0.03 * 0.500);
  EXPECT_LT(j["rms_error"]["angle_rad"].get<double>(), j["max_error"]["angle_rad"].get<double>());
  EXPECT_EQ(j["status"], "ok");
}

TEST_F(ValidateCli, FemPlantsGetTheMultiMassGainsAndFlagsOverrideThem) {
  const auto fem = result_of("--plant " + plant("beam_fem_one_resonance") + " --inverse none");
  EXPECT_EQ(fem["plant"], "beam_fem");
  EXPECT_EQ(fem["gains"], (nlohmann::json{{"k_p", 0.3}, {"k_v", 0.3}, {"T_i", 3.0}}));
  const auto set =
      result_of("--plant " + plant("thesis_appendix_d_n5") + " --inverse none --kv 0.5 --fs 500");
  EXPECT_EQ(set["gains"], (nlohmann::json{{"k_p", 0.3}, {"k_v", 0.5}, {"T_i", 3.0}}));
  EXPECT_EQ(set["sample_rate_hz"], 500.0);
}

// Table 4.1's 0.004 rad three-on-three, divided by 100 with the exact inverse.
TEST_F(ValidateCli, TheExactInverseOfThePlantItselfTracksWithinMicroradians) {
  const auto exact =
      result_of("--plant " + plant("thesis_fig_2_10") + " --inverse " + plant("thesis_fig_2_10"));
  EXPECT_EQ(exact["inverse"], "three_mass");
  EXPECT_EQ(exact["feedforward"], "exact");
  EXPECT_LE(exact["max_error"]["angle_rad"].get<double>(), 4e-5);
  const auto thesis = result_of("--plant " + plant("thesis_fig_2_10") + " --inverse " +
                                plant("thesis_fig_2_10") + " --feedforward thesis");
  EXPECT_EQ(thesis["feedforward"], "thesis");
  EXPECT_GE(thesis["max_error"]["angle_rad"].get<double>(), 0.004 / 1.5);
  EXPECT_LE(thesis["max_error"]["angle_rad"].get<double>(), 0.004 * 1.5);
}

TEST_F(ValidateCli, ATrajectoryFileSetsTheRunAndTheSeriesHasOneRowPerSample) {
  const std::string t = trajectory("\"q0\": 0.5, \"q1\": -0.5,\n" + kLimits +
                                   R"("extra_smoothing": 2, "settle_s": 1.0)");
  const fs::path series = path("series.csv");
  const auto j =
      result_of("--plant " + plant("thesis_fig_2_7") + " --inverse " + plant("thesis_fig_2_7") +
                " --trajectory " + t + " --fs 200 --series " + series.string());
  const double duration = j["duration_s"].get<double>();
  EXPECT_GT(duration, 2.0);  // the 1 rad move takes over 1 s, then 1 s of settling
  EXPECT_LT(duration, 3.5);
  std::ifstream in(series);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# format: frfkit.validation-series/1");
  std::getline(in, line);
  EXPECT_EQ(line, "# status: ok");
  std::getline(in, line);
  EXPECT_EQ(line, "t,pos_l_ref,pos_l,vel_l_ref,vel_l,acc_l_ref,acc_l,pos_m_ref,pos_m,tau_ff,tau_m");
  std::size_t rows = 0;
  std::string last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_NEAR(static_cast<double>(rows), duration * 200.0, 1.0);
  EXPECT_EQ(last.substr(last.find(',') + 1, 5), "-0.5,");  // the reference ends at q1
}

// k_v T / J_m ≫ 2: the sampled velocity loop diverges; the result records it (docs/FORMATS.md §5).
TEST_F(ValidateCli, AnUnstableGainSetIsRecordedWithItsReasonAndExitsOne) {
  const fs::path series = path("series.csv");
  const auto j = result_of("--plant " + plant("thesis_fig_2_10") + " --inverse " +
                               plant("thesis_fig_2_7") + " --kv 15 --series " + series.string(),
                           1);
  EXPECT_EQ(j["status"], "unstable");
  EXPECT_NE(j["reason"].get<std::string>().find("nominal bound"), std::string::npos);
  EXPECT_FALSE(j.contains("max_error"));
  EXPECT_FALSE(j.contains("rms_error"));
  const std::string csv = slurp(series);
  EXPECT_NE(csv.find("# status: unstable"), std::string::npos);
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
}

TEST_F(ValidateCli, BadTrajectoriesAreRefusedNamingFileLineAndField) {
  const std::string base = "validate --plant " + plant("thesis_fig_2_7") + " --inverse none";
  const std::string three = trajectory(
      "\"q0\": 0, \"q1\": 1,\n\"limits\": [1.0, 5.0, 50.0],\n"
      "\"extra_smoothing\": 3, \"settle_s\": 4.5");
  expect_failure(base + " --trajectory " + three, 2,
                 "frfkit validate: " + three +
                     ":3: limits: needs 4 numbers (velocity, acceleration, jerk, snap), got 3");
  const std::string zero = trajectory(
      "\"q0\": 0, \"q1\": 1,\n\"limits\": [1.0, 0, 50.0, 1000],\n"
      "\"extra_smoothing\": 3, \"settle_s\": 4.5");
  expect_failure(base + " --trajectory " + zero, 2,
                 "frfkit validate: " + zero + ":3: limits[1]: must be positive and finite, got 0");
  const std::string smooth =
      trajectory("\"q0\": 0, \"q1\": 1,\n" + kLimits + R"("extra_smoothing": -1, "settle_s": 4.5)");
  expect_failure(
      base + " --trajectory " + smooth, 2,
      "frfkit validate: " + smooth + ":4: extra_smoothing: must be between 0 and 8, got -1");
  const std::string still =
      trajectory("\"q0\": 1, \"q1\": 1,\n" + kLimits + R"("extra_smoothing": 3, "settle_s": 4.5)");
  expect_failure(base + " --trajectory " + still, 2,
                 "frfkit validate: " + still + ":2: q1: must differ from q0 (no move)");
  const std::string settle =
      trajectory("\"q0\": 0, \"q1\": 1,\n" + kLimits + "\"extra_smoothing\": 3,\n\"settle_s\": -2");
  expect_failure(base + " --trajectory " + settle, 2,
                 "frfkit validate: " + settle + ":5: settle_s: must not be negative, got -2");
}

TEST_F(ValidateCli, PlantOnlyModelsAreRefusedAsInverseModels) {
  const std::string base = "validate --plant " + plant("thesis_fig_2_7") + " --inverse ";
  expect_failure(base + plant("thesis_appendix_d_n5"), 2,
                 "frfkit validate: " + plant("thesis_appendix_d_n5") +
                     ":3: model: multi_mass is a plant-only model, not an inverse model "
                     "(two_mass or three_mass)");
  expect_failure(base + plant("beam_fem_one_resonance"), 2,
                 "frfkit validate: " + plant("beam_fem_one_resonance") +
                     ":3: model: beam_fem is a plant-only model, not an inverse model "
                     "(two_mass or three_mass)");
}

TEST_F(ValidateCli, NonPositiveGainsAndRatesAndMisusedFlagsAreRefusedByFlag) {
  const std::string base = "validate --plant " + plant("thesis_fig_2_7") + " --inverse none";
  expect_failure(base + " --kv 0", 2, "frfkit validate: --kv: must be positive and finite, got 0");
  expect_failure(base + " --kp -1", 2,
                 "frfkit validate: --kp: must be positive and finite, got -1");
  expect_failure(base + " --ti 0", 2, "frfkit validate: --ti: must be positive and finite, got 0");
  expect_failure(base + " --fs 0", 2, "frfkit validate: --fs: must be positive and finite, got 0");
  expect_failure(base + " --feedforward thesis", 2,
                 "frfkit validate: --feedforward: needs an inverse model (--inverse none is PID "
                 "only)");
  expect_failure(base + " --compensation angle", 2,
                 "frfkit validate: --compensation: needs an inverse model (feedforward none)");
}

// The rows of `reproduce-thesis --json`: Table 4.1's 21 (PID only, 2-mass and 3-mass inverses on
// 2-mass, 3-mass, multi-mass and FEM plants, compensated FEM rows) and Table 4.3's 6 (Fig 2.10 and
// App C k_g 32).
TEST_F(ValidateCli, ReproduceThesisGivesMath11FiguresAndTable4Point3Order) {
  const frfkit::test::CliRun r = run("reproduce-thesis --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "reproduce-thesis");
  ASSERT_EQ(j["rows"].size(), 27U);
  auto find = [&j](const std::string& table, const std::string& plant_file,
                   const std::string& controller) {
    for (const auto& row : j["rows"]) {
      if (row["table"] == table && row["plant"] == plant_file && row["controller"] == controller) {
        return row;
      }
    }
    ADD_FAILURE() << "no row " << table << " " << plant_file << " " << controller;
    return nlohmann::json{};
  };
  std::set<std::string> types;
  for (const auto& row : j["rows"]) {
    types.insert(row["plant_type"].get<std::string>());
    EXPECT_EQ(row["frfkit_exact_ff"]["status"], "ok") << row.dump();
    EXPECT_FALSE(row["thesis"].get<std::string>().empty());
    EXPECT_FALSE(row["note"].get<std::string>().empty());
  }
  EXPECT_EQ(types, (std::set<std::string>{"2-mass", "3-mass", "multi-mass", "FEM"}));
  // docs/MATH.md §11's PID-only figures, within 3 %.
  struct Pid {
    const char* file;
    double angle, speed;
  };
  for (const Pid& p : {Pid{"thesis_fig_2_7", 0.0586, 0.500}, Pid{"thesis_fig_2_10", 0.178, 0.815},
                       Pid{"thesis_appendix_b_kg32", 0.0210, 0.134},
                       Pid{"thesis_appendix_c_kg32", 0.0813, 0.433}}) {
    const auto e = find("4.1", p.file, "PID only")["frfkit_thesis_ff"];
    EXPECT_NEAR(e["angle_rad"].get<double>(), p.angle, 0.03 * p.angle) << p.file;
    EXPECT_NEAR(e["speed_rad_s"].get<double>(), p.speed, 0.03 * p.speed) << p.file;
  }
  // Table 4.1's 0.004 rad with the thesis's feed-forward; the exact one a hundred times lower.
  for (const auto& [file, controller] : {std::pair{"thesis_fig_2_7", "2-mass inverse"},
                                         std::pair{"thesis_fig_2_10", "3-mass inverse"}}) {
    const auto row = find("4.1", file, controller);
    EXPECT_GE(row["frfkit_thesis_ff"]["angle_rad"].get<double>(), 0.004 / 1.5) << file;
    EXPECT_LE(row["frfkit_thesis_ff"]["angle_rad"].get<double>(), 0.004 * 1.5) << file;
    EXPECT_LE(row["frfkit_exact_ff"]["angle_rad"].get<double>(), 4e-5) << file;
  }
  // Table 4.3: lowest < terminal < highest pair.
  const double lowest =
      find("4.3", "thesis_fig_2_10", "2-mass inverse, lowest pair")["frfkit_exact_ff"]["angle_rad"];
  const double terminal = find("4.3", "thesis_fig_2_10",
                               "2-mass inverse, terminal pair")["frfkit_exact_ff"]["angle_rad"];
  const double highest = find("4.3", "thesis_fig_2_10",
                              "2-mass inverse, highest pair")["frfkit_exact_ff"]["angle_rad"];
  EXPECT_LT(lowest, terminal);
  EXPECT_LT(terminal, highest);
  EXPECT_GT(highest, 3.0 * lowest);
}

}  // namespace
