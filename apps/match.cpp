// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit match`: inverse-model parameters matched to an FRF (docs/FORMATS.md §4, §5; docs/MATH.md
// §8).
#include <memory>

#include "cli.hpp"
#include "frf/frf.hpp"
#include "match_pipeline.hpp"

namespace frfkit::cli {

Command add_match(CLI::App& root) {
  struct Flags {
    std::string frf;
    MatchFlags match;
    std::string out_file;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app =
      root.add_subcommand("match", "Match a two- or three-mass inverse model to an FRF");
  app->add_option("FRF", flags->frf,
                  "FRF file (docs/FORMATS.md §2), motor acceleration over torque")
      ->required();
  add_match_options(*app, flags->match);
  add_output_option(*app, flags->out_file, "Output model (docs/FORMATS.md §4), - for stdout");
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            const Flags& f = *flags;
            check_output(f.out_file, *json);
            validate(f.match);
            const frf::Frf frf = frf::read_frf(f.frf);
            return match_and_write(frf, f.match, {"match", f.frf}, f.out_file);
          },
          json};
}

}  // namespace frfkit::cli
