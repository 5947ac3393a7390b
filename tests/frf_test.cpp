// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdlib>  // mkdtemp (POSIX)
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "frf/error.hpp"
#include "frf/frf.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

using Pairs = std::vector<std::pair<std::string, std::string>>;

using frfkit::test::TempDir;

frf::Frf parse(const std::string& text) {
  std::istringstream in(text);
  return frf::read_frf(in, "frf.csv");
}

/// what() of the InputError that reading `text` as "frf.csv" throws.
std::string read_error(const std::string& text) {
  try {
    parse(text);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// A double with a random sign, all 52 mantissa bits random and a decimal exponent in
/// [-300, 300], so |G| and 20 log10 |G| stay finite while the digits are as awkward as they get.
double awkward(std::mt19937_64& random) {
  const double mantissa = std::bit_cast<double>((random() >> 12) | 0x3FF0000000000000ULL);
  const auto exponent = static_cast<int>(random() % 601) - 300;
  return ((random() & 1U) != 0 ? -1.0 : 1.0) * mantissa * std::pow(10.0, exponent);
}

/// An FRF with every field filled by values that need all 17 digits to read back.
frf::Frf awkward_frf(std::size_t lines, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  frf::Frf frf;
  frf.set_meta("input", "tau_m");
  frf.set_meta("output", "acc_m");
  frf.set_meta("estimator", "h1");
  frf.set_meta("sample_rate_hz", "1000");
  frf.set_meta("note", "");
  double f = 1.0 / 3.0;
  for (std::size_t k = 0; k < lines; ++k) {
    frf.freq_hz.push_back(f);
    f = std::nextafter(f, 1e9) + unit(random);
    frf.G.emplace_back(awkward(random), k == 0 ? -0.0 : awkward(random));
    frf.coherence.push_back(k == 0 ? 0.0 : (k == 1 ? 1.0 : unit(random)));
    frf.std_re.push_back(k == 0 ? 0.0 : std::abs(awkward(random)));
    frf.std_im.push_back(k == 0 ? std::numeric_limits<double>::denorm_min()
                                : std::abs(awkward(random)));
  }
  return frf;
}

void expect_bit_exact(const std::vector<double>& want, const std::vector<double>& got,
                      const std::string& what, std::uint64_t seed) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t k = 0; k < want.size(); ++k) {
    ASSERT_EQ(bits(got[k]), bits(want[k]))
        << "seed " << seed << ", " << what << ", line " << k << ": wrote "
        << frf::format_double(want[k]) << ", read " << frf::format_double(got[k]);
  }
}

// ---------------------------------------------------------------- round trip

TEST(FrfWrite, ReadFrfGivesBackWhatWriteFrfWroteBitForBit) {
  const std::uint64_t seed = 20240502;
  const TempDir dir;
  const frf::Frf frf = awkward_frf(2000, seed);
  frf::write_frf(dir.file("frf.csv"), frf);
  const frf::Frf back = frf::read_frf(dir.file("frf.csv"));

  Pairs want = {{"format", "frfkit.frf/1"}};
  want.insert(want.end(), frf.metadata.begin(), frf.metadata.end());
  EXPECT_EQ(back.metadata, want);
  expect_bit_exact(frf.freq_hz, back.freq_hz, "freq_hz", seed);
  ASSERT_EQ(back.G.size(), frf.G.size());
  std::vector<double> re;
  std::vector<double> im;
  std::vector<double> back_re;
  std::vector<double> back_im;
  for (std::size_t k = 0; k < frf.G.size(); ++k) {
    re.push_back(frf.G[k].real());
    im.push_back(frf.G[k].imag());
    back_re.push_back(back.G[k].real());
    back_im.push_back(back.G[k].imag());
  }
  expect_bit_exact(re, back_re, "re", seed);
  expect_bit_exact(im, back_im, "im", seed);
  expect_bit_exact(frf.coherence, back.coherence, "coherence", seed);
  expect_bit_exact(frf.std_re, back.std_re, "std_re", seed);
  expect_bit_exact(frf.std_im, back.std_im, "std_im", seed);
}

TEST(FrfWrite, WithoutCoherenceOrStdReadsBackCoherenceOneAndNoStd) {
  const TempDir dir;
  frf::Frf frf;
  frf.freq_hz = {1.0, 2.0};
  frf.G = {{1.0, -0.5}, {0.25, 0.0}};
  frf::write_frf(dir.file("frf.csv"), frf);
  const frf::Frf back = frf::read_frf(dir.file("frf.csv"));
  EXPECT_EQ(back.metadata, (Pairs{{"format", "frfkit.frf/1"}}));
  EXPECT_EQ(back.freq_hz, frf.freq_hz);
  EXPECT_EQ(back.G, frf.G);
  EXPECT_EQ(back.coherence, (std::vector<double>{1.0, 1.0}));
  EXPECT_TRUE(back.std_re.empty());
  EXPECT_TRUE(back.std_im.empty());
}

// ---------------------------------------------------------------- reading

TEST(FrfRead, ReadsTheExampleOfFormatsSection2) {
  const frf::Frf frf = parse(
      "# format: frfkit.frf/1\n"
      "# input: tau_m\n"
      "# output: acc_m\n"
      "# estimator: h1\n"
      "freq_hz,re,im,mag_db,phase_deg,coherence\n"
      "0.1220703125,27.61,-0.0123,28.82,-0.0255,0.9991\n");
  EXPECT_EQ(frf.metadata, (Pairs{{"format", "frfkit.frf/1"},
                                 {"input", "tau_m"},
                                 {"output", "acc_m"},
                                 {"estimator", "h1"}}));
  EXPECT_EQ(frf.freq_hz, (std::vector<double>{0.1220703125}));
  EXPECT_EQ(frf.G, (std::vector<std::complex<double>>{{27.61, -0.0123}}));
  EXPECT_EQ(frf.coherence, (std::vector<double>{0.9991}));
  EXPECT_TRUE(frf.std_re.empty());
  EXPECT_TRUE(frf.std_im.empty());
}

TEST(FrfRead, AcceptsAnyColumnOrderAndIgnoresUnknownColumns) {
  const frf::Frf frf = parse(
      "std_im,extra,im,phase_deg,coherence,freq_hz,std_re,re,mag_db\n"
      "0.5,99,-2,1e9,0.25,1.5,0.125,3,-7\n"
      "0.75,98,-4,1e9,1,2.5,0,5,-7\n");
  EXPECT_EQ(frf.freq_hz, (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(frf.G, (std::vector<std::complex<double>>{{3.0, -2.0}, {5.0, -4.0}}));
  EXPECT_EQ(frf.coherence, (std::vector<double>{0.25, 1.0}));
  EXPECT_EQ(frf.std_re, (std::vector<double>{0.125, 0.0}));
  EXPECT_EQ(frf.std_im, (std::vector<double>{0.5, 0.75}));
}

TEST(FrfRead, AcceptsAFileWithoutFormatOrOptionalColumns) {
  const frf::Frf frf = parse("freq_hz,re,im\n1,2,3\n");
  EXPECT_TRUE(frf.metadata.empty());
  EXPECT_EQ(frf.G, (std::vector<std::complex<double>>{{2.0, 3.0}}));
  EXPECT_TRUE(frf.coherence.empty());
}

TEST(FrfRead, ReadsCrlfFiles) {
  const frf::Frf frf =
      parse("# format: frfkit.frf/1\r\n# window: hann\r\nfreq_hz,re,im\r\n1,2,3\r\n2,4,5\r\n\r\n");
  EXPECT_EQ(frf.metadata, (Pairs{{"format", "frfkit.frf/1"}, {"window", "hann"}}));
  EXPECT_EQ(frf.freq_hz, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(frf.G, (std::vector<std::complex<double>>{{2.0, 3.0}, {4.0, 5.0}}));
  EXPECT_EQ(read_error("# c\r\nfreq_hz,re,im\r\n1,2,3\r\n2,4,\r\n"), "frf.csv:4: im: empty field");
}

TEST(FrfRead, CountsCommentLinesInLineNumbers) {
  EXPECT_EQ(read_error("# format: frfkit.frf/1\n"
                       "# estimator: h1\n"
                       "freq_hz,re,im\n"
                       "1,2,3\n"
                       "# a comment between rows\n"
                       "2,abc,3\n"),
            "frf.csv:6: re: 'abc' is not a number");
}

TEST(FrfRead, AcceptsCoherenceZeroAndOne) {
  EXPECT_EQ(parse("freq_hz,re,im,coherence\n1,0,0,0\n2,0,0,1\n").coherence,
            (std::vector<double>{0.0, 1.0}));
}

// ---------------------------------------------------------------- reading: errors

TEST(FrfError, MissingFileNamesTheSystemReason) {
  const TempDir dir;
  const std::string path = dir.file("nope.csv");
  try {
    frf::read_frf(path);
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": file: cannot open: No such file or directory");
  }
}

TEST(FrfError, MissingRequiredColumnIsNamedAtTheHeaderLine) {
  EXPECT_EQ(read_error("# format: frfkit.frf/1\n"
                       "# input: tau_m\n"
                       "# output: acc_m\n"
                       "# estimator: h1\n"
                       "freq_hz,im,mag_db,phase_deg,coherence\n"
                       "1,2,3,4,0.5\n"),
            "frf.csv:5: header: missing column 're'");
  EXPECT_EQ(read_error("re,im\n1,2\n"), "frf.csv:1: header: missing column 'freq_hz'");
  EXPECT_EQ(read_error("freq_hz,re\n1,2\n"), "frf.csv:1: header: missing column 'im'");
}

TEST(FrfError, FrequenciesThatRepeat) {
  EXPECT_EQ(read_error("# format: frfkit.frf/1\n"
                       "# input: tau_m\n"
                       "# output: acc_m\n"
                       "freq_hz,re,im\n"
                       "1,0,0\n"
                       "1.5,0,0\n"
                       "# a comment\n"
                       "2.5,0,0\n"
                       "2.5,0,0\n"),
            "frf.csv:9: freq_hz: frequencies do not increase (2.5 after 2.5)");
}

TEST(FrfError, FrequenciesThatDecrease) {
  EXPECT_EQ(read_error("freq_hz,re,im\n1,0,0\n3,0,0\n2,0,0\n"),
            "frf.csv:4: freq_hz: frequencies do not increase (2 after 3)");
}

TEST(FrfError, FrequencyThatIsNotPositive) {
  EXPECT_EQ(read_error("freq_hz,re,im\n0,0,0\n1,0,0\n"),
            "frf.csv:2: freq_hz: frequency 0 is not positive");
  EXPECT_EQ(read_error("# c\nfreq_hz,re,im\n-2,0,0\n-1,0,0\n"),
            "frf.csv:3: freq_hz: frequency -2 is not positive");
}

TEST(FrfError, CoherenceOutsideZeroToOne) {
  EXPECT_EQ(read_error("freq_hz,re,im,coherence\n1,0,0,0.5\n2,0,0,1.5\n"),
            "frf.csv:3: coherence: coherence 1.5 is outside [0, 1]");
  EXPECT_EQ(read_error("# c\nfreq_hz,coherence,re,im\n1,-0.25,0,0\n"),
            "frf.csv:3: coherence: coherence -0.25 is outside [0, 1]");
}

TEST(FrfError, NegativeStandardDeviation) {
  EXPECT_EQ(read_error("freq_hz,re,im,std_re,std_im\n1,0,0,0,0\n2,0,0,-0.5,0\n"),
            "frf.csv:3: std_re: standard deviation -0.5 is negative");
  EXPECT_EQ(read_error("freq_hz,re,im,std_re,std_im\n1,0,0,0,-1e-300\n"),
            "frf.csv:2: std_im: standard deviation -1e-300 is negative");
}

TEST(FrfError, WrongFormat) {
  EXPECT_EQ(read_error("# estimator: h1\n# format: frfkit.log/1\nfreq_hz,re,im\n1,0,0\n"),
            "frf.csv:2: format: unsupported format 'frfkit.log/1' (expected frfkit.frf/1)");
}

TEST(FrfError, HeaderWithoutDataRows) {
  EXPECT_EQ(read_error("# format: frfkit.frf/1\nfreq_hz,re,im\n"),
            "frf.csv: file: no data rows after the header (line 2)");
  EXPECT_EQ(read_error(""), "frf.csv: file: no header line (the file is empty or only comments)");
}

TEST(FrfError, MalformedRowsAreRejectedAsInATimeLog) {
  EXPECT_EQ(read_error("freq_hz,re,im\n1,0\n"), "frf.csv:2: row: expected 3 fields, got 2");
  EXPECT_EQ(read_error("freq_hz,re,im\n1,nan,0\n"), "frf.csv:2: re: nan is not a finite number");
  EXPECT_EQ(read_error("freq_hz,re,im,mag_db\n1,0,0,-inf\n"),
            "frf.csv:2: mag_db: -inf is not a finite number");
}

}  // namespace

namespace {

std::string band_error(double lo, double hi) {
  try {
    frf::check_band_option(lo, hi);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FrfBand, CheckBandOptionNamesTheRuleAndTheValues) {
  EXPECT_EQ(band_error(0.0, 0.0), "");  // the whole FRF
  EXPECT_EQ(band_error(0.2, 20.0), "");
  EXPECT_EQ(band_error(0.0, 20.0), "");
  EXPECT_EQ(band_error(5.0, 2.0), "--band: LO must be below HI, got 5:2");
  EXPECT_EQ(band_error(3.0, 3.0), "--band: LO must be below HI, got 3:3");
  EXPECT_EQ(band_error(-1.0, 5.0), "--band: the limits must be finite and non-negative, got -1:5");
  EXPECT_EQ(band_error(1.0, std::numeric_limits<double>::infinity()),
            "--band: the limits must be finite and non-negative, got 1:inf");
}
