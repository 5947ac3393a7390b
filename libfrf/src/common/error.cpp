// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/error.hpp"

#include <array>
#include <charconv>
#include <utility>

namespace frf {
namespace {

/// The parts of InputError::what().
struct Parts {
  const std::string& file;
  std::size_t line;
  const std::string& field;
  const std::string& reason;
};

std::string compose(const Parts& parts) {
  const auto& [file, line, field, reason] = parts;
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ':' + std::to_string(line);
    out += ": ";
  }
  if (!field.empty()) out += field + ": ";
  out += reason;
  // One line, whatever the reason quoted.
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

}  // namespace

InputError::InputError(std::string file, std::size_t line, std::string field, std::string reason)
    : std::runtime_error(compose({.file = file, .line = line, .field = field, .reason = reason})),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      reason_(std::move(reason)) {}

std::string format_double(double value) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), res.ptr};
}

}  // namespace frf
