// SPDX-License-Identifier: GPL-3.0-or-later
// frf::Metadata remembers where each entry was read; meta_number and swept_band name it
// when a value is not a number (docs/FORMATS.md §1, §2).
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/frf.hpp"
#include "frf/metadata.hpp"

namespace {

// An FRF read from text named "f.csv": line 1 format, 2 a comment, 3 rate, 4 excitation.
frf::Frf read(const std::string& rate, const std::string& excitation) {
  std::istringstream in("# format: frfkit.frf/1\n# a comment\n# sample_rate_hz: " + rate +
                        "\n# excitation: " + excitation + "\nfreq_hz,re,im\n1,1,0\n");
  return frf::read_frf(in, "f.csv");
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Metadata, AFileReadRemembersItsNameAndTheLineOfEachEntry) {
  const frf::Frf frf = read("1000", "chirp linear f0_hz=0.1 f1_hz=20");
  EXPECT_EQ(frf.metadata.file, "f.csv");
  EXPECT_EQ(frf.metadata.line("format"), 1U);
  EXPECT_EQ(frf.metadata.line("sample_rate_hz"), 3U);
  EXPECT_EQ(frf.metadata.line("excitation"), 4U);
  EXPECT_EQ(frf.metadata.line("hold"), 0U);
}

TEST(Metadata, MetaNumberReadsTheWholeValue) {
  const frf::Frf frf = read("+1e3", "x");
  EXPECT_EQ(frf::meta_number(frf.metadata, "sample_rate_hz"), 1000.0);
  EXPECT_EQ(frf::meta_number(frf.metadata, "hold"), std::nullopt);
}

TEST(Metadata, MetaNumberNamesFileLineKeyAndValue) {
  for (const std::string bad : {"n/a", "1000Hz", "1000 x", "nan", "inf", "0x10"}) {
    std::istringstream in("# format: frfkit.frf/1\n# sample_rate_hz: " + bad +
                          "\nfreq_hz,re,im\n1,1,0\n");
    const frf::Frf frf = frf::read_frf(in, "f.csv");
    const std::string value = frf::find_meta(frf.metadata, "sample_rate_hz").value_or("?");
    EXPECT_EQ(
        error_of([&] { static_cast<void>(frf::meta_number(frf.metadata, "sample_rate_hz")); }),
        "f.csv:2: sample_rate_hz: must be a number, got '" + value + "'")
        << bad;
  }
}

TEST(Metadata, SettingAValueForgetsItsLine) {
  frf::Frf frf = read("n/a", "x");
  frf.set_meta("sample_rate_hz", "oops");
  EXPECT_EQ(frf.metadata.line("sample_rate_hz"), 0U);
  EXPECT_EQ(error_of([&] { static_cast<void>(frf::meta_number(frf.metadata, "sample_rate_hz")); }),
            "f.csv: sample_rate_hz: must be a number, got 'oops'");
}

TEST(Metadata, InMemoryMetadataComparesAsItsEntries) {
  const frf::Frf frf = read("1000", "x");
  const frf::Metadata expected = {
      {"format", "frfkit.frf/1"}, {"sample_rate_hz", "1000"}, {"excitation", "x"}};
  EXPECT_EQ(frf.metadata, expected);
  EXPECT_EQ(frf::meta_number(expected, "sample_rate_hz"), 1000.0);
}

TEST(SweptBand, ReadsTheBandOfAChirpAMultisineAndAPlayback) {
  frf::ChirpOptions chirp;
  chirp.f0_hz = 0.25;
  chirp.f1_hz = 12.5;
  const frf::Metadata m = {{"excitation", frf::describe(chirp)}};
  EXPECT_EQ(frf::swept_band(m), std::make_pair(0.25, 12.5));
  const frf::Metadata playback = {{"excitation", "file e.csv (" + frf::describe(chirp) + ")"}};
  EXPECT_EQ(frf::swept_band(playback), std::make_pair(0.25, 12.5));
  const frf::Metadata multisine = {
      {"excitation", "multisine schroeder f0_hz=1 f1_hz=2 duration_s=10 lines=3"}};
  EXPECT_EQ(frf::swept_band(multisine), std::make_pair(1.0, 2.0));
}

TEST(SweptBand, NothingWithoutBothLimits) {
  EXPECT_EQ(frf::swept_band({}), std::nullopt);
  EXPECT_EQ(frf::swept_band({{"excitation", "file e.csv"}}), std::nullopt);
  EXPECT_EQ(frf::swept_band({{"excitation", "chirp f0_hz=1"}}), std::nullopt);
}

TEST(SweptBand, ALimitThatIsNotANumberNamesFileLineAndTheText) {
  const frf::Frf frf = read("1000", "chirp linear f0_hz=0.1 f1_hz=2O duration_s=4");
  EXPECT_EQ(error_of([&] { static_cast<void>(frf::swept_band(frf.metadata)); }),
            "f.csv:4: excitation: f1_hz must be a number, got '2O'");
}

}  // namespace
