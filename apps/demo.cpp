// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit demo` (and `frfkit` alone): the main job on the bundled default data set.
#include <filesystem>
#include <memory>

#include "cli.hpp"
#include "simulate.hpp"

namespace frfkit::cli {

Command add_demo(CLI::App& root) {
  auto output = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand(
      "demo", "Simulate a chirp experiment on the bundled thesis two-mass plant (Fig 2.7)");
  app->add_option("-o,--output", *output,
                  "Where to write the log (default: frfkit-demo/ in the temp folder)");
  auto json = add_json_flag(*app);
  return {app,
          [output, json] {
            SimulateFlags flags;
            flags.plant = datasets_dir() + "/plants/thesis_fig_2_7.json";
            flags.output = *output;
            if (flags.output.empty()) {
              const auto dir = std::filesystem::temp_directory_path() / "frfkit-demo";
              std::filesystem::create_directories(dir);
              flags.output = (dir / "thesis_fig_2_7_chirp.csv").string();
            }
            return simulate(flags, 5);
          },
          json};
}

}  // namespace frfkit::cli
