// SPDX-License-Identifier: GPL-3.0-or-later
// The pieces every subcommand shares: registration, summaries, exit codes (docs/FORMATS.md §5).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "frf/frf.hpp"

namespace frfkit::cli {

/// Exit codes of docs/FORMATS.md §5.
inline constexpr int kExitOk = 0;
inline constexpr int kExitNumerical = 1;  // a numerical outcome that is not a result
inline constexpr int kExitBadInput = 2;   // bad input or usage
inline constexpr int kExitInternal = 3;   // an internal error (a bug): any other exception

/// What a subcommand reports: the JSON summary (`--json` on stdout) and the human one (stderr).
/// Its implicit move constructor is noexcept; clang-tidy finds a throw inside nlohmann::json's
/// (for a value type the move never constructs), hence the one suppression.
struct Outcome {  // NOLINT(bugprone-exception-escape)
  nlohmann::json summary;
  std::string human;
  int exit_code = kExitOk;
};

/// A subcommand: its CLI11 app and what runs when it is chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<Outcome()> run;
  std::shared_ptr<bool> json;  // --json given
};

/// Adds `--json` to a subcommand.
std::shared_ptr<bool> add_json_flag(CLI::App& app);

/// Registers the output file flag, `-o,--output-file FILE`, the one spelling of every command
/// (docs/FORMATS.md §5). With `output_alias` the former `--output` is accepted too, as a
/// deprecated alias hidden from --help, in the commands that had it (where `--output` does not
/// name an output column or signal).
void add_output_option(CLI::App& app, std::string& file, const std::string& help,
                       bool output_alias = false);

/// The checks of `-o FILE` every writing subcommand makes: throws InputError("-o") when no
/// output file is given and ("--json") for `--json` with `-o -` (docs/FORMATS.md §5).
void check_output(const std::string& out_file, bool json);

/// Runs the command, parsing of its values included: prints the summary, maps InputError to
/// exit 2 with a one-line reason and any other exception to "internal error: …", exit 3.
int execute(const Command& command);

/// Where the bundled data sets are: $FRFKIT_DATASETS, the source tree, or the installed copy.
std::string datasets_dir();

/// A predicted tracking error in a summary line: frf::num's digits, or "unstable" where it is
/// +∞ (draws that ran unstable, docs/MATH.md §14).
std::string error_text(double rad);

// The subcommands, one file each.
Command add_simulate(CLI::App& root);
Command add_excite(CLI::App& root);
Command add_response(CLI::App& root);
Command add_demo(CLI::App& root);
Command add_estimate(CLI::App& root);
Command add_features(CLI::App& root);
Command add_match(CLI::App& root);
Command add_identify(CLI::App& root);
Command add_validate(CLI::App& root);
Command add_reproduce_thesis(CLI::App& root);
Command add_batch(CLI::App& root);
Command add_batch_merge(CLI::App& root);

}  // namespace frfkit::cli
