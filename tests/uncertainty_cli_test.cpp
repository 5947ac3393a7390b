// SPDX-License-Identifier: GPL-3.0-or-later
// What the uncertainty means for the controller, end to end (docs/FORMATS.md §4–§6,
// docs/MATH.md §14): `validate --uncertainty N --seed S`, the predicted tracking `identify`
// writes, `--model auto`'s selection and `--target-error`, and the inputs they refuse.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/model_file.hpp"
#include "match/parameter_covariance.hpp"
#include "match/servo.hpp"
#include "match/tracking_uncertainty.hpp"
#include "match/validate.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;

std::string dataset(const std::string& name) { return std::string(FRFKIT_DATASETS) + "/" + name; }

// The Fig 2.7 two-mass set with relative std 1 %, 2 %, 0.5 %, 5 % and J_g, k_g correlated 0.6.
const char* const kModel = R"({
  "format": "frfkit.model/1",
  "model": "two_mass",
  "parameters": {"J_m": 0.006, "J_g": 0.03, "k_g": 5, "d_g": 0.03},
  "std": {"J_m": 6e-05, "J_g": 0.0006, "k_g": 0.025, "d_g": 0.0015},
  "covariance": {"parameters": ["J_m", "J_g", "k_g", "d_g"],
                 "matrix": [[3.6e-09, 0, 0, 0], [0, 3.6e-07, 9e-06, 0],
                            [0, 9e-06, 0.000625, 0], [0, 0, 0, 2.25e-06]]}
})";

class UncertaintyCli : public frfkit::test::CliTest {
 protected:
  nlohmann::json validate_json(const std::string& flags) const {
    const fs::path model = write("m.json", kModel);
    const frfkit::test::CliRun r =
        run("validate --plant " + dataset("plants/thesis_fig_2_7.json") + " --inverse " +
            model.string() + " " + flags + " -o " + path("v.json").string());
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(slurp(path("v.json")));
  }

  nlohmann::json identify_json(const std::string& flags) const {
    const frfkit::test::CliRun r =
        run("identify " + dataset("logs/thesis_fig_2_10_chirp_foh_40db.csv") + " " + flags +
            " -o " + path("m.json").string());
    EXPECT_EQ(r.status, 0) << r.err;
    human_ = r.err;
    return nlohmann::json::parse(slurp(path("m.json")));
  }
  mutable std::string human_;
};

TEST_F(UncertaintyCli, ValidateReportsTheSpreadOfTheDrawsTheLibraryGives) {
  const nlohmann::json v = validate_json("--uncertainty 40 --seed 9");
  const nlohmann::json& u = v["uncertainty"];
  EXPECT_EQ(u["draws"], 40);
  EXPECT_EQ(u["seed"], 9);
  EXPECT_EQ(u["unstable_draws"], 0);
  // The same draws through the library: the file holds their quantiles exactly.
  match::ffw::ValidationOptions o;
  o.servo.gains = match::ffw::ServoGains::thesis_lumped();
  const auto cov = match::read_parameter_covariance(path("m.json").string());
  ASSERT_TRUE(cov.has_value());
  const frf::PlantModel plant = frf::read_plant_model(dataset("plants/thesis_fig_2_7.json"));
  const match::ffw::TrackingSpread s =
      match::ffw::tracking_spread(plant.system, match::read_inverse_model(path("m.json").string()),
                                  *cov, o, {.draws = 40, .seed = 9});
  EXPECT_EQ(u["max_error_angle_rad"]["p5"].get<double>(), s.p5);
  EXPECT_EQ(u["max_error_angle_rad"]["p50"].get<double>(), s.p50);
  EXPECT_EQ(u["max_error_angle_rad"]["p95"].get<double>(), s.p95);
  const double nominal = v["max_error"]["angle_rad"].get<double>();
  EXPECT_EQ(u["nominal_within_p5_p95"], nominal >= s.p5 && nominal <= s.p95);
  // The inverse is the plant's own: its run is the sampled floor, below every draw's.
  EXPECT_LT(nominal, s.p5);
  EXPECT_FALSE(validate_json("").contains("uncertainty"));
}

TEST_F(UncertaintyCli, ValidateRefusesWhatItCannotDraw) {
  const std::string p = "validate --plant " + dataset("plants/thesis_fig_2_7.json");
  const fs::path model = write("m.json", kModel);
  expect_failure(p + " --inverse " + model.string() + " --uncertainty 5", 2,
                 "frfkit validate: --uncertainty: needs at least 20 (p5 and p95 need a draw "
                 "beyond each), got 5");
  expect_failure(p + " --inverse none --uncertainty 20", 2,
                 "frfkit validate: --uncertainty: needs an inverse model (--inverse none)");
  const fs::path bare = write("bare.json", R"({"format": "frfkit.model/1", "model": "two_mass",
  "parameters": {"J_m": 0.006, "J_g": 0.03, "k_g": 5, "d_g": 0.03}})");
  expect_failure(p + " --inverse " + bare.string() + " --uncertainty 20", 2,
                 "frfkit validate: " + bare.string() +
                     ": covariance: missing: --uncertainty draws from it (a closed-form model "
                     "has none; match with --method ceres or nlopt)");
}

TEST_F(UncertaintyCli, IdentifyByDefaultWritesTheCandidateOfTheSmallestPredictedP95) {
  const nlohmann::json m = identify_json("");
  const nlohmann::json& cands = m["selection"]["candidates"];
  ASSERT_EQ(cands.size(), 4U);
  double best = 1e300;
  std::string best_model;
  int chosen = 0;
  for (const auto& c : cands) {
    ASSERT_EQ(c["status"], "ok") << c.dump();
    const double p95 = c["max_error_angle_rad"]["p95"].get<double>();
    if (p95 < best) {
      best = p95;
      best_model = c["model"].get<std::string>() + " " + c["method"].get<std::string>();
    }
    if (c["chosen"]) {
      ++chosen;
      EXPECT_EQ(c["max_error_angle_rad"], m["tracking"]["max_error_angle_rad"]);
    }
  }
  EXPECT_EQ(best_model,
            m["model"].get<std::string>() + " " + m["fit"]["method"].get<std::string>());
  // Fig 2.10 is a three-mass plant: the two-mass candidates track 30x worse than the chosen one.
  EXPECT_EQ(m["model"], "three_mass");
  EXPECT_EQ(m["tracking"]["reference"],
            (nlohmann::json{{"model", "three_mass"}, {"method", "ceres"}}));
  EXPECT_EQ(m["tracking"]["draws"], 200);
  EXPECT_NE(human_.find("predicted tracking on the default move"), std::string::npos) << human_;
}

TEST_F(UncertaintyCli, ATwoMassInverseIsJudgedOnThreeMassPlantsAndATargetGetsARecordFactor) {
  const nlohmann::json m = identify_json("--model two_mass --target-error 0.05");
  EXPECT_FALSE(m.contains("selection"));
  const nlohmann::json& t = m["tracking"];
  EXPECT_EQ(t["reference"]["model"], "three_mass");
  const double p95 = t["max_error_angle_rad"]["p95"].get<double>();
  // A two-mass inverse of Fig 2.10 tracks to about 0.02 rad (README, the demo): a structural
  // error, which the draws barely widen.
  EXPECT_GT(t["max_error_angle_rad"]["p5"].get<double>(), 0.9 * p95);
  EXPECT_EQ(t["target_error_rad"], 0.05);
  // Already met: a shorter record would do.
  EXPECT_LT(t["record_factor"].get<double>(), 1.0);
  const nlohmann::json low = identify_json("--model two_mass --target-error 1e-3");
  EXPECT_TRUE(low["tracking"]["record_factor"].is_null());
  EXPECT_NE(human_.find("not reachable by more data"), std::string::npos) << human_;
}

TEST_F(UncertaintyCli, ANonPositiveTargetIsRefused) {
  expect_failure(
      "identify " + dataset("logs/thesis_fig_2_10_chirp_foh_40db.csv") + " --target-error -1", 2,
      "frfkit identify: --target-error: must be a positive angle [rad], got -1");
}

}  // namespace
