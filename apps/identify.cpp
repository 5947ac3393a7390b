// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit identify`: estimate + features + match in one step, in memory (docs/FORMATS.md §5).
#include <memory>

#include "cli.hpp"
#include "estimate.hpp"
#include "match_pipeline.hpp"

namespace frfkit::cli {

Command add_identify(CLI::App& root) {
  struct Flags {
    std::string log;
    EstimateFlags estimate;
    MatchFlags match;
    std::string out_file;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app =
      root.add_subcommand("identify", "Estimate, find the pairs and match a model, from one log");
  app->add_option("LOG", flags->log, "Time log (docs/FORMATS.md §1)")->required();
  add_estimate_options(*app, flags->estimate);
  add_match_options(*app, flags->match);
  add_output_option(*app, flags->out_file, "Output model (docs/FORMATS.md §4), - for stdout");
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            const Flags& f = *flags;
            check_output(f.out_file, *json);
            validate(f.match);
            const EstimatedFrf est = estimate_frf({f.log}, f.estimate);
            Outcome out = match_and_write(est.frf, f.match, {"identify", f.log}, f.out_file);
            out.summary["estimator"] = est.estimator;
            out.summary["lines"] = est.frf.freq_hz.size();
            out.summary["hold"] = est.hold;
            out.human += "  estimated by " + est.estimator + " from " + f.log + " (" +
                         std::to_string(est.frf.freq_hz.size()) + " lines, hold " + est.hold +
                         ")\n" + est.notes;
            return out;
          },
          json};
}

}  // namespace frfkit::cli
