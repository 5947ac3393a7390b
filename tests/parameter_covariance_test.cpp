// SPDX-License-Identifier: GPL-3.0-or-later
// A model file's `covariance` read back (docs/FORMATS.md §4): what the writer writes, and a
// one-line FILE:LINE: FIELD error for each way it can be malformed.
#include <gtest/gtest.h>

#include <string>

#include "frf/error.hpp"
#include "match/parameter_covariance.hpp"

namespace {

std::string model_text(const std::string& covariance) {
  return "{\n  \"format\": \"frfkit.model/1\",\n  \"model\": \"two_mass\",\n"
         "  \"parameters\": {\"J_m\": 0.006, \"J_g\": 0.03, \"k_g\": 5, \"d_g\": 0.03},\n" +
         covariance + "\n}\n";
}

std::string error_of(const std::string& covariance) {
  try {
    static_cast<void>(match::parse_parameter_covariance(model_text(covariance), "m.json"));
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ParameterCovariance, TheWrittenObjectReadsBack) {
  const auto c = match::parse_parameter_covariance(
      model_text("  \"covariance\": {\"parameters\": [\"J_m\", \"k_g\"],\n"
                 "                 \"matrix\": [[4e-10, 1e-8], [1e-8, 1e-4]]}"),
      "m.json");
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->names, (std::vector<std::string>{"J_m", "k_g"}));
  EXPECT_EQ(c->matrix(0, 0), 4e-10);
  EXPECT_EQ(c->matrix(1, 0), 1e-8);
  EXPECT_EQ(c->matrix(1, 1), 1e-4);
}

TEST(ParameterCovariance, AModelWithoutOneHasNone) {
  EXPECT_FALSE(match::parse_parameter_covariance(model_text("  \"generator\": \"x\""), "m.json"));
}

TEST(ParameterCovariance, EachMalformedCovarianceNamesItsLineAndField) {
  EXPECT_EQ(error_of("  \"covariance\": [1]"),
            "m.json:5: covariance: must be an object {parameters, matrix}");
  EXPECT_EQ(error_of("  \"covariance\": {\n    \"parameters\": [\"J_m\", \"J_m\"],\n"
                     "    \"matrix\": [[1, 0], [0, 1]]}"),
            "m.json:6: covariance.parameters: names \"J_m\" twice");
  EXPECT_EQ(error_of("  \"covariance\": {\"parameters\": [\"J_m\", \"k_g\"],\n"
                     "    \"matrix\": [[1, 0], [0]]}"),
            "m.json:6: covariance.matrix: row 2 needs 2 numbers, got 1");
  EXPECT_EQ(error_of("  \"covariance\": {\"parameters\": [\"J_m\", \"k_g\"],\n"
                     "    \"matrix\": [[1, 0.5], [0.4, 1]]}"),
            "m.json:6: covariance.matrix: not symmetric at (2, 1)");
  EXPECT_EQ(error_of("  \"covariance\": {\"parameters\": [\"J_m\"],\n    \"matrix\": [[-1]]}"),
            "m.json:6: covariance.matrix: variance 1 is negative, -1");
  EXPECT_EQ(error_of("  \"covariance\": {\"parameters\": [\"J_m\"],\n    \"matrix\": [[\"x\"]]}"),
            "m.json:6: covariance.matrix: entry (1, 1) must be a finite number, got \"x\"");
  EXPECT_EQ(error_of("  \"covariance\": {\"parameters\": [\"J_m\", \"k_g\"],\n"
                     "    \"matrix\": [[1, 2], [2, 1]]}"),
            "m.json:6: covariance.matrix: not positive semi-definite (the correlations' "
            "eigenvalue -1)");
  EXPECT_EQ(error_of("  \"covariance\": {\"matrix\": [[1]]}"),
            "m.json:5: covariance.parameters: needs a non-empty array of parameter names");
}

}  // namespace
