// SPDX-License-Identifier: GPL-3.0-or-later
// A metadata value that is not a number is bad input, never an abort: every subcommand that
// reads a numeric metadata key exits 2 with one line naming the file, the line and the key,
// and writes nothing (docs/FORMATS.md §1, §2, §5).
#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::CliRun;
using frfkit::test::slurp;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";

class MetadataCli : public frfkit::test::CliTest {
 protected:
  // A 4 s chirp log of the thesis two-mass plant, with its `# sample_rate_hz` and
  // `# excitation` metadata (docs/FORMATS.md §1).
  fs::path good_log() const {
    const fs::path log = path("good.csv");
    EXPECT_EQ(
        run("simulate --plant " + kPlant + " --duration 4 --fade 0.5 -o " + log.string()).status,
        0);
    return log;
  }

  // `file` with the text `from` of its first line that has it replaced by `to`, written as
  // `name`; `line` is that line's number, counted from 1 at the top of the file.
  fs::path edited(const fs::path& file, const std::string& from, const std::string& to,
                  const std::string& name, std::size_t& line) const {
    std::istringstream in(slurp(file));
    std::ostringstream out;
    std::string text;
    line = 0;
    for (std::size_t n = 1; std::getline(in, text); ++n) {
      if (line == 0 && text.find(from) != std::string::npos) {
        text.replace(text.find(from), from.size(), to);
        line = n;
      }
      out << text << '\n';
    }
    EXPECT_NE(line, 0U) << from << " not in " << file;
    return write(name, out.str());
  }

  // An FRF of the good log, with its `# sample_rate_hz` (docs/FORMATS.md §2) set to `value`.
  fs::path frf_with_rate(const std::string& value, std::size_t& line) const {
    const fs::path frf = path("good_frf.csv");
    EXPECT_EQ(run("estimate " + good_log().string() + " -o " + frf.string()).status, 0);
    return edited(frf, "# sample_rate_hz: 1000", "# sample_rate_hz: " + value, "bad_frf.csv", line);
  }

  // A log whose `excitation` metadata says f0_hz=`value`.
  fs::path log_with_f0(const std::string& value, std::size_t& line) const {
    return edited(good_log(), "f0_hz=0.1", "f0_hz=" + value, "bad_f0.csv", line);
  }
};

std::string at(const fs::path& file, std::size_t line) {
  return file.string() + ":" + std::to_string(line);
}

// --band is checked against the Nyquist frequency of the FRF's sample_rate_hz.
TEST_F(MetadataCli, BandOnAnFrfWhoseSampleRateIsNotANumberIsBadInput) {
  std::size_t line = 0;
  const fs::path frf = frf_with_rate("n/a", line);
  for (const std::string command : {"features", "match"}) {
    const std::string model = command == "match" ? " --model two_mass" : "";
    expect_failure(command + " " + frf.string() + model + " --band 1:10", 2,
                   "frfkit " + command + ": " + at(frf, line) +
                       ": sample_rate_hz: must be a number, got 'n/a'");
  }
}

TEST_F(MetadataCli, MatchOnAnFrfWhoseSampleRateIsNotANumberIsOneLineOfBadInput) {
  std::size_t line = 0;
  const fs::path frf = frf_with_rate("n/a", line);
  const CliRun r = run("match " + frf.string() + " --model two_mass -o " + path("m.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("sample_rate_hz"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'n/a'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(path("m.json")));
}

TEST_F(MetadataCli, TextAroundANumberIsNotANumber) {
  std::size_t line = 0;
  const fs::path frf = frf_with_rate("1000 Hz", line);
  expect_failure(
      "features " + frf.string() + " --band 1:10", 2,
      "frfkit features: " + at(frf, line) + ": sample_rate_hz: must be a number, got '1000 Hz'");
}

TEST_F(MetadataCli, ALogWhoseSampleRateIsNotANumberIsBadInputForEveryReader) {
  std::size_t line = 0;
  const fs::path log =
      edited(good_log(), "# sample_rate_hz: 1000", "# sample_rate_hz: n/a", "bad_rate.csv", line);
  const std::string reason = at(log, line) + ": sample_rate_hz: 'n/a' is not a positive number";
  expect_failure("estimate " + log.string(), 2, "frfkit estimate: " + reason);
  expect_failure("identify " + log.string() + " --model two_mass", 2, "frfkit identify: " + reason);
  expect_failure("simulate --plant " + kPlant + " --excitation-file " + log.string(), 2,
                 "frfkit simulate: " + reason);
}

TEST_F(MetadataCli, AnExcitationBandThatIsNotANumberIsBadInputWhereTheBandIsRead) {
  std::size_t line = 0;
  const fs::path log = log_with_f0("abc", line);
  const std::string reason = at(log, line) + ": excitation: f0_hz must be a number, got 'abc'";
  expect_failure("estimate " + log.string() + " --estimator dft", 2, "frfkit estimate: " + reason);
  expect_failure("estimate " + log.string() + " --estimator lpm", 2, "frfkit estimate: " + reason);
  expect_failure("identify " + log.string() + " --model two_mass", 2, "frfkit identify: " + reason);
  // Welch reads it too: every estimator writes only the lines of the excited band.
  expect_failure("estimate " + log.string() + " --estimator h1", 2, "frfkit estimate: " + reason);
}

TEST_F(MetadataCli, JsonGivesTheSameReasonAsABadInputObject) {
  std::size_t line = 0;
  const fs::path frf = frf_with_rate("n/a", line);
  const CliRun r =
      run("features " + frf.string() + " --band 1:10 --json -o " + path("f.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out,
            "{\"command\":\"features\",\"reason\":\"" + at(frf, line) +
                ": sample_rate_hz: must be a number, got 'n/a'\",\"status\":\"bad_input\"}\n");
}

}  // namespace
