// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace frf {

/// The one exception type for bad user input: a log, a model file, a flag.
///
/// what() is a single line, "FILE:LINE: FIELD: REASON". The line is omitted
/// when it is 0 (a whole-file or JSON-key error) and the file when it is empty
/// (a command-line flag, where FIELD is the flag, e.g. "--f1"). Lines count
/// from 1 at the top of the file, comments and header included (docs/FORMATS.md §1).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, std::string field, std::string reason);

  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string field_;
  std::string reason_;
};

/// Shortest decimal text that reads back to exactly `value` (docs/FORMATS.md: round-trip digits).
std::string format_double(double value);

}  // namespace frf
