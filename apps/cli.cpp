// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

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
  }
}

void check_output(const std::string& out_file, bool json) {
  if (out_file.empty()) throw frf::InputError("", 0, "-o", "an output file is required");
  if (json && out_file == "-") throw frf::InputError("", 0, "--json", "cannot be used with -o -");
}

std::pair<double, double> band_option(const std::string& text, const frf::Frf& frf) {
  if (text.empty()) return {0.0, 0.0};
  const std::size_t colon = text.find(':');
  double lo = 0.0, hi = 0.0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used_lo = 0, used_hi = 0;
    lo = std::stod(text.substr(0, colon), &used_lo);
    hi = std::stod(text.substr(colon + 1), &used_hi);
    if (used_lo != colon || used_hi != text.size() - colon - 1) {
      throw std::invalid_argument("trailing text");
    }
  } catch (const std::logic_error&) {
    throw frf::InputError("", 0, "--band", "expected LO:HI in Hz, got '" + text + "'");
  }
  if (!(lo > 0.0 && hi > lo)) {
    throw frf::InputError("", 0, "--band", "needs 0 < LO < HI, got " + text);
  }
  if (const auto rate = frf::find_meta(frf.metadata, "sample_rate_hz");
      rate && hi >= std::stod(*rate) / 2) {
    throw frf::InputError("", 0, "--band",
                          text + " Hz reaches the Nyquist frequency " +
                              frf::format_double(std::stod(*rate) / 2) + " Hz");
  }
  return {lo, hi};
}

std::string datasets_dir() {
  if (const char* env = std::getenv("FRFKIT_DATASETS"); env != nullptr && *env != '\0') {
    return env;
  }
  if (std::filesystem::is_directory(FRFKIT_SOURCE_DATASETS)) return FRFKIT_SOURCE_DATASETS;
  return FRFKIT_INSTALL_DATASETS;
}

}  // namespace frfkit::cli
