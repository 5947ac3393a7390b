// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit identify` on a drive logger's file: no metadata, a time column
// named `time`, the torque as a current and the angle in encoder counts (docs/FORMATS.md §1,
// "Logger-style files"; §5, the estimate flags --time, --fs, --output-quantity).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
// The logged units back to SI: 0.5 N·m/A, 2π/4096 rad per count.
const std::string kUnits =
    " --input iq --input-scale 0.5 --output enc --output-scale 1.5339807878856412e-03";

class IdentifyLoggerCli : public frfkit::test::CliTest {
 protected:
  // A 30 s 0.1–20 Hz chirp on the thesis two-mass plant (zoh) as a drive's logger writes it:
  // time,iq,enc, whole counts of a 4096-count encoder; `layout` replaces the logger's layout.
  fs::path logger_log(const std::string& layout =
                          "--no-metadata --columns t,tau_m,pos_m "
                          "--rename t=time,tau_m=iq,pos_m=enc") const {
    fs::path log = path("logger.csv");
    EXPECT_EQ(run("simulate --plant " + kPlant + " --duration 30 --encoder-counts 4096 " + layout +
                  " --scale tau_m=0.5,pos_m=1.5339807878856412e-03 -o " + log.string())
                  .status,
              0);
    return log;
  }

  // identify two_mass with `args`; expects success and each parameter within `tolerance`
  // (relative) of the plant's.
  void expect_identified(const std::string& args, double tolerance) const {
    const frfkit::test::CliRun r =
        run("identify " + args + " --model two_mass --band 0.2:15 -o " + path("m.json").string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto truth = nlohmann::json::parse(slurp(kPlant))["parameters"];
    const auto got = nlohmann::json::parse(slurp(path("m.json")))["parameters"];
    for (const auto& [name, value] : truth.items()) {
      EXPECT_NEAR(got[name].get<double>(), value.get<double>(), tolerance * value.get<double>())
          << name;
    }
  }
};

// The angle is estimated through its second difference, its half-sample delay under the zoh
// removed (docs/MATH.md §6.5): worst parameter error measured 0.04 % (d_g; it was 3.6 % with
// h1 and 4.0 % with the LPM on the angle itself). Welch's H1 with 8192-sample segments cannot
// resolve the 2 Hz notch (half-power width 0.16 Hz, lines 0.12 Hz apart): d_g comes out 9.6 %
// low, so these tests take the default estimator.
TEST_F(IdentifyLoggerCli, FsGivesTheRateOfALogWithoutMetadataAndItsTimeColumnIsIgnored) {
  const auto log = logger_log();
  expect_identified(log.string() + " --fs 1000" + kUnits + " --output-quantity position", 0.001);
}

TEST_F(IdentifyLoggerCli, TimeNamesTheTimeColumn) {
  const auto log = logger_log();
  expect_identified(log.string() + " --time time" + kUnits + " --output-quantity position", 0.001);
}

TEST_F(IdentifyLoggerCli, LpmWithoutExcitationMetadataUsesTheLinesBelowNyquist) {
  const auto log = logger_log();
  expect_identified(log.string() + " --time time" + kUnits + " --output-quantity position", 0.001);
}

TEST_F(IdentifyLoggerCli, OutputOfAnotherNameNeedsItsQuantity) {
  const auto log = logger_log();
  expect_failure("identify " + log.string() + " --model two_mass --time time" + kUnits, 2,
                 "frfkit identify: --output-quantity: needed for column 'enc' (not acc_m, vel_m, "
                 "pos_m or their _l): acceleration, velocity or position");
}

TEST_F(IdentifyLoggerCli, OutputQuantityMustNotContradictTheColumnName) {
  const auto log = logger_log("--columns t,tau_m,pos_m");
  expect_failure("identify " + log.string() +
                     " --model two_mass --input-scale 0.5 --output pos_m --output-scale "
                     "1.5339807878856412e-03 --output-quantity velocity",
                 2,
                 "frfkit identify: --output-quantity: velocity contradicts column 'pos_m', a "
                 "position");
}

TEST_F(IdentifyLoggerCli, FsIsCheckedAgainstTheTimeColumn) {
  const auto log = logger_log();
  expect_failure("identify " + log.string() + " --model two_mass --time time --fs 999" + kUnits +
                     " --output-quantity position",
                 2,
                 "frfkit identify: --fs: 999 Hz disagrees with the time column of " + log.string() +
                     " (1000 Hz)");
  expect_identified(
      log.string() + " --time time --fs 1000" + kUnits + " --output-quantity position", 0.001);
}

TEST_F(IdentifyLoggerCli, FsIsCheckedAgainstTheSampleRateMetadata) {
  const auto log = logger_log("--columns tau_m,pos_m");
  expect_failure("identify " + log.string() +
                     " --model two_mass --fs 500 --input-scale 0.5 --output-scale "
                     "1.5339807878856412e-03",
                 2,
                 "frfkit identify: --fs: 500 Hz disagrees with the sample_rate_hz of " +
                     log.string() + " (1000 Hz)");
}

TEST_F(IdentifyLoggerCli, FsMustBePositive) {
  const auto log = logger_log();
  expect_failure("identify " + log.string() + " --model two_mass --fs 0" + kUnits +
                     " --output-quantity position",
                 2, "frfkit identify: --fs: must be positive and finite, got 0");
}

TEST_F(IdentifyLoggerCli, TimeColumnMustBeThereAndAlone) {
  const auto log = logger_log();
  expect_failure("identify " + log.string() + " --model two_mass --time clock" + kUnits +
                     " --output-quantity position",
                 2, "frfkit identify: " + log.string() + ":1: header: missing column 'clock'");
  std::string text = "t,time,iq,enc\n";
  for (int k = 0; k < 100; ++k) {
    text += std::to_string(k) + "," + std::to_string(k) + "," + std::to_string(k % 7) + ",0\n";
  }
  const auto both = write("both.csv", text);
  expect_failure(
      "identify " + both.string() + " --model two_mass --time time" + kUnits +
          " --output-quantity position",
      2,
      "frfkit identify: " + both.string() + ":1: header: column 't' beside the time column 'time'");
}

}  // namespace
