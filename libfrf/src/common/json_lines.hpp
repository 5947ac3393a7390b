// SPDX-License-Identifier: GPL-3.0-or-later
// Lines of a JSON text for FILE:LINE: FIELD messages (docs/FORMATS.md §4, §7): the model, plant and
// trajectory readers find where a key sits in the text they parsed.
#pragma once

#include <cstddef>
#include <string>

namespace frf {

/// A JSON text and the name its errors give it (the file's path): what the readers of plant,
/// model and trajectory files take, one argument so that the two strings cannot be swapped.
struct JsonSource {
  const std::string& text;
  std::string name;
};

/// The whole of the file `path`, the text the readers parse. Throws InputError(path, 0, "file",
/// "cannot open: …") when it cannot be read.
std::string read_json_text(const std::string& path);

/// The line (from 1) of byte `pos` of `text` (the last line for pos past the end).
std::size_t line_at(const std::string& text, std::size_t pos);

/// The line of the first `"key"` in `text`, after `parent` when given (a dotted path such as
/// "parameters.damping", found one key after the other), or 0 when it is not there.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): the text, then the key path searched in it
std::size_t line_of_key(const std::string& text, const std::string& key,
                        const std::string& parent = "");
// NOLINTEND(bugprone-easily-swappable-parameters)

/// Throws the InputError for a JSON syntax error: `name`, the line of byte `byte` (as the
/// parser reports it, one past the offending character), field "json", and the parser's
/// message `what` without its "[json.exception…] " prefix.
[[noreturn]] void throw_json_syntax_error(const std::string& name, const std::string& text,
                                          std::size_t byte, const std::string& what);

}  // namespace frf
