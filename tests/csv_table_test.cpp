// SPDX-License-Identifier: GPL-3.0-or-later
// The chunked reader of large files (read_csv_table_file) against the sequential one
// (read_csv_table): the same table, or the same first error, on every input.
#include "io/csv_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "frf/error.hpp"
#include "temp_dir.hpp"

namespace {

using frfkit::test::TempDir;

constexpr std::string_view kHeader = "t,a,b";
constexpr std::size_t kRows = 400'000;  // about 9.7 MB, above the 8 MiB of the chunked reader

std::string increases(double t, const double* previous) {
  if (previous == nullptr || t > *previous) return {};
  return "time does not increase (" + std::to_string(t) + " after " + std::to_string(*previous) +
         ")";
}

const frf::detail::CsvTableOptions& options() {
  static const frf::detail::CsvTableOptions o{
      .format = "frfkit.log/1", .required = {"t"}, .checks = {{"t", &increases}}};
  return o;
}

/// A log of kRows rows "k,<k/7 to 13 digits>,<k % 5>.5" under two metadata lines and the header.
std::string make_text(std::string_view eol = "\n") {
  std::string text = "# format: frfkit.log/1\n# sample_rate_hz: 1000\n" + std::string(kHeader);
  text += eol;
  for (std::size_t k = 0; k < kRows; ++k) {
    std::ostringstream row;
    row.precision(13);
    row << k << ',' << static_cast<double>(k) / 7.0 << ',' << k % 5 << ".5" << eol;
    text += row.str();
  }
  return text;
}

/// Byte offset of the first line of chunk `k` (> 0) of `chunks`, by the rule of
/// read_csv_table_file.
std::size_t chunk_start(const std::string& text, std::size_t k, std::size_t chunks) {
  const std::size_t header_end = text.find('\n', text.find(kHeader)) + 1;
  const std::size_t at = header_end + (text.size() - header_end) / chunks * k;
  return text.find('\n', at) + 1;
}

/// File line (from 1) of the line starting at byte `offset`.
std::size_t line_at(const std::string& text, std::size_t offset) {
  return static_cast<std::size_t>(
             std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n')) +
         1;
}

/// Byte offset of the line after the one starting at `offset`.
std::size_t next_line(const std::string& text, std::size_t offset) {
  return text.find('\n', offset) + 1;
}

/// Overwrites the line starting at `offset` (without its line end) by `line` padded with blanks
/// to its length, so that no line end moves and the chunks stay where they were.
void overwrite_line(std::string& text, std::size_t offset, std::string_view line) {
  const std::size_t end = text.find_first_of("\r\n", offset);
  ASSERT_LE(line.size(), end - offset);
  text.replace(offset, end - offset,
               std::string(line) + std::string(end - offset - line.size(), ' '));
}

/// The table, or the message of the InputError, that each reader gives.
struct Outcome {
  frf::detail::CsvTable table;
  std::string error;
};

Outcome read_stream(const std::string& text) {
  std::istringstream in(text);
  try {
    return {frf::detail::read_csv_table(in, "log.csv", options()), ""};
  } catch (const frf::InputError& e) {
    return {{}, e.what()};
  }
}

Outcome read_file(const TempDir& dir, const std::string& text, std::size_t chunks) {
  const std::string path = dir.file("log.csv");
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }
  try {
    return {frf::detail::read_csv_table_file(path, options(), chunks), ""};
  } catch (const frf::InputError& e) {
    std::string what = e.what();
    // The file reader names the path; the stream reader the name it was given.
    if (what.starts_with(path)) what.replace(0, path.size(), "log.csv");
    return {{}, what};
  }
}

/// Expects the two tables equal in every field and every row's line.
void expect_same_table(const frf::detail::CsvTable& a, const frf::detail::CsvTable& b) {
  EXPECT_EQ(a.metadata, b.metadata);
  EXPECT_EQ(a.meta_lines, b.meta_lines);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.header_line, b.header_line);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_TRUE(a.columns == b.columns) << "the values differ";
  for (std::size_t r = 0; r < a.rows(); ++r) {
    ASSERT_EQ(a.line(r), b.line(r)) << "row " << r;
  }
}

/// Reads `text` with the stream reader and from a file with 2 and 3 chunks; expects the same
/// table or the same error, and returns the stream reader's error ("" if none).
std::string expect_same(const std::string& text) {
  EXPECT_GT(text.size(), std::size_t{8} << 20) << "too small to be read in chunks";
  const TempDir dir;
  const Outcome stream = read_stream(text);
  for (const std::size_t chunks : {2, 3}) {
    SCOPED_TRACE("chunks " + std::to_string(chunks));
    const Outcome file = read_file(dir, text, chunks);
    EXPECT_EQ(file.error, stream.error);
    if (stream.error.empty() && file.error.empty()) expect_same_table(file.table, stream.table);
  }
  return stream.error;
}

TEST(CsvTable, LargeFileReadInChunksEqualsTheStreamRead) {
  const std::string text = make_text();
  ASSERT_GT(text.size(), std::size_t{8} << 20);
  EXPECT_EQ(expect_same(text), "");
  const TempDir dir;
  const Outcome file = read_file(dir, text, 2);
  ASSERT_EQ(file.table.rows(), kRows);
  EXPECT_EQ(file.table.line(kRows - 1), kRows + 3);
}

TEST(CsvTable, LargeFileWithCrlfAndNoLastLineEndEqualsTheStreamRead) {
  std::string text = make_text("\r\n");
  text.resize(text.size() - 2);
  EXPECT_EQ(expect_same(text), "");
}

TEST(CsvTable, LargeFileWithEmptyLinesAtTheEndEqualsTheStreamRead) {
  EXPECT_EQ(expect_same(make_text() + "\n  \n\n"), "");
}

TEST(CsvTable, BadNumberOnTheFirstRowAfterTheSplitIsReportedAtItsLine) {
  std::string text = make_text();
  const std::size_t at = chunk_start(text, 1, 2);
  overwrite_line(text, at, "1e9,1.5x,2");
  EXPECT_EQ(expect_same(text),
            "log.csv:" + std::to_string(line_at(text, at)) + ": a: '1.5x' is not a number");
}

TEST(CsvTable, TimeNotIncreasingAcrossTheSplitIsReportedAtTheFirstRowAfterIt) {
  std::string text = make_text();
  const std::size_t at = chunk_start(text, 1, 2);
  overwrite_line(text, at, "0,0,0");
  const std::string error = expect_same(text);
  EXPECT_TRUE(error.starts_with("log.csv:" + std::to_string(line_at(text, at)) +
                                ": t: time does not increase (0.000000 after "))
      << error;
}

TEST(CsvTable, TimeNotIncreasingOnTheSecondRowAfterTheSplitIsReportedAtIt) {
  std::string text = make_text();
  const std::size_t at = next_line(text, chunk_start(text, 1, 2));
  overwrite_line(text, at, "0,0,0");
  EXPECT_TRUE(expect_same(text).starts_with("log.csv:" + std::to_string(line_at(text, at)) +
                                            ": t: time does not increase"));
}

TEST(CsvTable, WrongFieldCountInTheSecondHalfIsReportedAtItsLine) {
  std::string text = make_text();
  const std::size_t at = next_line(text, next_line(text, chunk_start(text, 1, 2)));
  overwrite_line(text, at, "1e9,2");
  EXPECT_EQ(expect_same(text),
            "log.csv:" + std::to_string(line_at(text, at)) + ": row: expected 3 fields, got 2");
}

TEST(CsvTable, FirstErrorInFileOrderWinsOverOneInALaterChunk) {
  std::string text = make_text();
  const std::size_t late = chunk_start(text, 1, 2) + 1000;
  overwrite_line(text, next_line(text, late), "1e9,x,2");
  const std::size_t early = chunk_start(text, 1, 2) / 2;
  overwrite_line(text, next_line(text, early), "1e9,2");
  EXPECT_EQ(expect_same(text), "log.csv:" + std::to_string(line_at(text, next_line(text, early))) +
                                   ": row: expected 3 fields, got 2");
}

TEST(CsvTable, CommentsAndMetadataBetweenRowsKeepRowsAndLinesAsTheStreamRead) {
  std::string text = make_text();
  const std::size_t at = chunk_start(text, 1, 2) + 20'000;
  overwrite_line(text, next_line(text, at), "# note: x");
  overwrite_line(text, next_line(text, next_line(text, next_line(text, at))), "#");
  overwrite_line(text, next_line(text, 30'000), "# in: the first half");
  EXPECT_EQ(expect_same(text), "");
}

TEST(CsvTable, EmptyLineInTheMiddleIsReportedAtItsLine) {
  for (const std::size_t at : {std::size_t{5000}, std::size_t{7'000'000}}) {
    std::string text = make_text();
    const std::size_t line = next_line(text, at);
    overwrite_line(text, line, "");
    EXPECT_EQ(expect_same(text), "log.csv:" + std::to_string(line_at(text, line)) +
                                     ": row: empty line (allowed only at the end of the file)");
  }
}

TEST(CsvTable, RowsTheFastPathDoesNotReadAreReadAsByTheStreamReader) {
  std::string text = make_text();
  const std::size_t at = next_line(text, chunk_start(text, 1, 2) + 50'000);
  const std::size_t t = static_cast<std::size_t>(std::stoul(text.substr(at, 10)));
  overwrite_line(text, at, "+" + std::to_string(t) + ", +1 , 2");
  EXPECT_EQ(expect_same(text), "");
}

}  // namespace
