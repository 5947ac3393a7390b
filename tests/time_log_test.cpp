// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>  // mkdtemp (POSIX)
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "frf/error.hpp"
#include "frf/time_log.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

using frfkit::test::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

frf::TimeLog parse(const std::string& text, const frf::ReadLogOptions& options = {}) {
  std::istringstream in(text);
  return frf::read_log(in, "log.csv", options);
}

/// what() of the InputError that reading `text` as "log.csv" throws.
std::string read_error(const std::string& text, const frf::ReadLogOptions& options = {}) {
  try {
    parse(text, options);
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string write_to_string(const frf::TimeLog& log) {
  std::ostringstream out;
  frf::write_log(out, log);
  return out.str();
}

// ---------------------------------------------------------------- the TimeLog struct

TEST(TimeLog, ColumnThrowsOutOfRangeNamingTheColumn) {
  frf::TimeLog log;
  log.add_column("t", {0.0, 0.001});
  try {
    static_cast<void>(log.column("acc_m"));
    FAIL() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_EQ(std::string(e.what()), "TimeLog: no column 'acc_m'");
  }
}

TEST(TimeLog, AddColumnAppendsNewNamesAndReplacesExistingOnes) {
  frf::TimeLog log;
  log.add_column("t", {0.0, 1.0});
  log.add_column("x", {2.0, 3.0});
  log.add_column("t", {5.0, 6.0});
  EXPECT_EQ(log.names, (std::vector<std::string>{"t", "x"}));
  EXPECT_EQ(log.column("t"), (std::vector<double>{5.0, 6.0}));
  EXPECT_EQ(log.column("x"), (std::vector<double>{2.0, 3.0}));
  EXPECT_EQ(log.rows(), 2U);
  EXPECT_TRUE(log.has("x"));
  EXPECT_FALSE(log.has("y"));
}

TEST(TimeLog, AddColumnRejectsAColumnOfAnotherLength) {
  frf::TimeLog log;
  log.add_column("t", {0.0, 1.0});
  EXPECT_THROW(log.add_column("x", {1.0}), std::invalid_argument);
  EXPECT_NO_THROW(log.add_column("t", {0.0, 1.0, 2.0}));  // the only column may change length
}

TEST(TimeLog, SetMetaReplacesInPlaceOrAppends) {
  frf::TimeLog log;
  log.set_meta("a", "1");
  log.set_meta("b", "2");
  log.set_meta("a", "3");
  using Pairs = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(log.metadata, (Pairs{{"a", "3"}, {"b", "2"}}));
  EXPECT_EQ(log.meta("a"), "3");
  EXPECT_EQ(log.meta("c"), std::nullopt);
}

// ---------------------------------------------------------------- reading

TEST(TimeLogRead, ReadsMetadataHeaderAndRows) {
  const frf::TimeLog log = parse(
      "# format: frfkit.log/1\n"
      "# sample_rate_hz: 1000\n"
      "# a plain comment\n"
      "# plant:  thesis-fig-2.7 two_mass \n"
      "# excitation: chirp linear f0_hz=0.1 f1_hz=20\n"
      " t , tau_m,acc_m\n"
      "0,0,0\n"
      " 0.001 ,\t7.76442e-10,-1.29407e-07\n"
      "0.002,6.2218e-09,1.03627e-06\n");
  using Pairs = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(log.metadata, (Pairs{{"format", "frfkit.log/1"},
                                 {"sample_rate_hz", "1000"},
                                 {"plant", "thesis-fig-2.7 two_mass"},
                                 {"excitation", "chirp linear f0_hz=0.1 f1_hz=20"}}));
  EXPECT_EQ(log.names, (std::vector<std::string>{"t", "tau_m", "acc_m"}));
  ASSERT_EQ(log.rows(), 3U);
  EXPECT_EQ(log.column("t"), (std::vector<double>{0.0, 0.001, 0.002}));
  EXPECT_EQ(log.column("tau_m"), (std::vector<double>{0.0, 7.76442e-10, 6.2218e-09}));
  EXPECT_EQ(log.column("acc_m"), (std::vector<double>{0.0, -1.29407e-07, 1.03627e-06}));
}

TEST(TimeLogRead, LaterDuplicateMetadataKeyReplacesTheValue) {
  const frf::TimeLog log = parse("# hold: zoh\n# x: 1\n# hold: foh\nt\n0\n1\n");
  using Pairs = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(log.metadata, (Pairs{{"hold", "foh"}, {"x", "1"}}));
}

TEST(TimeLogRead, CountsCommentAndMetadataLinesInLineNumbers) {
  EXPECT_EQ(read_error("# format: frfkit.log/1\n"
                       "# sample_rate_hz: 1000\n"
                       "# hold: zoh\n"
                       "t,acc_m\n"
                       "0,1\n"
                       "# a comment between rows\n"
                       "0.001,abc\n"),
            "log.csv:7: acc_m: 'abc' is not a number");
}

TEST(TimeLogRead, ReadsCrlfFiles) {
  const frf::TimeLog log =
      parse("# format: frfkit.log/1\r\n# hold: foh\r\nt,x\r\n0,1\r\n0.5,2\r\n");
  EXPECT_EQ(log.meta("hold"), "foh");
  EXPECT_EQ(log.names, (std::vector<std::string>{"t", "x"}));
  EXPECT_EQ(log.column("x"), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(read_error("# c\r\nt,x\r\n0,1\r\n0.5,\r\n"), "log.csv:4: x: empty field");
}

TEST(TimeLogRead, AcceptsALastLineWithoutNewline) {
  EXPECT_EQ(parse("t,x\n0,1\n1,2").column("x"), (std::vector<double>{1.0, 2.0}));
}

TEST(TimeLogRead, AcceptsAnEmptyLineAtTheEnd) {
  EXPECT_EQ(parse("t,x\n0,1\n1,2\n\n").rows(), 2U);
  EXPECT_EQ(parse("t,x\r\n0,1\r\n1,2\r\n\r\n").rows(), 2U);
}

TEST(TimeLogRead, RejectsAnEmptyLineInTheMiddle) {
  EXPECT_EQ(read_error("t,x\n0,1\n\n1,2\n"),
            "log.csv:3: row: empty line (allowed only at the end of the file)");
}

TEST(TimeLogRead, AcceptsALogWithoutTimeWhenSampleRateIsGiven) {
  const frf::TimeLog log = parse("# sample_rate_hz: 1000\ntau_m,acc_m\n1,2\n3,4\n");
  EXPECT_FALSE(log.has("t"));
  EXPECT_EQ(log.rows(), 2U);
}

TEST(TimeLogRead, AcceptsTimeJitterBelowTheLimit) {
  std::string text = "t\n";
  for (int k = 0; k < 100; ++k) {
    const double t = k * 1e-3 + (k == 50 ? 2e-10 : 0.0);  // 2e-7 of the step
    text += frf::format_double(t) + "\n";
  }
  EXPECT_EQ(parse(text).rows(), 100U);
}

TEST(TimeLogRead, UnevenTimeIsAcceptedWithoutRequireEvenTime) {
  const frf::TimeLog log = parse("t,x\n0,0\n1,0\n2,0\n4,0\n", {.require_even_time = false});
  EXPECT_EQ(log.column("t"), (std::vector<double>{0.0, 1.0, 2.0, 4.0}));
}

TEST(TimeLogRead, ReadsAFileByPath) {
  const TempDir dir;
  spit(dir.file("log.csv"), "# sample_rate_hz: 2\nt,x\n0,1\n0.5,2\n");
  EXPECT_EQ(frf::read_log(dir.file("log.csv")).column("x"), (std::vector<double>{1.0, 2.0}));
}

TEST(TimeLogRead, ReadsRowsLongerThanTheReadBuffer) {
  // A header wider than the reader's 1 MiB chunk and many rows across chunk boundaries.
  const int columns = 40000;
  std::string text = "t";
  for (int i = 0; i < columns; ++i) text += ",a_rather_long_column_name_" + std::to_string(i);
  text += '\n';
  for (int r = 0; r < 3; ++r) {
    text += std::to_string(r);
    for (int i = 0; i < columns; ++i) text += ",0.0001220703125";
    text += '\n';
  }
  ASSERT_GT(text.size(), std::size_t{3} << 20);
  const frf::TimeLog log = parse(text);
  ASSERT_EQ(log.names.size(), static_cast<std::size_t>(columns) + 1);
  EXPECT_EQ(log.rows(), 3U);
  EXPECT_EQ(log.column("a_rather_long_column_name_39999"),
            (std::vector<double>{0.0001220703125, 0.0001220703125, 0.0001220703125}));
}

TEST(TimeLogRead, AcceptsALeadingPlusAndBlanksAroundNumbers) {
  EXPECT_EQ(parse("t,x\n0, +1.5 \n1,\t-2e0\n").column("x"), (std::vector<double>{1.5, -2.0}));
}

/// A stream that cannot tell its position or seek, as a pipe.
class UnseekableBuffer : public std::stringbuf {
 public:
  using std::stringbuf::stringbuf;

 protected:
  pos_type seekoff(off_type, std::ios_base::seekdir, std::ios_base::openmode) override {
    return {off_type(-1)};
  }
  pos_type seekpos(pos_type, std::ios_base::openmode) override { return {off_type(-1)}; }
};

TEST(TimeLogRead, ReadsManyRowsThatGrowLongerFromSeekableAndUnseekableStreams) {
  // Long rows first, so that the reader's estimate of the rows to come from the first ones is
  // too small and it has to reserve again; a comment in the middle shifts the line numbers.
  std::string text = "# sample_rate_hz: 1\nt,x\n";
  std::vector<double> x;
  for (int k = 0; k < 30000; ++k) {
    if (k == 20000) text += "# a comment between rows\n";
    x.push_back(k < 5000 ? 0.1234567890123456 * k : 1.0);
    text += std::to_string(k) + "," + frf::format_double(x.back()) + "\n";
  }
  const frf::TimeLog seekable = parse(text);
  UnseekableBuffer buffer(text);
  std::istream unseekable(&buffer);
  ASSERT_EQ(unseekable.tellg(), std::istream::pos_type(-1));
  const frf::TimeLog piped = frf::read_log(unseekable, "log.csv");
  EXPECT_EQ(seekable.column("x"), x);
  EXPECT_EQ(piped.column("x"), x);
  EXPECT_EQ(seekable.rows(), 30000U);
  EXPECT_EQ(piped.column("t"), seekable.column("t"));
  EXPECT_EQ(read_error(text + "30000,abc\n"), "log.csv:30004: x: 'abc' is not a number");
}

TEST(TimeLogRead, LargeFileByPathEqualsTheStreamReadValuesAndErrors) {
  // Above 8 MiB read_log(path) parses the rows in chunks on several threads (csv_table_test.cpp
  // places errors at the chunk boundaries); the log and the error are those of the stream.
  std::string text = "# format: frfkit.log/1\n# hold: zoh\nt,tau_m,acc_m\n";
  for (int k = 0; k < 200000; ++k) {
    text += frf::format_double(k / 1000.0) + "," + frf::format_double(std::sin(0.01 * k)) + "," +
            frf::format_double(std::cos(0.37 * k)) + "\n";
  }
  ASSERT_GT(text.size(), std::size_t{8} << 20);
  const TempDir dir;
  spit(dir.file("log.csv"), text);
  const frf::TimeLog by_path = frf::read_log(dir.file("log.csv"));
  const frf::TimeLog by_stream = parse(text);
  EXPECT_EQ(by_path.metadata, by_stream.metadata);
  EXPECT_EQ(by_path.names, by_stream.names);
  EXPECT_TRUE(by_path.columns == by_stream.columns);
  EXPECT_EQ(by_path.rows(), 200000U);

  const std::size_t late = text.find('\n', text.size() * 3 / 4) + 1;
  text.replace(late, text.find(',', late) - late, "0");
  spit(dir.file("log.csv"), text);
  const std::string expected = read_error(text);
  EXPECT_TRUE(expected.starts_with("log.csv:")) << expected;
  try {
    frf::read_log(dir.file("log.csv"));
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("log.csv") + expected.substr(7));
  }
}

// ---------------------------------------------------------------- reading: errors

TEST(TimeLogError, MissingFileNamesTheSystemReason) {
  const TempDir dir;
  const std::string path = dir.file("nope.csv");
  try {
    frf::read_log(path);
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": file: cannot open: No such file or directory");
  }
}

TEST(TimeLogError, NanIsNotAFiniteNumber) {
  EXPECT_EQ(read_error("# format: frfkit.log/1\nt,acc_m\n0,1\n1,2\n2,nan\n"),
            "log.csv:5: acc_m: nan is not a finite number");
  EXPECT_EQ(read_error("t,acc_m\n0,NaN\n"), "log.csv:2: acc_m: NaN is not a finite number");
}

TEST(TimeLogError, InfIsNotAFiniteNumber) {
  EXPECT_EQ(read_error("t,acc_m\n0,inf\n"), "log.csv:2: acc_m: inf is not a finite number");
  EXPECT_EQ(read_error("t,acc_m\n0,-Infinity\n"),
            "log.csv:2: acc_m: -Infinity is not a finite number");
}

TEST(TimeLogError, NumberOutOfDoubleRange) {
  EXPECT_EQ(read_error("t,acc_m\n0,1e400\n"),
            "log.csv:2: acc_m: '1e400' is out of the range of a double");
}

TEST(TimeLogError, TextIsNotANumber) {
  EXPECT_EQ(read_error("t,acc_m\n0,abc\n"), "log.csv:2: acc_m: 'abc' is not a number");
  EXPECT_EQ(read_error("t,acc_m\n0,0x10\n"), "log.csv:2: acc_m: '0x10' is not a number");
}

TEST(TimeLogError, PartlyNumericFieldIsNotANumber) {
  EXPECT_EQ(read_error("t,acc_m\n0,1.0abc\n"), "log.csv:2: acc_m: '1.0abc' is not a number");
  EXPECT_EQ(read_error("t,acc_m\n0,1 2\n"), "log.csv:2: acc_m: '1 2' is not a number");
}

TEST(TimeLogError, EmptyField) {
  EXPECT_EQ(read_error("t,tau_m,acc_m\n0,,1\n"), "log.csv:2: tau_m: empty field");
  EXPECT_EQ(read_error("t,tau_m,acc_m\n0,1, \t\n"), "log.csv:2: acc_m: empty field");
}

TEST(TimeLogError, TooFewFields) {
  EXPECT_EQ(read_error("t,tau_m,acc_m,pos_m,vel_m,pos_l\n0,0,0,0,0,0\n0.001,0,0,0,0\n"),
            "log.csv:3: row: expected 6 fields, got 5");
}

TEST(TimeLogError, TooManyFields) {
  EXPECT_EQ(read_error("t,acc_m\n0,0\n0.001,0,0\n"), "log.csv:3: row: expected 2 fields, got 3");
}

TEST(TimeLogError, TimeThatRepeats) {
  EXPECT_EQ(read_error("t,x\n0.009,0\n0.010,0\n0.011,0\n0.011,0\n"),
            "log.csv:5: t: time does not increase (0.011 after 0.011)");
}

TEST(TimeLogError, TimeThatDecreasesEvenWithoutRequireEvenTime) {
  EXPECT_EQ(read_error("t,x\n0,0\n2,0\n1,0\n", {.require_even_time = false}),
            "log.csv:4: t: time does not increase (1 after 2)");
}

TEST(TimeLogError, UnevenTimeNamesTheWorstLine) {
  // Steps 1,1,2,1,1: mean 6/5 = 1.2, the step of 2 deviates by 0.8/1.2 = 0.667.
  EXPECT_EQ(read_error("t,x\n0,0\n1,0\n2,0\n# a comment\n4,0\n5,0\n6,0\n"),
            "log.csv: t: uneven sampling: step at line 6 deviates by 0.667 of the mean step "
            "(limit 1e-6)");
}

TEST(TimeLogError, TimeJitterAboveTheLimit) {
  std::string text = "t\n";
  for (int k = 0; k < 100; ++k) {
    const double t = k * 1e-3 + (k == 50 ? 2e-9 : 0.0);  // 2e-6 of the step
    text += frf::format_double(t) + "\n";
  }
  EXPECT_EQ(read_error(text),
            "log.csv: t: uneven sampling: step at line 52 deviates by 2e-06 of the mean step "
            "(limit 1e-6)");
}

TEST(TimeLogError, MissingTimeWithoutSampleRate) {
  EXPECT_EQ(read_error("tau_m,acc_m\n1,2\n"),
            "log.csv: sample_rate_hz: missing: a log without a 't' column needs "
            "'# sample_rate_hz: <Hz>'");
}

TEST(TimeLogError, SampleRateThatIsNotPositive) {
  EXPECT_EQ(read_error("# c\n# sample_rate_hz: -5\ntau_m\n1\n"),
            "log.csv:2: sample_rate_hz: '-5' is not a positive number");
  EXPECT_EQ(read_error("# sample_rate_hz: 1kHz\ntau_m\n1\n"),
            "log.csv:1: sample_rate_hz: '1kHz' is not a positive number");
}

TEST(TimeLogError, EmptyFile) {
  EXPECT_EQ(read_error(""), "log.csv: file: no header line (the file is empty or only comments)");
  EXPECT_EQ(read_error("# format: frfkit.log/1\n# only comments\n"),
            "log.csv: file: no header line (the file is empty or only comments)");
}

TEST(TimeLogError, HeaderOnly) {
  EXPECT_EQ(read_error("# format: frfkit.log/1\nt,x\n"),
            "log.csv: file: no data rows after the header (line 2)");
}

TEST(TimeLogError, DuplicateColumn) {
  EXPECT_EQ(read_error("# c\nt,acc_m, acc_m\n0,1,2\n"),
            "log.csv:2: header: duplicate column 'acc_m'");
}

TEST(TimeLogError, EmptyColumnName) {
  EXPECT_EQ(read_error("t,,x\n0,1,2\n"), "log.csv:1: header: column 2 has no name");
  EXPECT_EQ(read_error("t,x,\n0,1,2\n"), "log.csv:1: header: column 3 has no name");
}

TEST(TimeLogError, WrongFormat) {
  EXPECT_EQ(read_error("# sample_rate_hz: 1000\n# format: frfkit.frf/1\nt,x\n0,1\n"),
            "log.csv:2: format: unsupported format 'frfkit.frf/1' (expected frfkit.log/1)");
}

// ---------------------------------------------------------------- writing

TEST(TimeLogWrite, WritesFormatFirstThenMetadataHeaderAndRows) {
  frf::TimeLog log;
  log.set_meta("sample_rate_hz", "1000");
  log.set_meta("format", "frfkit.log/1");
  log.set_meta("hold", "zoh");
  log.add_column("t", {0.0, 0.001});
  log.add_column("acc_m", {-0.0, 1.29407e-07});
  EXPECT_EQ(write_to_string(log),
            "# format: frfkit.log/1\n"
            "# sample_rate_hz: 1000\n"
            "# hold: zoh\n"
            "t,acc_m\n"
            "0,-0\n"
            "0.001,1.29407e-07\n");
}

TEST(TimeLogWrite, WritesTheFormatEvenWhenTheMetadataLacksIt) {
  frf::TimeLog log;
  log.add_column("t", {0.5});
  EXPECT_EQ(write_to_string(log), "# format: frfkit.log/1\nt\n0.5\n");
}

TEST(TimeLogWrite, RejectsALogThatWouldNotReadBack) {
  frf::TimeLog log;
  EXPECT_THROW(write_to_string(log), std::invalid_argument);  // no columns
  log.add_column("t", {0.0, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_THROW(write_to_string(log), std::invalid_argument);
  frf::TimeLog bad_name;
  bad_name.add_column("a,b", {0.0});
  EXPECT_THROW(write_to_string(bad_name), std::invalid_argument);
  frf::TimeLog bad_meta;
  bad_meta.add_column("t", {0.0});
  bad_meta.set_meta("note", "two\nlines");
  EXPECT_THROW(write_to_string(bad_meta), std::invalid_argument);
}

/// Every finite double pattern is equally likely, so subnormals, tiny, huge and negative values
/// all occur; the fixed extremes are added explicitly.
std::vector<double> awkward_doubles(std::size_t n, std::uint64_t seed) {
  std::vector<double> v = {0.0,
                           -0.0,
                           std::numeric_limits<double>::denorm_min(),
                           -std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::lowest(),
                           std::nextafter(std::numeric_limits<double>::min(), 0.0),
                           0.1,
                           1.0 / 3.0,
                           -2.2250738585072011e-308,
                           1e-300,
                           9007199254740993.0};
  std::mt19937_64 random(seed);
  while (v.size() < n) {
    const auto x = std::bit_cast<double>(random());
    if (std::isfinite(x)) v.push_back(x);
  }
  return v;
}

void expect_bit_exact(const frf::TimeLog& expected, const frf::TimeLog& actual,
                      std::uint64_t seed) {
  EXPECT_EQ(actual.names, expected.names);
  ASSERT_EQ(actual.columns.size(), expected.columns.size());
  for (std::size_t c = 0; c < expected.columns.size(); ++c) {
    ASSERT_EQ(actual.columns[c].size(), expected.columns[c].size());
    for (std::size_t r = 0; r < expected.columns[c].size(); ++r) {
      const double want = expected.columns[c][r];
      const double got = actual.columns[c][r];
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want))
          << "seed " << seed << ", column " << expected.names[c] << ", row " << r << ": wrote "
          << frf::format_double(want) << ", read " << frf::format_double(got);
    }
  }
}

frf::TimeLog random_log(std::size_t rows, std::uint64_t seed) {
  frf::TimeLog log;
  log.set_meta("sample_rate_hz", "1000");
  log.set_meta("plant", "thesis-fig-2.7 two_mass");
  log.set_meta("excitation", "chirp linear f0_hz=0.1 f1_hz=20 duration_s=60 amplitude_Nm=0.5");
  log.set_meta("empty", "");
  std::vector<double> t(rows);
  for (std::size_t k = 0; k < rows; ++k) t[k] = static_cast<double>(k) * 1e-3;
  log.add_column("t", t);
  log.add_column("tau_m", awkward_doubles(rows, seed));
  log.add_column("acc_m", awkward_doubles(rows, seed + 1));
  return log;
}

TEST(TimeLogWrite, RoundTripIsBitExactForAwkwardDoublesAndMetadata) {
  const std::uint64_t seed = 20240501;
  const frf::TimeLog log = random_log(5000, seed);
  const frf::TimeLog back = parse(write_to_string(log));
  using Pairs = std::vector<std::pair<std::string, std::string>>;
  Pairs want = {{"format", "frfkit.log/1"}};
  want.insert(want.end(), log.metadata.begin(), log.metadata.end());
  EXPECT_EQ(back.metadata, want);
  expect_bit_exact(log, back, seed);
}

TEST(TimeLogWrite, RoundTripThroughAFileLeavesOnlyThatFile) {
  const std::uint64_t seed = 7;
  const TempDir dir;
  const frf::TimeLog log = random_log(300, seed);
  frf::write_log(dir.file("log.csv"), log);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"log.csv"}));
  expect_bit_exact(log, frf::read_log(dir.file("log.csv")), seed);
}

// ---------------------------------------------------------------- logger-style layouts

std::string write_to_string(const frf::TimeLog& log, const frf::WriteLogOptions& options) {
  std::ostringstream out;
  frf::write_log(out, log, options);
  return out.str();
}

/// A log of the runner's column names, with an encoder angle in whole counts of q = 2π/4096.
frf::TimeLog drive_log() {
  const double q = 2.0 * std::numbers::pi / 4096.0;
  frf::TimeLog log;
  log.set_meta("sample_rate_hz", "1000");
  log.add_column("t", {0.0, 0.001, 0.002});
  log.add_column("tau_m", {0.0, 0.25, -0.123456789});
  log.add_column("acc_m", {1.0 / 3.0, 2e-9, -12345.678});
  log.add_column("pos_m", {0.0, 3.0 * q, -70000.0 * q});
  return log;
}

TEST(TimeLogWriteLayout, DriveLoggerFileHasNoMetadataRenamedScaledColumnsAndWholeCounts) {
  frf::WriteLogOptions o;
  o.metadata = false;
  o.columns = {"t", "tau_m", "pos_m"};
  o.rename = {{"t", "time"}, {"tau_m", "iq"}, {"pos_m", "enc"}};
  o.scale = {{"tau_m", 0.5}, {"pos_m", 1.5339807878856412e-03}};  // 0.5 N·m/A, 2π/4096 rad
  o.digits = 4;
  EXPECT_EQ(write_to_string(drive_log(), o),
            "time,iq,enc\n"
            "0,0,0\n"
            "0.001,0.5,3\n"
            "0.002,-0.2469,-70000\n");
}

TEST(TimeLogWriteLayout, DigitsRoundTheDataButNotTime) {
  frf::TimeLog log;
  log.add_column("t", {123.456, 123.457});
  log.add_column("acc_m", {1.0 / 3.0, -12345.678});
  frf::WriteLogOptions o;
  o.digits = 3;
  EXPECT_EQ(write_to_string(log, o),
            "# format: frfkit.log/1\n"
            "t,acc_m\n"
            "123.456,0.333\n"
            "123.457,-1.23e+04\n");
}

TEST(TimeLogWriteLayout, ColumnsInTheGivenOrderKeepTheMetadata) {
  frf::WriteLogOptions o;
  o.columns = {"pos_m", "t"};
  EXPECT_EQ(write_to_string(drive_log(), o),
            "# format: frfkit.log/1\n"
            "# sample_rate_hz: 1000\n"
            "pos_m,t\n"
            "0,0\n"
            "0.0046019423636569235,0.001\n"
            "-107.37865515199488,0.002\n");
}

TEST(TimeLogWriteLayout, AScaledValueThatIsNoWholeNumberKeepsItsDigitsAndMinusZeroIsZero) {
  frf::TimeLog log;
  log.add_column("t", {0.0, 0.001, 0.002});
  log.add_column("pos_m", {0.1, 2.5 * (2.0 * std::numbers::pi / 4096.0), -0.0});
  frf::WriteLogOptions o;
  o.scale = {{"pos_m", 2.0 * std::numbers::pi / 4096.0}};
  o.metadata = false;
  // 0.1 rad = 65.19…; 2.5 counts (to rounding) is not a whole count; −0 is the count 0.
  EXPECT_EQ(write_to_string(log, o), "t,pos_m\n0,65.18986469044033\n0.001,2.5\n0.002,0\n");
}

/// what() of the InputError that writing `log` with `options` throws; nothing is written.
std::string layout_error(const frf::WriteLogOptions& options) {
  std::ostringstream out;
  try {
    frf::write_log(out, drive_log(), options);
  } catch (const frf::InputError& e) {
    EXPECT_EQ(out.str(), "") << "written before the error";
    return e.what();
  }
  return "(no error)";
}

TEST(TimeLogWriteLayout, BadOptionsAreOneLineErrorsNamingTheFlag) {
  frf::WriteLogOptions o;
  o.columns = {"t", "iq"};
  EXPECT_EQ(layout_error(o),
            "--columns: no column 'iq' in the log (it has t, tau_m, acc_m, pos_m)");
  o.columns = {"t", "tau_m", "t"};
  EXPECT_EQ(layout_error(o), "--columns: column 't' is given twice");
  o.columns = {"t", "tau_m"};
  o.rename = {{"acc_m", "a"}};
  EXPECT_EQ(layout_error(o),
            "--rename: column 'acc_m' is not written (the written ones: t, tau_m)");
  o.rename = {{"t", "tau_m"}};
  EXPECT_EQ(layout_error(o), "--rename: the header would name two columns 'tau_m'");
  o.rename = {{"tau_m", "i,q"}};
  EXPECT_EQ(layout_error(o), "--rename: 'i,q' would not read back as a column name");
  o.rename = {{"t", "#time"}};
  EXPECT_EQ(layout_error(o), "--rename: '#time' would not read back as a column name");
  o.rename = {};
  o.scale = {{"tau_m", 0.0}};
  EXPECT_EQ(layout_error(o), "--scale: tau_m: the factor must be a non-zero number, got 0");
  o.scale = {{"tau_m", std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(layout_error(o), "--scale: tau_m: the factor must be a non-zero number, got inf");
  o.scale = {{"pos_m", 2.0}};
  EXPECT_EQ(layout_error(o), "--scale: column 'pos_m' is not written (the written ones: t, tau_m)");
  o.scale = {};
  o.digits = 18;
  EXPECT_EQ(layout_error(o), "--digits: must be from 1 to 17 (0: shortest round trip), got 18");
  o.digits = -1;
  EXPECT_EQ(layout_error(o), "--digits: must be from 1 to 17 (0: shortest round trip), got -1");
}

// ---------------------------------------------------------------- atomic writes

TEST(AtomicFile, WritesTheFileAndLeavesNoTemporary) {
  const TempDir dir;
  frf::write_file_atomically(dir.file("out.txt"), [](std::ostream& out) { out << "hello\n"; });
  EXPECT_EQ(slurp(dir.file("out.txt")), "hello\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.txt"}));
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  const TempDir dir;
  spit(dir.file("out.txt"), "old contents, longer than the new ones\n");
  frf::write_file_atomically(dir.file("out.txt"), [](std::ostream& out) { out << "new\n"; });
  EXPECT_EQ(slurp(dir.file("out.txt")), "new\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.txt"}));
}

TEST(AtomicFile, WritesMoreThanOneBufferFull) {
  const TempDir dir;
  const std::string big(1'000'003, 'x');
  frf::write_file_atomically(dir.file("big.txt"), [&](std::ostream& out) { out << big; });
  EXPECT_EQ(slurp(dir.file("big.txt")), big);
}

TEST(AtomicFile, ThrowingWriterLeavesNoFileAndNoTemporary) {
  const TempDir dir;
  EXPECT_THROW(frf::write_file_atomically(dir.file("out.txt"),
                                          [](std::ostream& out) {
                                            out << std::string(200'000, 'x');  // some on disk
                                            throw std::runtime_error("writer failed");
                                          }),
               std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, ThrowingWriterLeavesAnExistingFileUntouched) {
  const TempDir dir;
  spit(dir.file("out.txt"), "precious\n");
  EXPECT_THROW(frf::write_file_atomically(dir.file("out.txt"),
                                          [](std::ostream& out) {
                                            out << "partial";
                                            throw std::runtime_error("writer failed");
                                          }),
               std::runtime_error);
  EXPECT_EQ(slurp(dir.file("out.txt")), "precious\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.txt"}));
}

TEST(AtomicFile, FailedStreamIsAnErrorAndLeavesNoFile) {
  const TempDir dir;
  const std::string path = dir.file("out.txt");
  try {
    frf::write_file_atomically(path, [](std::ostream& out) {
      out << "partial";
      out.setstate(std::ios::failbit);
    });
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": output: cannot write: the output stream failed");
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicFile, MissingFolderIsAnInputError) {
  const TempDir dir;
  const std::string path = dir.file("no-such-folder/out.txt");
  try {
    frf::write_file_atomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": output: cannot write: No such file or directory");
  }
}

TEST(AtomicFile, WritingOntoAFolderIsAnErrorAndLeavesNoTemporary) {
  const TempDir dir;
  fs::create_directory(dir.file("sub"));
  const std::string path = dir.file("sub");
  try {
    frf::write_file_atomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no exception";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": output: cannot write: Is a directory");
  }
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"sub"}));
}

}  // namespace
