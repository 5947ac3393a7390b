// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/json_lines.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "frf/error.hpp"

namespace frf {

std::string read_json_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "file", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t line_at(const std::string& text, std::size_t pos) {
  pos = std::min(pos, text.size());
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(pos);
  return 1 + static_cast<std::size_t>(std::count(text.begin(), end, '\n'));
}

// NOLINTBEGIN(bugprone-easily-swappable-parameters): the text, then the key path searched in it
std::size_t line_of_key(const std::string& text, const std::string& key,
                        const std::string& parent) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  std::size_t from = 0;
  for (std::size_t begin = 0; begin < parent.size();) {
    const std::size_t end = std::min(parent.find('.', begin), parent.size());
    from = text.find('"' + parent.substr(begin, end - begin) + '"', from);
    if (from == std::string::npos) return 0;
    begin = end + 1;
  }
  const std::size_t at = text.find('"' + key + '"', from);
  return at == std::string::npos ? 0 : line_at(text, at);
}

void throw_json_syntax_error(const std::string& name, const std::string& text, std::size_t byte,
                             const std::string& what) {
  const std::size_t at = what.find("] ");
  throw InputError(name, line_at(text, byte == 0 ? 0 : byte - 1), "json",
                   at == std::string::npos ? what : what.substr(at + 2));
}

}  // namespace frf
