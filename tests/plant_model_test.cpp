// SPDX-License-Identifier: GPL-3.0-or-later
// Model files read as plants (docs/FORMATS.md §4).
#include "frf/model_file.hpp"

#include <gtest/gtest.h>

#include "frf/error.hpp"

namespace {

std::string model_text(const std::string& model, const std::string& parameters) {
  return "{\n  \"format\": \"frfkit.model/1\",\n  \"model\": \"" + model +
         "\",\n  \"parameters\": {\n" + parameters + "\n  }\n}\n";
}

std::string error_of(const std::string& text) {
  try {
    frf::parse_plant_model(text, "m.json");
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlantModel, ReadsATwoMassPlant) {
  const frf::PlantModel m = frf::parse_plant_model(
      model_text("two_mass", R"("J_m": 0.006, "J_g": 0.03, "k_g": 5, "d_g": 0.03)"), "m.json");
  EXPECT_EQ(m.model, "two_mass");
  EXPECT_EQ(m.chain.inertias, (std::vector<double>{0.006, 0.03}));
  EXPECT_EQ(m.chain.stiffnesses, (std::vector<double>{5.0}));
  EXPECT_EQ(m.chain.dampings, (std::vector<double>{0.03}));
}

TEST(PlantModel, ReadsAThreeMassPlantInChainOrder) {
  const frf::PlantModel m = frf::parse_plant_model(
      model_text("three_mass", R"("J_m": 1, "J_g": 2, "J_l": 3, "k_g": 4, "k_l": 5, "d_g": 6,
                                  "d_l": 7)"),
      "m.json");
  EXPECT_EQ(m.chain.inertias, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(m.chain.stiffnesses, (std::vector<double>{4, 5}));
  EXPECT_EQ(m.chain.dampings, (std::vector<double>{6, 7}));
}

TEST(PlantModel, ReadsAMultiMassChainFromArrays) {
  const frf::PlantModel m = frf::parse_plant_model(
      model_text("multi_mass",
                 R"("inertias": [1, 2, 3, 4], "stiffnesses": [5, 6, 7], "dampings": [0, 0.1, 0])"),
      "m.json");
  EXPECT_EQ(m.chain.inertias.size(), 4U);
  EXPECT_EQ(m.chain.dampings, (std::vector<double>{0, 0.1, 0}));
}

TEST(PlantModel, ReadsAMultiMassChainFromLumpedLinkParameters) {
  // docs/MATH.md §4 with n_e = 2: link inertias J_l·1/5 and J_l·4/5, springs and dampers ×2.
  const frf::PlantModel m = frf::parse_plant_model(
      model_text("multi_mass", R"("J_m": 0.006, "J_g": 0.03, "k_g": 65, "d_g": 0.03,
        "J_l": 0.06, "k_l": 20, "d_l": 0.03, "elements": 2, "J_tip": 0.01)"),
      "m.json");
  ASSERT_EQ(m.chain.inertias.size(), 4U);
  EXPECT_DOUBLE_EQ(m.chain.inertias[2], 0.06 / 5.0);
  EXPECT_DOUBLE_EQ(m.chain.inertias[3], 0.06 * 4.0 / 5.0 + 0.01);
  EXPECT_EQ(m.chain.stiffnesses, (std::vector<double>{65, 40, 40}));
  EXPECT_EQ(m.chain.dampings, (std::vector<double>{0.03, 0.06, 0.06}));
}

TEST(PlantModel, MissingParameterNamesTheKeyAndTheParametersLine) {
  EXPECT_EQ(error_of(model_text("two_mass", R"(    "J_m": 0.006, "J_g": 0.03, "d_g": 0.03)")),
            "m.json:4: parameters.k_g: missing");
}

TEST(PlantModel, NonPositiveInertiaOrStiffnessAndNegativeDampingAreRejected) {
  EXPECT_EQ(error_of(model_text("two_mass",
                                "\"J_m\": 0.006,\n\"J_g\": 0.03,\n\"k_g\": -5,\n"
                                "\"d_g\": 0.03")),
            "m.json:7: parameters.k_g: must be positive, got -5");
  EXPECT_EQ(error_of(model_text("two_mass", R"("J_m": 0.006, "J_g": 0.03, "k_g": 5, "d_g": -1)")),
            "m.json:5: parameters.d_g: must not be negative, got -1");
  EXPECT_EQ(error_of(model_text("multi_mass",
                                R"("inertias": [1, 0], "stiffnesses": [5], "dampings": [0])")),
            "m.json:5: parameters.inertias: inertias[1] must be positive, got 0");
}

TEST(PlantModel, ParameterThatIsNotANumberIsRejected) {
  EXPECT_EQ(error_of(model_text("two_mass", R"("J_m": "big", "J_g": 0.03, "k_g": 5, "d_g": 0.03)")),
            "m.json:5: parameters.J_m: must be a number, got \"big\"");
}

TEST(PlantModel, ArraysOfTheWrongLengthAreRejected) {
  EXPECT_EQ(error_of(model_text("multi_mass",
                                R"("inertias": [1, 2, 3], "stiffnesses": [5], "dampings": [0])")),
            "m.json:5: parameters.stiffnesses: needs one value fewer than inertias (2), got 1");
}

TEST(PlantModel, ElementsMustBeAWholeNumber) {
  EXPECT_EQ(error_of(model_text("multi_mass", R"("J_m": 1, "J_g": 1, "k_g": 1, "d_g": 0,
                                                 "J_l": 1, "k_l": 1, "d_l": 0, "elements": 2.5)")),
            "m.json:6: parameters.elements: must be a whole number from 1 to 10000, got 2.5");
}

TEST(PlantModel, UnknownModelAndWrongFormatAreRejected) {
  EXPECT_EQ(error_of(model_text("spring", "\"J_m\": 1")),
            "m.json:3: model: unknown model 'spring' (expected two_mass, three_mass, multi_mass "
            "or beam_fem)");
  EXPECT_EQ(error_of("{\"format\": \"frfkit.log/1\", \"model\": \"two_mass\"}"),
            "m.json:1: format: expected \"frfkit.model/1\", got \"frfkit.log/1\"");
  EXPECT_EQ(error_of("{\"model\": \"two_mass\"}"),
            "m.json: format: missing (expected \"frfkit.model/1\")");
}

TEST(PlantModel, SyntaxErrorNamesItsLine) {
  const std::string what = error_of("{\n  \"format\": \"frfkit.model/1\",\n  \"model\" \"x\"\n}\n");
  EXPECT_EQ(what.rfind("m.json:3: json: ", 0), 0U) << what;
}

TEST(PlantModel, MissingFileIsAnInputError) {
  try {
    frf::read_plant_model("/nonexistent/plant.json");
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/plant.json: file: cannot open: No such file or directory");
  }
}

}  // namespace
