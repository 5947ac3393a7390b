// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "common/text.hpp"
#include "frf/error.hpp"

namespace frfkit::cli {

std::shared_ptr<bool> add_json_flag(CLI::App& app) {
  auto flag = std::make_shared<bool>(false);
  app.add_flag("--json", *flag, "Print the summary as one JSON object on stdout");
  return flag;
}

int execute(const Command& command) {
  const bool json = command.json && *command.json;
  const std::string name = "frfkit " + command.app->get_name();
  try {
    const Outcome out = command.run();
    if (json) {
      std::cout << out.summary.dump() << '\n';
    } else if (!out.human.empty()) {
      std::cerr << out.human;
    }
    return out.exit_code;
  } catch (const frf::InputError& e) {
    std::cerr << name << ": " << e.what() << '\n';
    if (json) {
      std::cout << nlohmann::json{{"command", command.app->get_name()},
                                  {"status", "bad_input"},
                                  {"reason", e.what()}}
                       .dump()
                << '\n';
    }
    return kExitBadInput;
  } catch (const std::exception& e) {
    // A bug, not the user's input: still one line and a documented exit code, never an abort.
    std::string what = e.what();
    std::replace_if(
        what.begin(), what.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    std::cerr << name << ": internal error: " << what << '\n';
    return kExitInternal;
  }
}

void add_output_option(CLI::App& app, std::string& file, const std::string& help,
                       bool output_alias) {
  app.add_option("-o,--output-file", file, help);
  if (output_alias)
    app.add_option("--output", file, "Deprecated spelling of --output-file")->group("");
}

void check_output(const std::string& out_file, bool json) {
  if (out_file.empty()) throw frf::InputError("", 0, "-o", "an output file is required");
  if (json && out_file == "-") throw frf::InputError("", 0, "--json", "cannot be used with -o -");
}

std::string error_text(double rad) { return std::isfinite(rad) ? frf::num(rad) : "unstable"; }

std::string datasets_dir() {
  if (const char* env = std::getenv("FRFKIT_DATASETS"); env != nullptr && *env != '\0') {
    return env;
  }
  if (std::filesystem::is_directory(FRFKIT_SOURCE_DATASETS)) return FRFKIT_SOURCE_DATASETS;
  return FRFKIT_INSTALL_DATASETS;
}

}  // namespace frfkit::cli
