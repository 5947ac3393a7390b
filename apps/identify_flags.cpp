// SPDX-License-Identifier: GPL-3.0-or-later
#include "identify_flags.hpp"

#include <algorithm>

#include <CLI/CLI.hpp>

#include "frf/error.hpp"

namespace frfkit::cli {

IdentifyFlags parse_identify_flags(const std::vector<std::string>& args) {
  IdentifyFlags f;
  CLI::App app("identify flags");
  add_estimate_options(app, f.estimate);
  add_match_options(app, f.match);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them from the back
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw frf::InputError("", 0, "options", e.what());
  }
  validate(f.match);
  return f;
}

}  // namespace frfkit::cli
