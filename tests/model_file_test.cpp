// SPDX-License-Identifier: GPL-3.0-or-later
// Reading and writing inverse-model files (docs/FORMATS.md §4).
#include "frf/model_file.hpp"
#include "match/inverse_model.hpp"

#include <cmath>
#include <fstream>
#include <string>
#include <variant>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/error.hpp"
#include "temp_dir.hpp"

namespace {

using frfkit::test::slurp;

// Doubles whose shortest text is long, or that are near a rounding boundary.
const match::TwoMassParams kTwoMass{0.1 + 0.2, 1.0 / 3.0, std::nextafter(5.0, 6.0), 2.0 / 70.0};

frf::ModelFile two_mass_file() {
  frf::ModelFile f;
  f.model = "two_mass";
  f.parameters = match::named_parameters(kTwoMass);
  f.strategy = "lowest_pair";
  f.anti_resonances_rad_s = {12.909944487358056};
  f.resonances_rad_s = {31.622776601683793};
  f.dc_gain = 1.0 / 0.036;
  f.std = {{"J_m", 2.1e-5}, {"J_g", 9.0e-5}, {"k_g", 0.012}, {"d_g", 4.0e-4}};
  f.method = "ceres";
  f.start = "closed_form";
  f.band_lo_hz = 0.2;
  f.band_hi_hz = 20.0;
  f.rms_log_error = 0.011;
  f.rms_db = 0.08;
  f.rms_deg = 0.5;
  f.iterations = 9;
  f.source_file = "log.csv";
  f.source_sha256 = std::string(64, 'a');
  f.generator = "frfkit 0.1.0";
  return f;
}

std::string read_error(const std::string& path) {
  try {
    match::read_inverse_model(path);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ModelFile, TwoMassRoundTripIsBitForBit) {
  const frfkit::test::TempDir dir;
  const frf::ModelFile f = two_mass_file();
  frf::write_model_file(dir.file("m.json"), f);
  const match::InverseModel back = match::read_inverse_model(dir.file("m.json"));
  ASSERT_EQ(match::model_type(back), match::ModelType::two_mass);
  EXPECT_EQ(std::get<match::TwoMassParams>(back).J_m, kTwoMass.J_m);
  EXPECT_EQ(std::get<match::TwoMassParams>(back).J_g, kTwoMass.J_g);
  EXPECT_EQ(std::get<match::TwoMassParams>(back).k_g, kTwoMass.k_g);
  EXPECT_EQ(std::get<match::TwoMassParams>(back).d_g, kTwoMass.d_g);
}

TEST(ModelFile, ThreeMassRoundTripIsBitForBit) {
  const frfkit::test::TempDir dir;
  frf::ModelFile f = two_mass_file();
  const match::ThreeMassParams three{1.0 / 7.0, 0.1 + 0.7, 6e-3 * 3.0, std::sqrt(2.0),
                                     1e300,     0.0,       5e-324};
  f.model = "three_mass";
  f.parameters = match::named_parameters(three);
  f.strategy = "lowest_pairs";
  f.std.clear();
  frf::write_model_file(dir.file("m.json"), f);
  const match::InverseModel back = match::read_inverse_model(dir.file("m.json"));
  ASSERT_EQ(match::model_type(back), match::ModelType::three_mass);
  const auto want = match::named_parameters(three);
  const auto got = match::named_parameters(back);
  ASSERT_EQ(got.size(), 7U);
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].first, want[i].first);
    EXPECT_EQ(got[i].second, want[i].second) << want[i].first;
  }
}

TEST(ModelFile, EveryKeyOfFormatsSection4IsWritten) {
  const frfkit::test::TempDir dir;
  frf::write_model_file(dir.file("m.json"), two_mass_file());
  const auto j = nlohmann::json::parse(slurp(dir.file("m.json")));
  EXPECT_EQ(j["format"], "frfkit.model/1");
  EXPECT_EQ(j["model"], "two_mass");
  for (const char* k : {"J_m", "J_g", "k_g", "d_g"}) {
    EXPECT_TRUE(j["parameters"].contains(k)) << k;
    EXPECT_TRUE(j["std"].contains(k)) << k;
  }
  EXPECT_EQ(j["matched"]["strategy"], "lowest_pair");
  EXPECT_EQ(j["matched"]["anti_resonances_rad_s"], nlohmann::json({12.909944487358056}));
  EXPECT_EQ(j["matched"]["resonances_rad_s"], nlohmann::json({31.622776601683793}));
  EXPECT_EQ(j["matched"]["dc_gain"].get<double>(), 1.0 / 0.036);
  EXPECT_EQ(j["fit"]["method"], "ceres");
  EXPECT_EQ(j["fit"]["start"], "closed_form");
  EXPECT_EQ(j["fit"]["band_hz"], nlohmann::json({0.2, 20.0}));
  EXPECT_EQ(j["fit"]["rms_log_error"].get<double>(), 0.011);
  EXPECT_EQ(j["fit"]["rms_db"].get<double>(), 0.08);
  EXPECT_EQ(j["fit"]["rms_deg"].get<double>(), 0.5);
  EXPECT_EQ(j["fit"]["iterations"], 9);
  EXPECT_EQ(j["fit"]["status"], "ok");
  EXPECT_FALSE(j["fit"].contains("delay_s"));
  EXPECT_EQ(j["source"]["file"], "log.csv");
  EXPECT_EQ(j["source"]["sha256"], std::string(64, 'a'));
  EXPECT_EQ(j["generator"], "frfkit 0.1.0");
}

TEST(ModelFile, NoStdObjectWithoutStandardDeviations) {
  const frfkit::test::TempDir dir;
  frf::ModelFile f = two_mass_file();
  f.std.clear();
  frf::write_model_file(dir.file("m.json"), f);
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir.file("m.json"))).contains("std"));
}

TEST(ModelFile, InvalidParametersAreRefusedAndNothingIsWritten) {
  const frfkit::test::TempDir dir;
  frf::ModelFile f = two_mass_file();
  f.parameters[2].second = -1.0;  // k_g
  try {
    frf::write_model_file(dir.file("m.json"), f);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.file("m.json") + ": parameters.k_g: must be positive, got -1");
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ModelFile, TheWriterChecksByTheReadersRulesAMissingParameterAndAPlantOnlyModel) {
  const frfkit::test::TempDir dir;
  frf::ModelFile f = two_mass_file();
  f.parameters.pop_back();  // d_g
  try {
    frf::write_model_file(dir.file("m.json"), f);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("m.json") + ": parameters.d_g: missing");
  }
  f = two_mass_file();
  f.model = "multi_mass";
  try {
    frf::write_model_file(dir.file("m.json"), f);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("m.json") +
                                         ": model: an inverse model is two_mass or three_mass, got "
                                         "'multi_mass'");
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ModelFile, NonPositiveParameterIsNamedWithItsLine) {
  const frfkit::test::TempDir dir;
  std::ofstream(dir.file("m.json")) << "{\n  \"format\": \"frfkit.model/1\",\n"
                                       "  \"model\": \"two_mass\",\n  \"parameters\": {\n"
                                       "    \"J_m\": 0.006, \"J_g\": 0.03,\n"
                                       "    \"k_g\": 0, \"d_g\": 0.03}\n}\n";
  EXPECT_EQ(read_error(dir.file("m.json")),
            dir.file("m.json") + ":6: parameters.k_g: must be positive, got 0");
}

TEST(ModelFile, NegativeDampingIsNamed) {
  const frfkit::test::TempDir dir;
  std::ofstream(dir.file("m.json"))
      << R"({"format": "frfkit.model/1", "model": "three_mass", "parameters":)"
      << R"( {"J_m": 1, "J_g": 1, "J_l": 1, "k_g": 1, "k_l": 1, "d_g": 0, "d_l": -0.5}})";
  EXPECT_EQ(read_error(dir.file("m.json")),
            dir.file("m.json") + ":1: parameters.d_l: must not be negative, got -0.5");
}

TEST(ModelFile, PlantOnlyModelsAreNotInverseModels) {
  const frfkit::test::TempDir dir;
  const std::string multi = std::string(FRFKIT_DATASETS) + "/plants/thesis_appendix_d_n5.json";
  std::ifstream probe(multi);
  std::string line;
  std::size_t model_line = 0;
  for (std::size_t n = 1; std::getline(probe, line); ++n) {
    if (line.find("\"model\"") != std::string::npos) {
      model_line = n;
      break;
    }
  }
  ASSERT_GT(model_line, 0U);
  EXPECT_EQ(read_error(multi),
            multi + ":" + std::to_string(model_line) +
                ": model: multi_mass is a plant-only model, not an inverse model (two_mass or "
                "three_mass)");
  std::ofstream(dir.file("beam.json"))
      << "{\"format\": \"frfkit.model/1\",\n\"model\": \"beam_fem\", \"parameters\": {}}\n";
  EXPECT_EQ(read_error(dir.file("beam.json")),
            dir.file("beam.json") +
                ":2: model: beam_fem is a plant-only model, not an inverse model (two_mass or "
                "three_mass)");
}

TEST(ModelFile, WrongFormatIsReportedByThePlantReader) {
  const frfkit::test::TempDir dir;
  std::ofstream(dir.file("m.json")) << R"({"format": "frfkit.model/2", "model": "multi_mass"})";
  EXPECT_EQ(read_error(dir.file("m.json")),
            dir.file("m.json") + ":1: format: expected \"frfkit.model/1\", got \"frfkit.model/2\"");
}

TEST(ModelFile, ThesisPlantsReadAsInverseModels) {
  const match::InverseModel two =
      match::read_inverse_model(std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json");
  ASSERT_EQ(match::model_type(two), match::ModelType::two_mass);
  EXPECT_EQ(std::get<match::TwoMassParams>(two).J_m, 0.006);
  EXPECT_EQ(std::get<match::TwoMassParams>(two).J_g, 0.030);
  EXPECT_EQ(std::get<match::TwoMassParams>(two).k_g, 5.0);
  EXPECT_EQ(std::get<match::TwoMassParams>(two).d_g, 0.030);
  const match::InverseModel three =
      match::read_inverse_model(std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_10.json");
  ASSERT_EQ(match::model_type(three), match::ModelType::three_mass);
  const auto& p = std::get<match::ThreeMassParams>(three);
  EXPECT_EQ(p.J_m, 0.006);
  EXPECT_EQ(p.J_g, 0.030);
  EXPECT_EQ(p.J_l, 0.060);
  EXPECT_EQ(p.k_g, 5.0);
  EXPECT_EQ(p.k_l, 5.0);
  EXPECT_EQ(p.d_g, 0.030);
  EXPECT_EQ(p.d_l, 0.030);
}

}  // namespace
