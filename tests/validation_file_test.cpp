// SPDX-License-Identifier: GPL-3.0-or-later
// Trajectory files (docs/FORMATS.md §7) read strictly, and validation results (§6) written as
// specified: error figures only for a stable run.
#include "match/validation_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "frf/error.hpp"

namespace {

const std::string kGood = R"({"format": "frfkit.trajectory/1", "q0": 0.0, "q1": 1.0,
 "limits": [1.0, 5.0, 50.0, 1000.0], "extra_smoothing": 3, "settle_s": 4.5})";

// The message of the error parse_trajectory throws for `text`, or "" when it reads.
std::string error_of(const std::string& text) {
  try {
    match::ffw::parse_trajectory(text, "t.json");
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

std::string with(const std::string& from, const std::string& to) {
  std::string t = kGood;
  t.replace(t.find(from), from.size(), to);
  return t;
}

TEST(ValidationFile, TheFormatsExampleReadsAsTheDefaultMove) {
  const match::ffw::TrajectoryOptions t = match::ffw::parse_trajectory(kGood, "t.json");
  const match::ffw::TrajectoryOptions d{};
  EXPECT_EQ(t.q0, d.q0);
  EXPECT_EQ(t.q1, d.q1);
  EXPECT_EQ(t.limits, d.limits);
  EXPECT_EQ(t.extra_smoothing, d.extra_smoothing);
  EXPECT_EQ(t.settle_s, d.settle_s);
}

TEST(ValidationFile, BadTrajectoriesNameFileLineAndField) {
  EXPECT_EQ(error_of(with(", 1000.0]", "]")),
            "t.json:2: limits: needs 4 numbers (velocity, acceleration, jerk, snap), got 3");
  EXPECT_EQ(error_of(with("5.0,", "0,")),
            "t.json:2: limits[1]: must be positive and finite, got 0");
  EXPECT_EQ(error_of(with("[1.0", "[-1")),
            "t.json:2: limits[0]: must be positive and finite, got -1");
  EXPECT_EQ(error_of(with("\"q1\": 1.0", "\"q1\": 0")),
            "t.json:1: q1: must differ from q0 (no move)");
  EXPECT_EQ(error_of(with("\"extra_smoothing\": 3", "\"extra_smoothing\": -1")),
            "t.json:2: extra_smoothing: must be between 0 and 8, got -1");
  EXPECT_EQ(error_of(with("\"extra_smoothing\": 3", "\"extra_smoothing\": 2.5")),
            "t.json:2: extra_smoothing: must be a whole number, got 2.5");
  EXPECT_EQ(error_of(with("4.5", "-1")), "t.json:2: settle_s: must not be negative, got -1");
  EXPECT_EQ(error_of(with(", \"settle_s\": 4.5", "")), "t.json: settle_s: missing");
  EXPECT_EQ(error_of(with("\"q0\": 0.0", "\"q0\": \"a\"")),
            "t.json:1: q0: must be a number, got \"a\"");
  EXPECT_EQ(error_of(with("trajectory/1", "model/1")),
            "t.json:1: format: expected \"frfkit.trajectory/1\", got \"frfkit.model/1\"");
  EXPECT_EQ(error_of("{\n\"q0\": }"),
            "t.json:2: json: parse error at line 2, column 7: syntax error while parsing value - "
            "unexpected '}'; expected '[', '{', or a literal");
}

match::ffw::ValidationReport report(match::ffw::ValidationStatus status) {
  match::ffw::ValidationReport r{"three_mass", "two_mass", {}, {}, {}, {}};
  r.result.status = status;
  r.result.sample_rate_hz = 1000.0;
  r.result.duration_s = 6.0;
  r.result.max_error = {0.006, 0.026, 0.31};
  r.result.rms_error = {0.002, 0.008, 0.09};
  if (status == match::ffw::ValidationStatus::unstable) r.result.reason = "state 4 left its bound";
  return r;
}

TEST(ValidationFile, AStableResultHasFormats6FieldsInOrder) {
  const auto j = nlohmann::ordered_json::parse(
      match::ffw::validation_result_json(report(match::ffw::ValidationStatus::ok)));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "plant", "inverse", "feedforward",
                                            "compensation", "gains", "sample_rate_hz", "duration_s",
                                            "max_error", "rms_error", "status"}));
  EXPECT_EQ(j["format"], "frfkit.validation/1");
  EXPECT_EQ(j["feedforward"], "exact");
  EXPECT_EQ(j["gains"]["k_v"], 1.5);
  EXPECT_EQ(j["max_error"]["speed_rad_s"], 0.026);
  EXPECT_EQ(j["rms_error"]["acceleration_rad_s2"], 0.09);
  EXPECT_EQ(j["status"], "ok");
}

TEST(ValidationFile, AnUnstableResultHasItsReasonAndNoErrorFigures) {
  const auto j = nlohmann::json::parse(
      match::ffw::validation_result_json(report(match::ffw::ValidationStatus::unstable)));
  EXPECT_EQ(j["status"], "unstable");
  EXPECT_EQ(j["reason"], "state 4 left its bound");
  EXPECT_FALSE(j.contains("max_error"));
  EXPECT_FALSE(j.contains("rms_error"));
}

TEST(ValidationFile, ThesisGainsFollowThePlantType) {
  for (const char* m : {"two_mass", "three_mass"}) EXPECT_EQ(match::ffw::thesis_gains(m).k_v, 1.5);
  for (const char* m : {"multi_mass", "beam_fem"}) {
    const match::ffw::ServoGains g = match::ffw::thesis_gains(m);
    EXPECT_EQ(g.k_p, 0.3);
    EXPECT_EQ(g.k_v, 0.3);
    EXPECT_EQ(g.T_i, 3.0);
  }
  EXPECT_EQ(match::ffw::inverse_name(std::nullopt), "none");
  EXPECT_EQ(match::ffw::inverse_name(match::InverseModel{match::ThreeMassParams{}}), "three_mass");
}

}  // namespace
