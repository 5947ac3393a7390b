// SPDX-License-Identifier: GPL-3.0-or-later
// frfkit: the command line (docs/FORMATS.md §5). Thin: every subcommand lives in its own file.
#include <malloc.h>

#include <exception>
#include <iostream>
#include <vector>

#include "cli.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace frfkit::cli;
  CLI::App root("frfkit " FRFKIT_VERSION
                " — identify flexible robot drive trains from chirp experiments");
  root.set_version_flag("--version", "frfkit " FRFKIT_VERSION);
  root.require_subcommand(0, 1);
  const std::vector<Command> commands = {
      add_demo(root),     add_simulate(root),         add_excite(root), add_response(root),
      add_estimate(root), add_features(root),         add_match(root),  add_identify(root),
      add_validate(root), add_reproduce_thesis(root), add_batch(root),  add_batch_merge(root)};
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::cerr << "frfkit: " << what << " (see frfkit --help)\n";
    return kExitBadInput;
  }
  for (const Command& c : commands) {
    if (c.app->parsed()) return execute(c);
  }
  // No subcommand: the usage, and where to start (docs/FORMATS.md §5).
  std::cout << root.help() << "\nStart with `frfkit demo`: the main job on bundled data.\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Freed memory stays with the process for the next allocation instead of going back to the
  // kernel and faulting in again page by page (glibc's defaults return blocks above 128 KiB):
  // 5 % of an identify on a 60 s log (docs/PERFORMANCE.md).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // execute() reports a subcommand's own errors; this is for one that escapes the set-up.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "frfkit: internal error: " << e.what() << '\n';
  } catch (...) {
    std::cerr << "frfkit: internal error: an unknown exception\n";
  }
  return frfkit::cli::kExitInternal;
}
